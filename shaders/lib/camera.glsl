// Primary rays of the pinhole camera, in the convention of glTF and shared/scenes/README.md: a sample at
// continuous image position (x, y), y downwards, looks along
// forward + (2x/W - 1) tan(yfov/2) aspect right + (1 - 2y/H) tan(yfov/2) up.
#ifndef RAYSTACK_LIB_CAMERA_GLSL
#define RAYSTACK_LIB_CAMERA_GLSL

#include "lib/bindings.glsl"

// Unit direction through image position `pixel` (continuous, in pixels).
vec3 camera_direction(vec2 pixel)
{
    vec2 ndc = vec2(2.0 * pixel.x / float(frame.image.x) - 1.0, 1.0 - 2.0 * pixel.y / float(frame.image.y));
    return normalize(frame.camera_forward.xyz + ndc.x * frame.camera_right.xyz + ndc.y * frame.camera_up.xyz);
}

#endif
