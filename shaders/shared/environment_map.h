// The equirectangular environment map: the mapping between directions and map coordinates, and the layout
// of the buffer at RS_BINDING_ENVIRONMENT (built by host/packed/environment_map.cpp, read by
// shaders/lib/environment.glsl).
//
// Mapping (world +Y up, directions pointing away from the scene, towards the sky):
//   u = 1/2 + atan2(d.x, -d.z) / (2 pi),  v = acos(d.y) / pi,   (u, v) in [0, 1]^2
// so row 0 (v = 0) is the zenith, the bottom row the nadir, and the centre of the image lies towards -Z, the
// direction a glTF camera with no rotation looks, with +X to its right. Then the environment is turned by
// FrameParams::environment.w radians about +Y (counter-clockwise seen from above). A texel of the map covers
// the solid angle (2 pi / W)(pi / H) sin(theta): densities per unit (u, v) become densities per steradian
// by dividing by 2 pi^2 sin(theta).
//
// Buffer layout, vec4s, for a W x H map (FrameParams::path.zw):
//   [y W + x]      texel (x, y), row 0 at the top: rgb radiance in W sr^-1 m^-2 (multiplied by
//                  FrameParams::environment.rgb); w: the conditional CDF of the row, the probability of
//                  choosing a column <= x in row y (the row's last is 1)
//   [W H + y]      row y: x: the marginal CDF, the probability of choosing a row <= y (the last is 1);
//                  y: the probability of row y
// Texels are chosen in proportion to luminance x sin(theta) (pbrt-v4 section 12.5.2 builds the same
// piecewise-constant 2D distribution), then a point uniformly within the texel. Lookups take the texel a
// direction falls in (no filtering), so the radiance is piecewise constant exactly as its density.
#ifndef RAYSTACK_SHADERS_SHARED_ENVIRONMENT_MAP_H
#define RAYSTACK_SHADERS_SHARED_ENVIRONMENT_MAP_H

#include "shared/lang.h"
#include "shared/sampling.h"

#ifdef __cplusplus
namespace rs::gpu {
#endif

// d rotated by -angle about +Y: a world direction in the map's frame.
RS_FN vec3 environment_to_map(vec3 d, float angle)
{
    float c = cos(angle);
    float s = sin(angle);
    return vec3(c * d.x - s * d.z, d.y, s * d.x + c * d.z);
}

RS_FN vec3 environment_from_map(vec3 d, float angle) { return environment_to_map(d, -angle); }

// Map coordinates of a unit direction in the map's frame.
RS_FN vec2 environment_uv(vec3 d)
{
    float u = 0.5f + atan(d.x, -d.z) * (0.5f * RS_INV_PI);
    float v = acos(clamp(d.y, -1.0f, 1.0f)) * RS_INV_PI;
    return vec2(u, v);
}

// The unit direction (map frame) at map coordinates (u, v).
RS_FN vec3 environment_direction(vec2 uv)
{
    float phi = 2.0f * RS_PI * (uv.x - 0.5f);
    float theta = RS_PI * uv.y;
    float st = sin(theta);
    return vec3(st * sin(phi), cos(theta), -st * cos(phi));
}

#ifdef __cplusplus
} // namespace rs::gpu
#endif
#endif
