// Instancing (docs/instancing.md): what pack_scene stores once, the depth budget of the two levels, and the
// CPU two-level traversal against brute force over the same scene flattened into world space.
#include <cmath>
#include <cstring>
#include <optional>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "bvh/bvh_traversal.h"
#include "packed/packed_scene.h"
#include "shared/intersect_shapes.h"
#include "support/brute_force_trace.h"
#include "support/instanced_scene.h"
#include "support/test_scenes.h"

namespace rs {
namespace {

std::size_t mesh_triangles(const Scene& scene, std::uint32_t mesh) { return scene.meshes[mesh].triangles.size(); }

TEST(InstancingPack, RepeatedMeshIsStoredOnceAndEmittersStayFlattened)
{
    const Scene scene = test::instanced_scene();
    const PackedScene instanced = pack_scene(scene);
    const PackedScene flat = pack_scene(scene, {}, Instancing::never);
    const std::size_t copies = test::instanced_scene_placements().size();

    EXPECT_EQ(flat.instancing.instances, 0u);
    EXPECT_EQ(flat.triangles.size(), scene.triangle_count() + scene.shapes.size());
    EXPECT_EQ(instanced.instancing.instanced_meshes, 1u); // the lump; the emissive quad is placed twice but emits
    EXPECT_EQ(instanced.instancing.instances, copies + 1); // and the world BLAS
    EXPECT_EQ(instanced.instances.size(), copies + 1);
    EXPECT_EQ(instanced.instancing.blas_triangles, mesh_triangles(scene, 1));
    EXPECT_EQ(instanced.instancing.instanced_triangles, copies * mesh_triangles(scene, 1));
    EXPECT_EQ(instanced.triangles.size(), flat.triangles.size() - (copies - 1) * mesh_triangles(scene, 1));
    EXPECT_EQ(instanced.shading.size(), instanced.triangles.size());
    EXPECT_EQ(instanced.texcoords.size(), instanced.triangles.size());
    // Both emissive quads are in the emitter table, in world space.
    EXPECT_EQ(instanced.emitters.size(), 4u);
    EXPECT_EQ(flat.emitters.size(), 4u);

    // The instance records: the world BLAS first, with the identity; then the placements in scene order.
    EXPECT_EQ(instanced.instances[0].blas.w, gpu::RS_INSTANCE_WORLD);
    for (std::size_t i = 1; i < instanced.instances.size(); ++i) {
        const gpu::Instance& r = instanced.instances[i];
        EXPECT_EQ(r.blas.w, 1u);
        EXPECT_EQ(r.blas.z, mesh_triangles(scene, 1));
        ASSERT_LT(r.blas.x, instanced.bvh.nodes.size());
        const glm::mat4 m = test::instanced_scene_placements()[i - 1];
        for (int row = 0; row < 3; ++row)
            for (int c = 0; c < 4; ++c)
                EXPECT_FLOAT_EQ(r.object_to_world[row][c], m[c][row]);
        // world_to_object is the inverse: their product is the identity.
        for (int row = 0; row < 3; ++row) {
            glm::vec3 p(0.3f, -0.7f, 1.1f);
            glm::vec3 w(m * glm::vec4(p, 1.0f));
            float back = glm::dot(glm::vec3(r.world_to_object[row]), w) + r.world_to_object[row].w;
            EXPECT_NEAR(back, p[row], 1e-5f);
        }
    }
    // The frame constants tell the shaders which traversal to run.
    EXPECT_EQ(make_frame_params(*scene.camera, instanced, 8, 8, 0, false).options.w, copies + 1);
    EXPECT_EQ(make_frame_params(*scene.camera, flat, 8, 8, 0, false).options.w, 0u);
}

// The emitter table does not depend on the BVH: the instanced packing's world BLAS holds fewer primitives,
// so its leaf order differs, yet the same random number must pick the same emitter as in the flattened
// packing, or the path tracer's images differ sample by sample (tests/gpu/test_instancing_gpu.cpp).
TEST(InstancingPack, EmitterTableIsTheSameAsFlattened)
{
    const Scene scene = test::instanced_scene();
    const PackedScene instanced = pack_scene(scene);
    const PackedScene flat = pack_scene(scene, {}, Instancing::never);
    ASSERT_EQ(instanced.emitters.size(), flat.emitters.size());
    ASSERT_GT(flat.emitters.size(), 1u);
    for (std::size_t k = 0; k < flat.emitters.size(); ++k) {
        const gpu::Triangle& a = instanced.triangles[instanced.emitters[k].primitive];
        const gpu::Triangle& b = flat.triangles[flat.emitters[k].primitive];
        EXPECT_EQ(a.v0, b.v0) << "emitter " << k;
        EXPECT_EQ(a.v1, b.v1) << "emitter " << k;
        EXPECT_EQ(a.v2, b.v2) << "emitter " << k;
        EXPECT_EQ(instanced.emitters[k].cdf, flat.emitters[k].cdf) << "emitter " << k;
        EXPECT_EQ(instanced.emitters[k].pmf, flat.emitters[k].pmf) << "emitter " << k;
    }
}

TEST(InstancingPack, SceneWithoutRepeatedMeshesPacksExactlyAsFlattened)
{
    const Scene scene = test::showcase_scene();
    const PackedScene a = pack_scene(scene);
    const PackedScene b = pack_scene(scene, {}, Instancing::never);
    EXPECT_EQ(a.instancing.instances, 0u);
    ASSERT_EQ(a.bvh.nodes.size(), b.bvh.nodes.size());
    ASSERT_EQ(a.triangles.size(), b.triangles.size());
    EXPECT_EQ(std::memcmp(a.bvh.nodes.data(), b.bvh.nodes.data(), a.bvh.nodes.size() * sizeof(gpu::BvhNode)), 0);
    EXPECT_EQ(std::memcmp(a.triangles.data(), b.triangles.data(), a.triangles.size() * sizeof(gpu::Triangle)), 0);
    EXPECT_EQ(a.bvh.prim_order, b.bvh.prim_order);
    EXPECT_EQ(make_frame_params(*scene.camera, a, 8, 8, 0, false).options.w, 0u);
}

TEST(InstancingPack, BothLevelsFitTheTraversalStack)
{
    // The top level of n one-instance leaves needs 1 + ceil(log2 n) levels; the BLASes get the rest, and a
    // top-level leaf at depth Dt under a BLAS of depth Db needs Dt + Db - 2 stack entries.
    EXPECT_EQ(blas_depth_limit(1), gpu::RS_BVH_STACK_SIZE);
    EXPECT_EQ(blas_depth_limit(1000), gpu::RS_BVH_STACK_SIZE - 10);
    EXPECT_THROW(blas_depth_limit(std::size_t{1} << 63), std::length_error);

    Scene scene = test::instanced_scene();
    const PackedScene packed = pack_scene(scene);
    EXPECT_LE(packed.instancing.tlas_depth + packed.instancing.max_blas_depth, gpu::RS_BVH_STACK_SIZE + 2);
    EXPECT_GE(packed.instancing.tlas_depth, 4u); // 6 leaves

    // The builder honours max_depth, and refuses a depth that cannot hold the leaves.
    std::vector<glm::vec3> soup;
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (int t = 0; t < 3000; ++t) {
        glm::vec3 c(u(rng), u(rng), u(rng));
        soup.insert(soup.end(), {c, c + glm::vec3(0.01f, 0, 0), c + glm::vec3(0, 0.01f, 0)});
    }
    BvhBuildOptions options;
    options.max_depth = 11;
    EXPECT_LE(bvh_stats(build_bvh(soup, options), options).depth, 11u);
    options.max_depth = 8; // 3000 / 8 leaves need 10 levels
    EXPECT_THROW(build_bvh(soup, options), std::length_error);
}

glm::vec3 front_normal(const gpu::Triangle& tri, glm::vec3 bary)
{
    glm::vec3 p, n;
    gpu::surface_point(tri, bary, p, n);
    return n;
}

// Random rays from around the scene towards it, closest and any hit, through both levels, against every
// primitive of the flattened scene tested one by one. Rays that graze an edge may be decided differently in
// object and world space (the watertight test is exact in each space, not across them): at most 0.5% may
// disagree, and where both hit, distance and front-face normal must agree.
TEST(InstancingTraversal, ClosestAndAnyHitAgreeWithBruteForceOverTheFlattenedScene)
{
    const Scene scene = test::instanced_scene();
    const PackedScene instanced = pack_scene(scene);
    const PackedScene flat = pack_scene(scene, {}, Instancing::never);
    ASSERT_GT(instanced.instancing.instances, 0u);
    const SceneBvh bvh = scene_bvh(instanced);

    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    const int rays = 3000;
    int hits = 0, disagreements = 0, instanced_hits = 0, mirrored_hits = 0;
    for (int r = 0; r < rays; ++r) {
        glm::vec3 origin(4.0f * u(rng), 1.5f + 2.0f * u(rng), 4.0f * u(rng));
        glm::vec3 target(2.0f * u(rng), 0.5f + 0.5f * u(rng), 1.5f * u(rng));
        Ray ray{origin, glm::normalize(target - origin)};
        const std::optional<Hit> expected = test::brute_force_closest(flat.triangles, ray);
        const std::optional<Hit> got = trace_closest(bvh, ray);
        if (expected.has_value() != got.has_value()) {
            ++disagreements;
            continue;
        }
        EXPECT_EQ(trace_any(bvh, ray), expected.has_value()) << "ray " << r;
        if (!expected)
            continue;
        ++hits;
        ASSERT_LT(got->triangle, instanced.triangles.size());
        ASSERT_LT(got->instance, instanced.instances.size());
        if (std::abs(got->t - expected->t) > 1e-4f * std::max(1.0f, expected->t)) {
            ++disagreements;
            continue;
        }
        const WorldHit w = world_hit(instanced, *got);
        const glm::vec3 n_got = front_normal(w.primitive, w.bary);
        const glm::vec3 n_expected = front_normal(flat.triangles[expected->triangle], expected->bary);
        EXPECT_GT(glm::dot(n_got, n_expected), 0.999f) << "ray " << r << ", instance " << got->instance;
        EXPECT_EQ(w.primitive.material, flat.triangles[expected->triangle].material) << "ray " << r;
        if (got->instance > 0) {
            ++instanced_hits;
            mirrored_hits += got->instance >= 4; // placements 3 and 4 mirror
        }
        // A segment that ends just before the hit is free; one just past it is blocked.
        EXPECT_FALSE(trace_any(bvh, Ray{origin, ray.direction, 0.0f, expected->t * 0.999f}) &&
                     !test::brute_force_closest(flat.triangles, Ray{origin, ray.direction, 0.0f, expected->t * 0.999f}))
            << "ray " << r;
        EXPECT_TRUE(trace_any(bvh, Ray{origin, ray.direction, 0.0f, expected->t * 1.001f})) << "ray " << r;
    }
    EXPECT_LE(disagreements, rays / 200);
    EXPECT_GT(hits, rays / 3);
    EXPECT_GT(instanced_hits, rays / 10);
    EXPECT_GT(mirrored_hits, rays / 100);
}

} // namespace
} // namespace rs
