// A vertex tangent (unit xyz, handedness w = +1 or -1, glTF 2.0 3.7.2.1 TANGENT) packed into the bits of
// one float: the otherwise unused w of TriangleShading's n0 / n1 / n2 (layout.h), so that tangents cost no
// memory. Shared by the host (packed_scene.cpp encodes) and the shaders (surface.glsl decodes).
//
// The direction is octahedral-encoded (Cigolle et al., "A Survey of Efficient Representations for
// Independent Unit Vectors", JCGT 3(2), 2014, section 3.2) with 14 bits per coordinate, a worst-case error
// of about 2e-4 rad. Bit layout of the 32-bit word:
//   bits 0..13   octahedral x, unorm over [-1, 1]
//   bits 14..27  octahedral y
//   bit  28      0
//   bit  29      1: a tangent is present (a word without it, e.g. the 0.0 that untangented triangles
//                store, decodes to vec4(0))
//   bit  30      0
//   bit  31      1: handedness w = -1
// Bit 29 set and bit 30 clear put the float's exponent field in [64, 127]: the word is always a finite,
// normal float, never a NaN, an infinity or a denormal that a copy or a driver could alter.
#ifndef RAYSTACK_SHADERS_SHARED_TANGENT_ENCODING_H
#define RAYSTACK_SHADERS_SHARED_TANGENT_ENCODING_H

#include "shared/lang.h"

#ifdef __cplusplus
namespace rs::gpu {
#endif

#define RS_TANGENT_BITS 14u
#define RS_TANGENT_MAX 16383.0f // 2^14 - 1
#define RS_TANGENT_PRESENT 0x20000000u
#define RS_TANGENT_NEGATIVE 0x80000000u

RS_FN uint tangent_word(uint qx, uint qy, float w)
{
    return qx | (qy << RS_TANGENT_BITS) | RS_TANGENT_PRESENT | (w < 0.0f ? RS_TANGENT_NEGATIVE : 0u);
}

// The tangent (unit xyz, w = +1 or -1) of a packed float, or vec4(0) when none was stored.
RS_FN vec4 decode_tangent(float packed)
{
    uint bits = floatBitsToUint(packed);
    if ((bits & RS_TANGENT_PRESENT) == 0u)
        return vec4(0.0f);
    const uint mask = (1u << RS_TANGENT_BITS) - 1u;
    vec2 p = vec2(float(bits & mask), float((bits >> RS_TANGENT_BITS) & mask)) * (2.0f / RS_TANGENT_MAX) - 1.0f;
    vec3 v = vec3(p.x, p.y, 1.0f - abs(p.x) - abs(p.y));
    if (v.z < 0.0f) {
        vec2 unfolded = vec2(1.0f - abs(p.y), 1.0f - abs(p.x));
        v.x = p.x >= 0.0f ? unfolded.x : -unfolded.x;
        v.y = p.y >= 0.0f ? unfolded.y : -unfolded.y;
    }
    return vec4(normalize(v), (bits & RS_TANGENT_NEGATIVE) != 0u ? -1.0f : 1.0f);
}

// t: xyz a unit vector, w the handedness (negative means -1). Returns the packed float. Of the four grid
// points around the projected point, the one that decodes closest to t is kept (Cigolle et al.'s "precise"
// variant), which halves the error of plain rounding.
RS_FN float encode_tangent(vec4 t)
{
    float l1 = abs(t.x) + abs(t.y) + abs(t.z);
    vec2 p = l1 > 0.0f ? vec2(t.x, t.y) / l1 : vec2(1.0f, 0.0f);
    if (t.z < 0.0f) {
        vec2 folded = vec2(1.0f - abs(p.y), 1.0f - abs(p.x));
        p = vec2(p.x >= 0.0f ? folded.x : -folded.x, p.y >= 0.0f ? folded.y : -folded.y);
    }
    vec2 q = (clamp(p, vec2(-1.0f), vec2(1.0f)) * 0.5f + 0.5f) * RS_TANGENT_MAX;
    uint best = tangent_word(uint(floor(q.x + 0.5f)), uint(floor(q.y + 0.5f)), t.w);
    float best_dot = -2.0f;
    for (int i = 0; i < 4; ++i) {
        uint qx = uint(min(floor(q.x) + float(i & 1), RS_TANGENT_MAX));
        uint qy = uint(min(floor(q.y) + float(i >> 1), RS_TANGENT_MAX));
        uint word = tangent_word(qx, qy, t.w);
        float d = dot(vec3(decode_tangent(uintBitsToFloat(word))), vec3(t.x, t.y, t.z));
        if (d > best_dot) {
            best_dot = d;
            best = word;
        }
    }
    return uintBitsToFloat(best);
}

#ifdef __cplusplus
} // namespace rs::gpu
#endif
#endif
