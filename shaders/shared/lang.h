// The bridge that lets every shaders/shared/*.h be valid C++ (host side) and valid GLSL 4.60 (included by
// the compute shaders through GL_GOOGLE_include_directive) at once. Each shared header includes it, then
// wraps only its own content in namespace rs::gpu on the C++ side (the namespace lines sit in
// #ifdef __cplusplus blocks of their own, since GLSL has no namespaces).
//
// C++ side: the GLSL types and built-in functions the shared code uses, from glm (which follows GLSL's
// names and semantics), and GLSL's bit casts through std::bit_cast (glm's own type-pun through a union);
// all in namespace rs::gpu, so that they stand in for GLSL's built-ins there and nowhere else. std::abs
// sits beside glm::abs so that abs(float) is the non-template std::abs, as it was for a header that named
// it; glm's sqrt, floor, sin, cos, acos and atan already bring std's scalar overloads along.
//
// Macros, for the constructs the two languages spell differently:
//   RS_CONST(type, name, value)  a compile-time constant (inline constexpr / const)
//   RS_FN                        before a shared function (inline in C++, so headers can define them)
//   RS_OUT(T), RS_INOUT(T)       a parameter the function writes (T& / out T, inout T)
// They are defined once, under the include guard, for every includer and never #undef'd: a header that
// undefined one would leave the headers included after it without (the guard stops a second definition).
#ifndef RAYSTACK_SHADERS_SHARED_LANG_H
#define RAYSTACK_SHADERS_SHARED_LANG_H

#ifdef __cplusplus
#include <bit>
#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>

namespace rs::gpu {
using uint = std::uint32_t;
using glm::ivec3;
using glm::uvec4;
using glm::vec2;
using glm::vec3;
using glm::vec4;

using glm::abs;
using std::abs;
using glm::acos;
using glm::atan; // atan(y, x) is GLSL's two-argument arc tangent, std::atan2
using glm::clamp;
using glm::cos;
using glm::cross;
using glm::dot;
using glm::floor;
using glm::length;
using glm::max;
using glm::min;
using glm::mix;
using glm::normalize;
using glm::pow;
using glm::sin;
using glm::sqrt;

// GLSL 4.60, 8.3: the bits of a float as an integer and back, exactly (C++20 std::bit_cast).
inline int floatBitsToInt(float v) { return std::bit_cast<int>(v); }
inline uint floatBitsToUint(float v) { return std::bit_cast<uint>(v); }
inline float intBitsToFloat(int v) { return std::bit_cast<float>(v); }
inline float uintBitsToFloat(uint v) { return std::bit_cast<float>(v); }
// GLSL 4.60, 8.8: bit n of the result is bit 31 - n of v.
inline uint bitfieldReverse(uint v)
{
    v = ((v >> 1) & 0x55555555u) | ((v & 0x55555555u) << 1);
    v = ((v >> 2) & 0x33333333u) | ((v & 0x33333333u) << 2);
    v = ((v >> 4) & 0x0f0f0f0fu) | ((v & 0x0f0f0f0fu) << 4);
    v = ((v >> 8) & 0x00ff00ffu) | ((v & 0x00ff00ffu) << 8);
    return (v >> 16) | (v << 16);
}
} // namespace rs::gpu

#define RS_CONST(type, name, value) inline constexpr type name = value
#define RS_FN inline
#define RS_OUT(T) T&
#define RS_INOUT(T) T&
#else
#define RS_CONST(type, name, value) const type name = value
#define RS_FN
#define RS_OUT(T) out T
#define RS_INOUT(T) inout T
#endif

#endif
