// Primary rays of the pinhole camera, in the convention of glTF and shared/scenes/README.md: a sample at
// continuous image position (x, y), y downwards, looks along
// forward + (2x/W - 1) tan(yfov/2) aspect right + (1 - 2y/H) tan(yfov/2) up.
#ifndef RAYSTACK_LIB_CAMERA_GLSL
#define RAYSTACK_LIB_CAMERA_GLSL

#include "lib/bindings.glsl"
#include "lib/sampler.glsl"
#include "shared/sampling.h"

// Unit direction through image position `pixel` (continuous, in pixels).
vec3 camera_direction(vec2 pixel)
{
    vec2 ndc = vec2(2.0 * pixel.x / float(frame.image.x) - 1.0, 1.0 - 2.0 * pixel.y / float(frame.image.y));
    return normalize(frame.camera_forward.xyz + ndc.x * frame.camera_right.xyz + ndc.y * frame.camera_up.xyz);
}

// The primary ray through image position `pixel`: the pinhole's, or with a thin lens (FrameParams::lens.x,
// the aperture radius, > 0) from a point uniform on the lens disk towards where the pinhole ray meets the
// plane in focus, FrameParams::lens.y in front of the lens along the view direction (pbrt-v4 section
// 5.2.3). The pinhole draws no random numbers, so its images do not change with the lens code.
void camera_ray(vec2 pixel, inout Sampler numbers, out vec3 origin, out vec3 direction)
{
    origin = frame.camera_origin.xyz;
    direction = camera_direction(pixel);
    float aperture = frame.lens.x;
    if (!(aperture > 0.0))
        return;
    vec2 lens = aperture * sample_concentric_disk(sampler_2d(numbers, RS_DIMENSION_LENS));
    vec3 focus = origin + direction * (frame.lens.y / dot(direction, frame.camera_forward.xyz));
    origin += lens.x * normalize(frame.camera_right.xyz) + lens.y * normalize(frame.camera_up.xyz);
    direction = normalize(focus - origin);
}

#endif
