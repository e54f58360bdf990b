// The benchmark's trace-only kernels through bench::GpuTracer, both backends: shaders/trace_rays.comp on
// raystack's BVH, and shaders/trace_rays_rq.comp on the driver's acceleration structure (built by
// host/gpu/acceleration_structure.cpp) where the device offers VK_KHR_ray_query (Mesa 25 lavapipe does, Mesa
// 22.3 does not: tools/mesa_side_by_side.sh runs these tests on both; elsewhere the ray-query cases report
// themselves SKIPPED with the reason). Each is checked against independent answers: analytic distances on a
// known quad, and the CPU traversal of host/bvh ray by ray on generated scenes.
//
// Rays that graze an edge may go either way: raystack's kernel runs the CPU's arithmetic but the shader
// compiler may fuse multiply-adds, and the driver's triangle test is not raystack's watertight one. Such rays
// (by barycentric distance to an edge) are allowed, at most 0.1% of a batch; for the driver's traversal also
// equal-distance hits on the neighbouring triangle of a shared edge (ties). Every other ray must give the
// same primitive and distance.
#include <cmath>
#include <cstring>
#include <limits>
#include <ostream>
#include <span>

#include <gtest/gtest.h>

#include "bench/agreement.h"
#include "bench/bench_scenes.h"
#include "bench/cpu_tracer.h"
#include "bench/gpu_tracer.h"
#include "bench/ray_batches.h"
#include "bench/ray_order.h"
#include "bench/traced_scene.h"
#include "bvh/bvh_traversal.h"
#include "gpu/vk_check.h"
#include "gpu/vulkan_context.h"
#include "support/trace_agreement.h"

namespace rs::bench {

// For gtest's test names and messages (found by argument-dependent lookup, so outside the unnamed namespace).
void PrintTo(TraceBackend backend, std::ostream* os) { *os << (backend == TraceBackend::bvh ? "bvh" : "ray_query"); }

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

ContextOptions options_for(TraceBackend backend)
{
    ContextOptions o{true, std::nullopt};
    o.ray_query = backend == TraceBackend::ray_query;
    return o;
}

class BenchTraceGpu : public ::testing::TestWithParam<TraceBackend> {
protected:
    VulkanContext context{options_for(GetParam())};
    bool ray_query() const { return GetParam() == TraceBackend::ray_query; }
    void SetUp() override
    {
        if (ray_query() && !context.ray_query_enabled())
            GTEST_SKIP() << "ray query: not offered by this device (" << context.info().name << ", "
                         << context.info().driver_info << "; Mesa 25 lavapipe has it: tools/mesa_side_by_side.sh run ...)";
    }
    void TearDown() override { EXPECT_EQ(context.validation_messages(), 0u) << "Vulkan validation messages"; }

    // Traces `rays` on the GPU and on the CPU and expects them to agree (edge cases aside).
    void expect_agreement(const BenchScene& scene, const std::vector<gpu::TraceRay>& rays, bool any_hit,
                          RayOrdering ordering = RayOrdering::as_given)
    {
        ASSERT_FALSE(rays.empty());
        const TracedScene traced = prepare_scene(scene.positions, {});
        GpuTracer tracer(context, traced, GetParam());
        EXPECT_EQ(tracer.backend(), GetParam());
        tracer.set_rays(rays);
        EXPECT_GT(tracer.trace(any_hit, ordering), 0.0);
        const Agreement a = test::agreement_with_cpu(traced, scene.positions, rays, tracer.hits(), any_hit);
        EXPECT_EQ(a.other, 0u) << a.summary();
        EXPECT_EQ(a.ends, 0u) << a.summary();
        // The generated scenes have no coincident triangles: raystack's own kernel must see no ties at all.
        EXPECT_LE(a.ties, ray_query() ? rays.size() / 1000 : 0u) << a.summary();
        EXPECT_LE(a.edges, rays.size() / 1000) << a.summary();
    }
};

TEST_P(BenchTraceGpu, QuadHitsAtTheAnalyticDistance)
{
    // Two triangles: the square [-1, 1]^2 at z = -2, split along y = x; input order 0 (below the diagonal), 1.
    BenchScene scene;
    scene.positions = {{-1, -1, -2}, {1, -1, -2}, {1, 1, -2}, {-1, -1, -2}, {1, 1, -2}, {-1, 1, -2}};
    const TracedScene traced = prepare_scene(scene.positions, {});
    std::vector<gpu::TraceRay> rays;
    for (int i = 0; i < 40; ++i) {
        const float x = -1.5f + 3.0f * (float(i % 8) + 0.37f) / 8.0f;
        const float y = -1.5f + 3.0f * (float(i / 8) + 0.61f) / 5.0f;
        rays.push_back({glm::vec3(x, y, 1.0f), 0.0f, glm::vec3(0, 0, -1), kInf}); // t = 3 where it hits
    }
    rays.push_back({glm::vec3(0.5f, -0.5f, 1.0f), 0.0f, glm::vec3(0, 0, -1), 2.5f}); // ends before the quad
    rays.push_back({glm::vec3(0.5f, -0.5f, 1.0f), 3.5f, glm::vec3(0, 0, -1), kInf}); // starts behind it
    rays.push_back({glm::vec3(0.5f, -0.5f, 1.0f), 0.0f, glm::vec3(0, 0, -2), kInf}); // t in direction lengths: 1.5
    rays.push_back({glm::vec3(-0.5f, 0.5f, -3.0f), 0.0f, glm::vec3(0, 0, 1), kInf}); // from behind: no culling, t = 1
    GpuTracer tracer(context, traced, GetParam());
    tracer.set_rays(rays);
    tracer.trace(false);
    const std::vector<gpu::TraceHit> hits = tracer.hits();
    ASSERT_EQ(hits.size(), rays.size());
    // raystack's kernel computes t as the CPU does; the driver's own triangle test only to float precision.
    const float tolerance = ray_query() ? 1e-5f : 1e-6f;
    int hit_count = 0;
    for (std::size_t i = 0; i < 40; ++i) {
        const glm::vec3 o = rays[i].origin;
        const bool inside = std::abs(o.x) < 1.0f && std::abs(o.y) < 1.0f;
        if (!inside) {
            EXPECT_EQ(hits[i].primitive, gpu::RS_TRACE_MISS) << "ray " << i;
            EXPECT_EQ(hits[i].t, kInf) << "ray " << i;
            continue;
        }
        ++hit_count;
        EXPECT_EQ(hits[i].primitive, o.y < o.x ? 0u : 1u) << "ray " << i;
        EXPECT_NEAR(hits[i].t, 3.0f, tolerance) << "ray " << i;
    }
    EXPECT_GT(hit_count, 5);
    EXPECT_LT(hit_count, 35);
    EXPECT_EQ(hits[40].primitive, gpu::RS_TRACE_MISS);
    EXPECT_EQ(hits[41].primitive, gpu::RS_TRACE_MISS);
    EXPECT_EQ(hits[42].primitive, 0u);
    EXPECT_NEAR(hits[42].t, 1.5f, tolerance);
    EXPECT_EQ(hits[43].primitive, 1u);
    EXPECT_NEAR(hits[43].t, 1.0f, tolerance);

    // Any-hit: the same rays say blocked exactly where they hit, with t = t_max.
    tracer.trace(true);
    const std::vector<gpu::TraceHit> blocked = tracer.hits();
    for (std::size_t i = 0; i < rays.size(); ++i) {
        EXPECT_EQ(blocked[i].primitive != gpu::RS_TRACE_MISS, hits[i].primitive != gpu::RS_TRACE_MISS) << "ray " << i;
        if (blocked[i].primitive != gpu::RS_TRACE_MISS) {
            EXPECT_EQ(blocked[i].t, rays[i].t_max);
        }
    }
}

TEST_P(BenchTraceGpu, PrimaryAndIncoherentRaysMatchTheCpuTraversal)
{
    const BenchScene scene = generate_scene(Generator::displaced_sphere, 3000, 5);
    expect_agreement(scene, primary_rays(scene.camera, 48, 32), false);
    expect_agreement(scene, incoherent_rays(scene.bounds(), 2000, 5), false);
}

TEST_P(BenchTraceGpu, DiffuseAndShadowRaysMatchTheCpuTraversal)
{
    const BenchScene scene = generate_scene(Generator::box_city, 3000, 5);
    const TracedScene traced = prepare_scene(scene.positions, {});
    const std::vector<gpu::TraceRay> primary = primary_rays(scene.camera, 48, 32);
    const std::vector<gpu::TraceHit> hits = trace_on_cpu(traced, primary, false);
    expect_agreement(scene, diffuse_rays(primary, hits, scene.positions, 5), false);
    // Bounces between the boxes and the ground; the light is above the city, so some points are in shadow.
    expect_agreement(scene, shadow_rays(primary, hits, scene.positions, scene.light), true);
}

// Rays traced in their origins' Morton order (bench/ray_order.h) give every ray the hit it gets as given, at
// its own index, bit for bit: closest and any hit, with origins inside and outside the scene's bounds, in a
// batch over one submission (GpuTracer::rays_per_submission), so that the later submissions read the order
// the first one wrote.
TEST_P(BenchTraceGpu, RaysReorderedByOriginGetTheHitsTheyGetAsGiven)
{
    const BenchScene scene = generate_scene(Generator::random_triangles, 3000, 11);
    Bounds wide = scene.bounds();
    wide.min -= scene.bounds().extent();
    wide.max += scene.bounds().extent();
    std::vector<gpu::TraceRay> rays = incoherent_rays(scene.bounds(), 4000, 11);
    const std::vector<gpu::TraceRay> outside = incoherent_rays(wide, 1000, 12);
    rays.insert(rays.end(), outside.begin(), outside.end());
    expect_agreement(scene, rays, false, RayOrdering::by_origin);

    const TracedScene traced = prepare_scene(scene.positions, {});
    GpuTracer tracer(context, traced, GetParam());
    std::vector<gpu::TraceRay> many;
    while (many.size() <= GpuTracer::rays_per_submission)
        many.insert(many.end(), rays.begin(), rays.end());
    for (const std::vector<gpu::TraceRay>* batch : {&rays, &many}) {
        tracer.set_rays(*batch);
        for (bool any_hit : {false, true}) {
            tracer.trace(any_hit, RayOrdering::as_given);
            const std::vector<gpu::TraceHit> as_given = tracer.hits();
            tracer.trace(any_hit, RayOrdering::by_origin);
            const std::vector<gpu::TraceHit> by_origin = tracer.hits();
            ASSERT_EQ(by_origin.size(), batch->size());
            std::size_t hits = 0, differ = 0;
            for (std::size_t i = 0; i < batch->size(); ++i) {
                differ += by_origin[i].primitive != as_given[i].primitive || by_origin[i].t != as_given[i].t;
                hits += as_given[i].primitive != gpu::RS_TRACE_MISS;
            }
            EXPECT_EQ(differ, 0u) << batch->size() << " rays, " << (any_hit ? "any hit" : "closest hit");
            EXPECT_GT(hits, batch->size() / 10) << "too few hits to compare";
        }
    }
}

// The three passes alone: the order they leave is a permutation of the rays whose cells, computed on the CPU
// by the same function, never decrease along it, with each slot's copy of its ray beside it; for batches of one ray, of one workgroup and a bit, and of
// many cells per scan invocation, with origins outside the grid and not finite.
TEST(RayOrderPasses, LeaveAPermutationOfTheRaysInTheirCellsOrder)
{
    VulkanContext context{ContextOptions{true, std::nullopt}};
    const glm::vec3 lo(-2.0f, 0.0f, 1.0f), hi(3.0f, 1.0f, 1.0f); // flat along z
    RayOrder order(context, lo, hi);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t count : {std::size_t(1), std::size_t(gpu::RS_ORDER_WORKGROUP_SIZE + 3), std::size_t(70000)}) {
        Bounds box;
        box.extend(lo - glm::vec3(1.0f));
        box.extend(hi + glm::vec3(1.0f));
        std::vector<gpu::TraceRay> rays = incoherent_rays(box, count, count);
        if (count > 1)
            rays[count / 2].origin = glm::vec3(nan, 0.5f, kInf);
        const Buffer buffer = make_device_buffer(context, std::as_bytes(std::span(rays)), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
        order.set_rays(buffer, rays.size());
        EXPECT_EQ(order.params().counts.y, RayOrder::bits_for(count));
        for (int pass = 0; pass < 2; ++pass) { // the second over the first's cells and slots
            context.submit_and_wait([&](VkCommandBuffer cmd) { order.record(cmd); });
            std::vector<std::uint32_t> slots(count);
            download(context, order.order(), std::as_writable_bytes(std::span(slots)));
            std::vector<gpu::TraceRay> sorted(count);
            download(context, order.sorted(), std::as_writable_bytes(std::span(sorted)));
            std::vector<bool> taken(count, false);
            std::uint32_t previous_cell = 0;
            for (std::size_t s = 0; s < count; ++s) {
                ASSERT_LT(slots[s], count) << "slot " << s;
                ASSERT_FALSE(taken[slots[s]]) << "ray " << slots[s] << " twice";
                taken[slots[s]] = true;
                ASSERT_EQ(std::memcmp(&sorted[s], &rays[slots[s]], sizeof(gpu::TraceRay)), 0) << "slot " << s << ": not a copy of its ray";
                const std::uint32_t cell = gpu::ray_order_cell(rays[slots[s]].origin, order.params());
                ASSERT_LT(cell, order.params().counts.z);
                ASSERT_GE(cell, previous_cell) << "slot " << s << " of " << count;
                previous_cell = cell;
            }
        }
    }
    EXPECT_EQ(context.validation_messages(), 0u) << "Vulkan validation messages";
}

// The traversal's two loop shapes (lib/traverse.glsl: a node or a leaf per turn, or inner nodes in a loop
// of their own, RS_SPEC_WHILE_WHILE, which specialization_with allows over texel arrays only) on the same
// scene and rays: each agrees with the CPU traversal, and the two give the same primitive and the same
// distance, bit for bit, for every ray (they visit the same nodes, in another order of turns only).
TEST(BenchTraceLoops, BothLoopShapesMatchTheCpuTraversalAndEachOther)
{
    VulkanContext context{ContextOptions{true, std::nullopt}};
    const BenchScene scene = generate_scene(Generator::random_triangles, 3000, 7);
    const TracedScene traced = prepare_scene(scene.positions, {});
    const std::vector<gpu::TraceRay> primary = primary_rays(scene.camera, 48, 32);
    const std::vector<gpu::TraceHit> primary_hits = trace_on_cpu(traced, primary, false);
    const std::vector<gpu::TraceRay> incoherent = incoherent_rays(scene.bounds(), 2000, 7);
    const std::vector<gpu::TraceRay> shadow = shadow_rays(primary, primary_hits, scene.positions, scene.light);
    for (const auto& [rays, any_hit] : {std::pair{&incoherent, false}, std::pair{&shadow, true}}) {
        std::vector<gpu::TraceHit> by_shape[2];
        for (bool while_while : {false, true}) {
            GpuTracer tracer(context, traced, TraceBackend::bvh, {}, while_while);
            if (!tracer.storage_windows().texel_arrays)
                GTEST_SKIP() << "the while-while loop runs only over texel arrays, which this device does not read ("
                             << context.info().name << ")";
            tracer.set_rays(*rays);
            tracer.trace(any_hit);
            by_shape[while_while] = tracer.hits();
            const Agreement a = test::agreement_with_cpu(traced, scene.positions, *rays, by_shape[while_while], any_hit);
            EXPECT_EQ(a.other + a.ends + a.ties, 0u) << (while_while ? "while-while: " : "if-if: ") << a.summary();
            EXPECT_LE(a.edges, rays->size() / 1000) << a.summary();
        }
        ASSERT_EQ(by_shape[0].size(), by_shape[1].size());
        std::size_t hits = 0;
        for (std::size_t i = 0; i < by_shape[0].size(); ++i) {
            EXPECT_EQ(by_shape[0][i].primitive, by_shape[1][i].primitive) << "ray " << i;
            EXPECT_EQ(by_shape[0][i].t, by_shape[1][i].t) << "ray " << i;
            hits += by_shape[0][i].primitive != gpu::RS_TRACE_MISS;
        }
        EXPECT_GT(hits, rays->size() / 10) << (any_hit ? "shadow" : "incoherent") << " rays: too few hits to compare";
    }
    EXPECT_EQ(context.validation_messages(), 0u) << "Vulkan validation messages";
}

INSTANTIATE_TEST_SUITE_P(Backends, BenchTraceGpu, ::testing::Values(TraceBackend::bvh, TraceBackend::ray_query),
                         [](const ::testing::TestParamInfo<TraceBackend>& info) {
                             return info.param == TraceBackend::bvh ? std::string("OwnBvh") : std::string("RayQuery");
                         });

// Without ray queries on the context (every device, Mesa 22.3 included) the backend refuses with the reason.
TEST(RayQueryBackend, RefusesAContextWithoutRayQueries)
{
    VulkanContext plain{ContextOptions{true, std::nullopt}};
    EXPECT_FALSE(plain.ray_query_enabled());
    BenchScene scene;
    scene.positions = {{-1, -1, -2}, {1, -1, -2}, {1, 1, -2}};
    const TracedScene traced = prepare_scene(scene.positions, {});
    try {
        GpuTracer tracer(plain, traced, TraceBackend::ray_query);
        ADD_FAILURE() << "the ray-query backend was made on a context without ray queries";
    } catch (const GpuError& e) {
        EXPECT_NE(std::string(e.what()).find("ray query: not offered by this device"), std::string::npos) << e.what();
    }
    EXPECT_EQ(plain.validation_messages(), 0u);
}

} // namespace
} // namespace rs::bench

