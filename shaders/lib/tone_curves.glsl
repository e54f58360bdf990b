// Display encoding of linear radiance, the GLSL twin of host/image/tonemap.cpp (the viewer shows on the
// GPU what a PNG screenshot stores): exposure, a tone curve, then the sRGB transfer function
// (IEC 61966-2-1). tests/view/test_display_pass.cpp checks the two agree to one 8-bit step.
#ifndef RAYSTACK_LIB_TONE_CURVES_GLSL
#define RAYSTACK_LIB_TONE_CURVES_GLSL

#include "shared/display.h"

float srgb_encode(float c)
{
    c = clamp(c, 0.0, 1.0);
    return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}

float tone_curve(float x, uint curve)
{
    if (!(x > 0.0)) // negative and NaN show as black
        return 0.0;
    if (curve == RS_TONE_REINHARD) // Reinhard et al., "Photographic Tone Reproduction", 2002
        return x / (1.0 + x);
    if (curve == RS_TONE_ACES) // Narkowicz's fit of the ACES filmic curve, 2015
        return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
    return min(x, 1.0);
}

// Linear radiance (W sr^-1 m^-2) to display sRGB in [0, 1].
vec3 display_encode(vec3 radiance, float exposure_scale, uint curve)
{
    vec3 x = radiance * exposure_scale;
    return vec3(srgb_encode(tone_curve(x.r, curve)), srgb_encode(tone_curve(x.g, curve)),
                srgb_encode(tone_curve(x.b, curve)));
}

#endif
