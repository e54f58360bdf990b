// How the device stores a primitive (layout.h's Triangle): 40 bytes in two arrays in leaf order, where the
// Triangle record itself, padded for std430, took 48.
//   PrimitiveVertices[] (binding RS_BINDING_TRIANGLES), 36 bytes: the only data the traversal loop reads for
//     a triangle-only scene without hit filters.
//   uint[] (binding RS_BINDING_PRIMITIVE_ATTRIBUTES), 4 bytes: the material index and the flags in one word,
//     read in the loop only for hit filters and analytic shapes (compiled out of scenes without them,
//     RS_SPEC_HIT_FILTER and RS_SPEC_ANALYTIC), and when a hit is shaded.
// A primitive's index in the scene (its source) is not on the device: hits report leaf slots, which the host
// maps back (PackedScene::sources). Valid C++ and GLSL like shared/layout.h.
#ifndef RAYSTACK_SHADERS_SHARED_PRIMITIVE_STORAGE_H
#define RAYSTACK_SHADERS_SHARED_PRIMITIVE_STORAGE_H

#include "shared/lang.h"
#include "shared/layout.h"

#ifdef __cplusplus
#include <cstddef>
namespace rs::gpu {
#endif

// v0, v1, v2 as nine floats: a struct of scalars has 4-byte alignment in std430 (GLSL 4.60, 7.6.2.2), so
// the array's stride is 36 bytes, not the 48 of three vec3s.
struct PrimitiveVertices {
    float v[9];
};

// The attribute word: the material index in the low RS_MATERIAL_INDEX_BITS bits, the flags above them.
RS_CONST(uint, RS_MATERIAL_INDEX_BITS, 24u);
RS_CONST(uint, RS_MATERIAL_INDEX_LIMIT, 1u << RS_MATERIAL_INDEX_BITS); // the most materials a scene may have

RS_FN uint primitive_attributes(Triangle t)
{
    return t.material | (t.flags << RS_MATERIAL_INDEX_BITS);
}

RS_FN PrimitiveVertices primitive_vertices(Triangle t)
{
    PrimitiveVertices p;
    p.v[0] = t.v0.x;
    p.v[1] = t.v0.y;
    p.v[2] = t.v0.z;
    p.v[3] = t.v1.x;
    p.v[4] = t.v1.y;
    p.v[5] = t.v1.z;
    p.v[6] = t.v2.x;
    p.v[7] = t.v2.y;
    p.v[8] = t.v2.z;
    return p;
}

RS_FN Triangle stored_primitive(PrimitiveVertices p, uint attributes)
{
    Triangle t;
    t.v0 = vec3(p.v[0], p.v[1], p.v[2]);
    t.v1 = vec3(p.v[3], p.v[4], p.v[5]);
    t.v2 = vec3(p.v[6], p.v[7], p.v[8]);
    t.material = attributes & (RS_MATERIAL_INDEX_LIMIT - 1u);
    t.flags = attributes >> RS_MATERIAL_INDEX_BITS;
    return t;
}

#ifdef __cplusplus
static_assert(sizeof(PrimitiveVertices) == 36);
static_assert(((RS_TRIANGLE_HAS_NORMALS | RS_TRIANGLE_HIT_FILTERED | RS_PRIMITIVE_KIND_MASK) >> (32u - RS_MATERIAL_INDEX_BITS)) == 0u,
              "every primitive flag fits above the material index");
// Device bytes per primitive for tracing: its vertices and its attribute word.
inline constexpr std::size_t primitive_device_bytes = sizeof(PrimitiveVertices) + sizeof(uint);
} // namespace rs::gpu
#endif
#endif
