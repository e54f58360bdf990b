// Glossy reflection as distributed ray tracing samples it (Cook, Porter, Carpenter 1984): directions around
// the mirror direction r with the density of a Phong lobe of exponent e,
//   p(w) = (e + 1) / (2 pi) cos^e(alpha),  alpha the angle between w and r,
// drawn by cos(alpha) = u.x^(1 / (e + 1)), azimuth 2 pi u.y. Each of N rays carries k_refl / N, so the lobe's
// integral is k_refl as for a perfect mirror.
#ifndef RAYSTACK_LIB_PHONG_LOBE_GLSL
#define RAYSTACK_LIB_PHONG_LOBE_GLSL

#include "shared/sampling.h"

vec3 sample_phong_lobe(vec3 axis, float exponent, vec2 u)
{
    float cos_a = pow(u.x, 1.0 / (exponent + 1.0));
    float sin_a = sqrt(max(0.0, 1.0 - cos_a * cos_a));
    float phi = 2.0 * RS_PI * u.y;
    return normalize(to_world(make_frame(axis), vec3(sin_a * cos(phi), sin_a * sin(phi), cos_a)));
}

#endif
