// Origins of secondary rays, moved off the surface they leave so that they never hit it again.
//
// The offset is a few units in the last place of the hit point's coordinates, along the geometric normal
// (Wächter and Binder, "A Fast and Robust Method for Avoiding Self-Intersection", Ray Tracing Gems, ch. 6,
// 2019): the error of a computed hit point grows with the magnitude of its coordinates, so a fixed epsilon is
// too large near the origin and too small far away. Near zero, where ulps vanish, a small absolute offset
// takes over.
#ifndef RAYSTACK_SHADERS_SHARED_RAY_OFFSET_H
#define RAYSTACK_SHADERS_SHARED_RAY_OFFSET_H

#include "shared/lang.h"

#ifdef __cplusplus
namespace rs::gpu {
#endif

// p: the hit point; n: the unit geometric normal on the side the new ray leaves to.
RS_FN vec3 offset_ray_origin(vec3 p, vec3 n)
{
    const float origin = 1.0f / 32.0f;
    const float float_scale = 1.0f / 65536.0f;
    const float int_scale = 256.0f;
    ivec3 of_i = ivec3(int_scale * n.x, int_scale * n.y, int_scale * n.z);
    vec3 p_i = vec3(intBitsToFloat(floatBitsToInt(p.x) + (p.x < 0.0f ? -of_i.x : of_i.x)),
                    intBitsToFloat(floatBitsToInt(p.y) + (p.y < 0.0f ? -of_i.y : of_i.y)),
                    intBitsToFloat(floatBitsToInt(p.z) + (p.z < 0.0f ? -of_i.z : of_i.z)));
    return vec3(abs(p.x) < origin ? p.x + float_scale * n.x : p_i.x,
                abs(p.y) < origin ? p.y + float_scale * n.y : p_i.y,
                abs(p.z) < origin ? p.z + float_scale * n.z : p_i.z);
}

#ifdef __cplusplus
} // namespace rs::gpu
#endif
#endif
