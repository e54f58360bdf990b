// The viewer's display pass (shaders/display.comp): the accumulation buffer's per-pixel mean, exposed,
// tone-mapped and sRGB-encoded into 8-bit pixels of the window's size, nearest-neighbour scaled from the
// render's size (smaller while the camera moves). Valid C++ and GLSL, like layout.h.
#ifndef RAYSTACK_SHADERS_SHARED_DISPLAY_H
#define RAYSTACK_SHADERS_SHARED_DISPLAY_H

#include "shared/lang.h"

#ifdef __cplusplus
namespace rs::gpu {
#endif

RS_CONST(uint, RS_DISPLAY_BINDING_ACCUMULATION, 0u); // vec4[] per render pixel: rgb radiance sum, w count
RS_CONST(uint, RS_DISPLAY_BINDING_PIXELS, 1u);       // uint[] per window pixel: 8-bit channels, byte 0 first
RS_CONST(uint, RS_DISPLAY_BINDING_COUNT, 2u);

RS_CONST(uint, RS_DISPLAY_WORKGROUP_SIZE, 16u); // 16x16 invocations, one per window pixel

RS_CONST(uint, RS_DISPLAY_BGRA, 1u); // the window's pixels are B, G, R, A in memory (else R, G, B, A)

// Push constants of one display dispatch.
struct DisplayParams {
    uvec4 source; // x, y: render image width and height; z: RS_TONE_* (shared/tone_curves.h); w: RS_DISPLAY_* flags
    uvec4 target; // x, y: window width and height in pixels; z, w unused
    vec4 tone;    // x: exposure scale, 2^stops; y, z, w unused
};

#ifdef __cplusplus
static_assert(sizeof(DisplayParams) == 48);
} // namespace rs::gpu
#endif
#endif
