// Display encoding of linear radiance, shared by the PNG writer (host/image/tonemap.cpp) and the viewer's
// display pass (shaders/display.comp), so that a PNG shows what the window shows: exposure, a tone curve,
// then the sRGB transfer function (IEC 61966-2-1). Valid C++ and GLSL, like layout.h.
#ifndef RAYSTACK_SHADERS_SHARED_TONE_CURVES_H
#define RAYSTACK_SHADERS_SHARED_TONE_CURVES_H

#include "shared/lang.h"

#ifdef __cplusplus
namespace rs::gpu {
#endif

// The tone curves, in the order of rs::ToneCurve (host/image/tonemap.h).
RS_CONST(uint, RS_TONE_CLAMP, 0u);
RS_CONST(uint, RS_TONE_REINHARD, 1u);
RS_CONST(uint, RS_TONE_ACES, 2u);

// Linear [0, 1] to the sRGB-encoded [0, 1].
RS_FN float srgb_encode(float c)
{
    c = clamp(c, 0.0f, 1.0f);
    return c <= 0.0031308f ? 12.92f * c : 1.055f * pow(c, 1.0f / 2.4f) - 0.055f;
}

RS_FN float tone_curve(float x, uint curve)
{
    if (!(x > 0.0f)) // negative and NaN show as black
        return 0.0f;
    if (curve == RS_TONE_REINHARD) // Reinhard et al., "Photographic Tone Reproduction", 2002
        return x / (1.0f + x);
    if (curve == RS_TONE_ACES) // Narkowicz's fit of the ACES filmic curve, 2015
        return clamp((x * (2.51f * x + 0.03f)) / (x * (2.43f * x + 0.59f) + 0.14f), 0.0f, 1.0f);
    return min(x, 1.0f);
}

// Linear radiance (W sr^-1 m^-2) times the exposure scale 2^stops, to display sRGB in [0, 1].
RS_FN vec3 display_encode(vec3 radiance, float exposure_scale, uint curve)
{
    vec3 x = radiance * exposure_scale;
    return vec3(srgb_encode(tone_curve(x.x, curve)), srgb_encode(tone_curve(x.y, curve)),
                srgb_encode(tone_curve(x.z, curve)));
}

#ifdef __cplusplus
} // namespace rs::gpu
#endif
#endif
