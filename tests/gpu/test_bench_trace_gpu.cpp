// The benchmark's trace-only kernel (shaders/trace_rays.comp through bench::GpuTracer) against independent
// answers: analytic distances on a known quad, and the CPU traversal of host/bvh ray by ray on generated
// scenes. The two traversals run the same arithmetic, but the shader compiler may fuse multiply-adds, so a
// ray that grazes an edge may go either way: such rays (checked by their barycentric distance to an edge)
// are allowed, at most 0.1% of a batch, and every other ray must give the same primitive and distance.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "bench/agreement.h"
#include "bench/bench_scenes.h"
#include "bench/cpu_tracer.h"
#include "bench/gpu_tracer.h"
#include "bench/ray_batches.h"
#include "bench/traced_scene.h"
#include "gpu/vulkan_context.h"

namespace rs::bench {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

class BenchTraceGpu : public ::testing::Test {
protected:
    VulkanContext context{ContextOptions{true, std::nullopt}};
    void TearDown() override { EXPECT_EQ(context.validation_messages(), 0u) << "Vulkan validation messages"; }

    // Traces `rays` on the GPU and on the CPU and expects them to agree (edge cases aside).
    void expect_agreement(const BenchScene& scene, const std::vector<gpu::TraceRay>& rays, bool any_hit)
    {
        ASSERT_FALSE(rays.empty());
        const TracedScene traced = prepare_scene(scene.positions, {});
        GpuTracer tracer(context, traced);
        tracer.set_rays(rays);
        EXPECT_GT(tracer.trace(any_hit), 0.0);
        const std::vector<gpu::TraceHit> gpu_hits = tracer.hits();
        const std::vector<gpu::TraceHit> cpu_hits = trace_on_cpu(traced, rays, any_hit);
        std::size_t hits = 0;
        for (const gpu::TraceHit& h : cpu_hits)
            hits += h.primitive != gpu::RS_TRACE_MISS;
        EXPECT_GT(hits, rays.size() / 10) << "too few hits for the comparison to mean much";
        EXPECT_LT(hits, rays.size()) << "every ray hit: misses are untested";
        const Agreement a = compare_hits(rays, gpu_hits, cpu_hits, scene.positions, any_hit);
        EXPECT_EQ(a.other, 0u) << a.summary();
        EXPECT_EQ(a.ties, 0u) << a.summary(); // these scenes have no coincident triangles
        EXPECT_LE(a.edges, rays.size() / 1000) << a.summary();
    }
};

TEST_F(BenchTraceGpu, QuadHitsAtTheAnalyticDistance)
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
    rays.push_back({glm::vec3(0.5f, -0.5f, 1.0f), 0.0f, glm::vec3(0, 0, -1), 2.5f});  // ends before the quad
    rays.push_back({glm::vec3(0.5f, -0.5f, 1.0f), 3.5f, glm::vec3(0, 0, -1), kInf});  // starts behind it
    rays.push_back({glm::vec3(0.5f, -0.5f, 1.0f), 0.0f, glm::vec3(0, 0, -2), kInf});  // t in direction lengths: 1.5
    GpuTracer tracer(context, traced);
    tracer.set_rays(rays);
    tracer.trace(false);
    const std::vector<gpu::TraceHit> hits = tracer.hits();
    ASSERT_EQ(hits.size(), rays.size());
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
        EXPECT_NEAR(hits[i].t, 3.0f, 1e-6f) << "ray " << i;
    }
    EXPECT_GT(hit_count, 5);
    EXPECT_LT(hit_count, 35);
    EXPECT_EQ(hits[40].primitive, gpu::RS_TRACE_MISS);
    EXPECT_EQ(hits[41].primitive, gpu::RS_TRACE_MISS);
    EXPECT_EQ(hits[42].primitive, 0u);
    EXPECT_NEAR(hits[42].t, 1.5f, 1e-6f);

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

TEST_F(BenchTraceGpu, PrimaryAndIncoherentRaysMatchTheCpuTraversal)
{
    const BenchScene scene = generate_scene(Generator::displaced_sphere, 3000, 5);
    expect_agreement(scene, primary_rays(scene.camera, 48, 32), false);
    expect_agreement(scene, incoherent_rays(scene.bounds(), 2000, 5), false);
}

TEST_F(BenchTraceGpu, DiffuseAndShadowRaysMatchTheCpuTraversal)
{
    const BenchScene scene = generate_scene(Generator::box_city, 3000, 5);
    const TracedScene traced = prepare_scene(scene.positions, {});
    const std::vector<gpu::TraceRay> primary = primary_rays(scene.camera, 48, 32);
    const std::vector<gpu::TraceHit> hits = trace_on_cpu(traced, primary, false);
    expect_agreement(scene, diffuse_rays(primary, hits, scene.positions, 5), false);
    // Bounces between the boxes and the ground; the light is above the city, so some points are in shadow.
    expect_agreement(scene, shadow_rays(primary, hits, scene.positions, scene.light), true);
}

} // namespace
} // namespace rs::bench
