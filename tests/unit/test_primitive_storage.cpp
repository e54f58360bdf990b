// The stored form of a primitive (shared/primitive_storage.h): 36 bytes of vertices and a 4-byte attribute
// word on the device, put back together by the same function the shaders call.
#include <cstring>
#include <limits>

#include <gtest/gtest.h>

#include "packed/packed_scene.h"
#include "shared/primitive_storage.h"
#include "support/test_scenes.h"

namespace rs {
namespace {

gpu::Triangle round_trip(const gpu::Triangle& t)
{
    return gpu::stored_primitive(gpu::primitive_vertices(t), gpu::primitive_attributes(t));
}

TEST(PrimitiveStorage, EveryFlagAndTheLargestMaterialIndexSurviveTheAttributeWord)
{
    const gpu::uint flags[] = {0u,
                               gpu::RS_TRIANGLE_HAS_NORMALS,
                               gpu::RS_TRIANGLE_HIT_FILTERED,
                               gpu::RS_TRIANGLE_HAS_NORMALS | gpu::RS_TRIANGLE_HIT_FILTERED | gpu::RS_PRIMITIVE_DISK,
                               gpu::RS_PRIMITIVE_SPHERE,
                               gpu::RS_PRIMITIVE_PLANE,
                               gpu::RS_PRIMITIVE_KIND_MASK | gpu::RS_TRIANGLE_HIT_FILTERED};
    const gpu::uint materials[] = {0u, 1u, 12345u, gpu::RS_MATERIAL_INDEX_LIMIT - 1u};
    for (gpu::uint f : flags)
        for (gpu::uint m : materials) {
            gpu::Triangle t{{1, 2, 3}, m, {4, 5, 6}, f, {7, 8, 9}};
            const gpu::Triangle back = round_trip(t);
            EXPECT_EQ(back.material, m) << "flags " << f;
            EXPECT_EQ(back.flags, f) << "material " << m;
        }
}

TEST(PrimitiveStorage, VerticesAreKeptBitForBit)
{
    // Signed zeros, denormals, infinities (a sphere's unused components are whatever the packer wrote)
    // and ordinary values: the stored floats are the vertices' own bits.
    const float inf = std::numeric_limits<float>::infinity();
    const float tiny = std::numeric_limits<float>::denorm_min();
    gpu::Triangle t{{-0.0f, tiny, 1e30f}, 3u, {-inf, 0.1f, -2.5f}, 0u, {inf, -tiny, 7.0f}};
    const gpu::PrimitiveVertices v = gpu::primitive_vertices(t);
    const float expected[9] = {-0.0f, tiny, 1e30f, -inf, 0.1f, -2.5f, inf, -tiny, 7.0f};
    EXPECT_EQ(std::memcmp(v.v, expected, sizeof(expected)), 0);
    const gpu::Triangle back = gpu::stored_primitive(v, gpu::primitive_attributes(t));
    EXPECT_EQ(std::memcmp(&back.v0, &t.v0, sizeof(t.v0)), 0);
    EXPECT_EQ(std::memcmp(&back.v1, &t.v1, sizeof(t.v1)), 0);
    EXPECT_EQ(std::memcmp(&back.v2, &t.v2, sizeof(t.v2)), 0);
}

// Every primitive of a packed scene (triangles of four materials, with vertex normals) comes back from its
// stored form as it was packed, and its source is where the BVH put it.
TEST(PrimitiveStorage, PackedSceneRoundTripsAndKeepsItsSourcesOnTheHost)
{
    const PackedScene packed = pack_scene(test::showcase_scene());
    ASSERT_EQ(packed.sources.size(), packed.triangles.size());
    ASSERT_GT(packed.triangles.size(), 10u);
    bool some_flags = false, some_materials = false;
    for (std::size_t i = 0; i < packed.triangles.size(); ++i) {
        const gpu::Triangle& t = packed.triangles[i];
        const gpu::Triangle back = round_trip(t);
        EXPECT_EQ(std::memcmp(&back, &t, sizeof(t)), 0) << "primitive " << i;
        some_flags |= t.flags != 0u;
        some_materials |= t.material != 0u;
    }
    EXPECT_TRUE(some_flags && some_materials) << "the scene exercises flags and material indices";
    if (packed.instancing.instances == 0) {
        EXPECT_EQ(packed.sources, packed.bvh.prim_order);
    }
}

} // namespace
} // namespace rs
