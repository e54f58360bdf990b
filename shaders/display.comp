#version 460
#extension GL_GOOGLE_include_directive : require
// The viewer's display pass: one invocation per window pixel reads the nearest render pixel's running sum,
// divides by its own sample count (tiles of a pass split across frames differ by one pass), encodes it for
// the display and packs it into 8 bits per channel for a copy into the swapchain image.

#include "shared/display.h"
#include "shared/tone_curves.h"

layout(local_size_x = RS_DISPLAY_WORKGROUP_SIZE, local_size_y = RS_DISPLAY_WORKGROUP_SIZE) in;

layout(std430, set = 0, binding = RS_DISPLAY_BINDING_ACCUMULATION) readonly buffer AccumulationBlock { vec4 accumulation[]; };
layout(std430, set = 0, binding = RS_DISPLAY_BINDING_PIXELS) writeonly buffer PixelBlock { uint pixels[]; };
layout(push_constant) uniform DisplayBlock { DisplayParams display; };

void main()
{
    uvec2 target = gl_GlobalInvocationID.xy;
    if (target.x >= display.target.x || target.y >= display.target.y)
        return;
    // Nearest neighbour: the render pixel whose footprint holds this window pixel's centre.
    uvec2 source = min(uvec2((vec2(target) + 0.5) * vec2(display.source.xy) / vec2(display.target.xy)),
                       display.source.xy - 1u);
    vec4 sum = accumulation[source.y * display.source.x + source.x];
    vec3 mean = sum.w > 0.0 ? sum.rgb / sum.w : vec3(0.0);
    vec3 encoded = display_encode(mean, display.tone.x, display.source.z);
    if ((display.source.w & RS_DISPLAY_BGRA) != 0u)
        encoded = encoded.bgr;
    pixels[target.y * display.target.x + target.x] = packUnorm4x8(vec4(encoded, 1.0));
}
