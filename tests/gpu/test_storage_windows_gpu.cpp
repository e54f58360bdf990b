// Storage windows (shared/storage_windows.h, render/storage_windows.h): arrays over maxStorageBufferRange are
// bound as several descriptors of one buffer and read through lib/storage_windows.glsl's accessors. The
// device's windows (128 MiB on lavapipe) need scenes of millions of triangles, so these tests force small
// windows (a few hundred nodes and triangles each) on small scenes, then check the windowed kernels against
// independent answers: the bench kernel's closest and any-hit rays against the CPU traversal (host/bvh) and
// brute force over every triangle; renders through windows against renders without them (the same kernels
// but for the loads, so the images must be equal).
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bench/agreement.h"
#include "bench/bench_scenes.h"
#include "bench/cpu_tracer.h"
#include "bench/gpu_tracer.h"
#include "bench/ray_batches.h"
#include "bench/traced_scene.h"
#include "bvh/bvh_traversal.h"
#include "bvh/wide_bvh.h"
#include "gpu/compute_pipeline.h"
#include "gpu/vk_check.h"
#include "gpu/vulkan_context.h"
#include "packed/device_bvh.h"
#include "packed/packed_scene.h"
#include "render/renderer.h"
#include "render/storage_windows.h"
#include "shared/storage_windows.h"
#include "support/trace_agreement.h"
#include "support/brute_force_trace.h"
#include "support/instanced_scene.h"
#include "support/test_scenes.h"

namespace rs {
namespace {

// 2^8 4-wide nodes (112 bytes) and 2^10 triangles (48 bytes) per window; never texel arrays, which would
// read the nodes and triangles around the windows.
constexpr StorageWindowCaps kTraceWindows{256 * 112, 1024 * 48, false};
// 2^5 nodes and 2^8 primitives per window: the test scenes' 100-110 nodes (small scenes get small leaves,
// bvh_options_for) and 300-1000 primitives span several.
constexpr StorageWindowCaps kRenderWindows{32 * 112, 256 * 48, false};
// Storage buffers only, unwindowed.
constexpr StorageWindowCaps kStorageArrays{0, 0, false};

class StorageWindowsGpu : public ::testing::Test {
protected:
    VulkanContext context{ContextOptions{true, std::nullopt}};
    void TearDown() override { EXPECT_EQ(context.validation_messages(), 0u) << "Vulkan validation messages"; }

    // Traces `rays` and expects the CPU traversal's answers but for rays at shared edges (at most one in a
    // thousand, counted in `edges`); returns the hits.
    static std::vector<gpu::TraceHit> trace_against_cpu(bench::GpuTracer& tracer, const bench::TracedScene& traced,
                                                        const std::vector<glm::vec3>& positions,
                                                        const std::vector<gpu::TraceRay>& rays, bool any_hit, std::size_t& edges)
    {
        tracer.set_rays(rays);
        tracer.trace(any_hit);
        std::vector<gpu::TraceHit> hits = tracer.hits();
        const bench::Agreement a = test::agreement_with_cpu(traced, positions, rays, hits, any_hit);
        EXPECT_EQ(a.other, 0u) << a.summary();
        EXPECT_EQ(a.ends, 0u) << a.summary();
        EXPECT_EQ(a.ties, 0u) << a.summary();
        EXPECT_LE(a.edges, rays.size() / 1000) << a.summary();
        edges = a.edges;
        return hits;
    }

    // Traces `rays` through windows and expects the CPU traversal's answers, edge cases aside (rays at a
    // shared edge may go either way when the shader compiler fuses multiply-adds), and for closest hits
    // also brute force over every triangle.
    void expect_windowed_agreement(const bench::BenchScene& scene, const std::vector<gpu::TraceRay>& rays, bool any_hit)
    {
        // Leaves of one or two triangles (traversal cost 1), collapsed two binary levels to a wide node without
        // merging leaves (widen_bvh_two_levels), so that the nodes span three windows too.
        BvhBuildOptions small_leaves;
        small_leaves.traversal_cost = 1.0f;
        bench::TracedScene traced = bench::prepare_scene(scene.positions, small_leaves);
        const std::uint32_t root = 0;
        traced.wide_nodes = widen_bvh_two_levels(traced.bvh.nodes, std::span<const std::uint32_t>(&root, 1)).nodes;
        bench::GpuTracer tracer(context, traced, bench::TraceBackend::bvh, kTraceWindows);
        const StorageWindows& w = tracer.storage_windows();
        ASSERT_TRUE(w.windowed);
        ASSERT_EQ(w.primitive_shift, 10u);
        ASSERT_EQ(w.node_shift, 8u);
        // The scene spans at least three windows of each array, so every window but possibly the last is read.
        ASSERT_GT(traced.triangles.size(), 2u << w.primitive_shift);
        ASSERT_GT(traced.wide_nodes.size(), 2u << w.node_shift);
        std::size_t edges = 0;
        const std::vector<gpu::TraceHit> gpu_hits = trace_against_cpu(tracer, traced, scene.positions, rays, any_hit, edges);

        // Brute force: each ray against every triangle, independent of any BVH. Hits must name the same
        // triangle at the same distance (up to the contraction of the last bits), misses must miss.
        if (any_hit)
            return;
        std::size_t mismatches = 0;
        for (std::size_t i = 0; i < rays.size(); ++i) {
            const gpu::TraceRay& r = rays[i];
            const std::optional<Hit> b = test::brute_force_closest(traced.triangles, Ray{r.origin, r.direction, r.t_min, r.t_max});
            const std::uint32_t expected = b ? traced.triangles[b->triangle].source : gpu::RS_TRACE_MISS;
            if (gpu_hits[i].primitive != expected || (b && std::abs(gpu_hits[i].t - b->t) > 1e-5f * std::max(1.0f, b->t)))
                ++mismatches;
        }
        EXPECT_LE(mismatches, edges) << "rays that brute force decides otherwise, beyond the edge cases above";
    }

    Image render(const PackedScene& packed, const Camera& camera, const std::string& integrator, std::uint32_t spp,
                 StorageWindowCaps window_caps)
    {
        gpu::FrameParams frame = make_frame_params(camera, packed, 48, 36, 7u, spp > 1);
        Renderer renderer(context, packed, integrator, frame, TexturePath::automatic, window_caps);
        renderer.add_samples(spp);
        EXPECT_EQ(renderer.counts().nonfinite_samples, 0u);
        return renderer.mean();
    }

    // Two renders of one scene that differ only in how the kernels load: every pixel equal, and not all black.
    static void expect_equal_images(const Image& a, const Image& b, const std::string& what)
    {
        ASSERT_EQ(a.pixels.size(), b.pixels.size());
        std::size_t differing = 0;
        float brightest = 0.0f;
        for (std::size_t i = 0; i < a.pixels.size(); ++i) {
            differing += a.pixels[i] != b.pixels[i];
            brightest = std::max({brightest, a.pixels[i].r, a.pixels[i].g, a.pixels[i].b});
        }
        EXPECT_EQ(differing, 0u) << what << ": pixels that differ";
        EXPECT_GT(brightest, 0.05f) << what << ": the image is black, the comparison would prove nothing";
    }

    // The same scene rendered with windows of `window_caps` and without: equal images.
    void expect_render_through_windows(const Scene& scene, StorageWindowCaps window_caps, const std::vector<std::string>& integrators)
    {
        const PackedScene packed = pack_scene(scene);
        const std::size_t nodes = device_bvh(packed).nodes.size();
        const StorageWindows w = plan_storage_windows(context, nodes, packed.triangles.size(), window_caps);
        ASSERT_TRUE(w.windowed) << packed.triangles.size() << " primitives, " << nodes << " nodes";
        ASSERT_GT(packed.triangles.size(), 1u << w.primitive_shift);
        ASSERT_GT(nodes, 1u << w.node_shift);
        for (const std::string& integrator : integrators) {
            const std::uint32_t spp = integrator == "path" ? 4 : 1;
            expect_equal_images(render(packed, *scene.camera, integrator, spp, {}),
                                render(packed, *scene.camera, integrator, spp, window_caps), integrator + " through windows");
        }
    }
};

TEST_F(StorageWindowsGpu, ClosestHitsThroughWindowsMatchTheCpuTraversalAndBruteForce)
{
    const bench::BenchScene scene = bench::generate_scene(bench::Generator::displaced_sphere, 3000, 5);
    expect_windowed_agreement(scene, bench::primary_rays(scene.camera, 40, 30), false);
    expect_windowed_agreement(scene, bench::incoherent_rays(scene.bounds(), 1500, 5), false);
}

TEST_F(StorageWindowsGpu, AnyHitAndSecondaryRaysThroughWindowsMatchTheCpuTraversal)
{
    const bench::BenchScene scene = bench::generate_scene(bench::Generator::box_city, 3000, 5);
    const bench::TracedScene traced = bench::prepare_scene(scene.positions, {});
    const std::vector<gpu::TraceRay> primary = bench::primary_rays(scene.camera, 40, 30);
    const std::vector<gpu::TraceHit> hits = bench::trace_on_cpu(traced, primary, false);
    expect_windowed_agreement(scene, bench::diffuse_rays(primary, hits, scene.positions, 5), false);
    expect_windowed_agreement(scene, bench::shadow_rays(primary, hits, scene.positions, scene.light), true);
}

// Vertex normals, emitters and the path tracer's shading all read through the accessors. (Each integrator
// compiles twice, with and without windows: lavapipe takes minutes for the path tracer, so whitted, whose
// reads are raycast's, is left out.)
TEST_F(StorageWindowsGpu, RenderThroughWindowsEqualsRenderWithout)
{
    expect_render_through_windows(test::showcase_scene(), kRenderWindows, {"raycast", "path"});
}

// Two levels: the top level, the BLASes and their primitives all live in the windowed arrays.
TEST_F(StorageWindowsGpu, InstancedRenderThroughWindowsEqualsRenderWithout)
{
    expect_render_through_windows(test::instanced_scene(), kRenderWindows, {"raycast"});
}

// A scene over RS_STORAGE_WINDOWS windows is refused with one line naming the array, its size and the limit.
TEST_F(StorageWindowsGpu, SceneOverTheWindowsIsRefusedWithTheLimit)
{
    const bench::BenchScene scene = bench::generate_scene(bench::Generator::random_triangles, 3000, 5);
    const bench::TracedScene traced = bench::prepare_scene(scene.positions, {});
    try {
        bench::GpuTracer tracer(context, traced, bench::TraceBackend::bvh, StorageWindowCaps{0, 256 * 48}); // 4 windows: 1024 triangles
        ADD_FAILURE() << "3000 triangles were bound through 4 windows of 256";
    } catch (const DeviceLimitError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("over 4 storage windows"), std::string::npos) << what;
        EXPECT_NE(what.find("maxStorageBufferRange"), std::string::npos) << what;
        EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
}

// Small scenes get the unwindowed kernel: a single direct load per read.
TEST_F(StorageWindowsGpu, SceneWithinOneWindowIsNotWindowed)
{
    const StorageWindows w = plan_storage_windows(context, 1000, 1000);
    EXPECT_FALSE(w.windowed);
    EXPECT_LE(std::uint64_t(sizeof(gpu::WideBvhNode)) << w.node_shift, context.info().max_storage_buffer_range);
    EXPECT_LE(std::uint64_t(sizeof(gpu::Triangle)) << w.primitive_shift, context.info().max_storage_buffer_range);
    EXPECT_GT(std::uint64_t(sizeof(gpu::Triangle)) << (w.primitive_shift + 1), context.info().max_storage_buffer_range);
}

// Texel arrays (shared/storage_windows.h): a CPU device reads the nodes, triangles, materials and emitters as
// uniform texel buffers, windowed or not; GPUs and callers that say no keep the storage buffers.
TEST_F(StorageWindowsGpu, CpuDevicesReadTexelArrays)
{
    const bool cpu = context.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU;
    EXPECT_EQ(plan_storage_windows(context, 100, 1000).texel_arrays, cpu);
    const StorageWindows large = plan_storage_windows(context, 300000, 1000000);
    EXPECT_EQ(large.texel_arrays, cpu);
    const std::vector<std::uint32_t> spec = specialization_with(std::vector<std::uint32_t>(gpu::RS_SPEC_WINDOWED, 0u), large);
    EXPECT_EQ(spec[gpu::RS_SPEC_TEXEL_ARRAYS], large.texel_arrays ? 1u : 0u);
    EXPECT_FALSE(plan_storage_windows(context, 300000, 1000000, kStorageArrays).texel_arrays);
    // Windowed storage buffers do not stop texel arrays: the views span the whole arrays.
    EXPECT_EQ(plan_storage_windows(context, 100, 1000, {32 * 112, 256 * 48}).texel_arrays, cpu);
    // Beyond maxTexelBufferElements (at least 65536: Vulkan 1.2, table 53), storage buffers again.
    VkPhysicalDeviceProperties properties;
    vkGetPhysicalDeviceProperties(context.physical_device(), &properties);
    const std::uint64_t over = properties.limits.maxTexelBufferElements / gpu::RS_TRIANGLE_TEXELS + 1;
    if (over <= (std::uint64_t(gpu::RS_STORAGE_WINDOWS) << large.primitive_shift)) { // else no plan of that many exists
        EXPECT_FALSE(plan_storage_windows(context, 100, over).texel_arrays) << over << " triangles";
    }
    // The materials too, 15 texels each.
    const std::uint64_t materials = properties.limits.maxTexelBufferElements / gpu::RS_MATERIAL_TEXELS;
    EXPECT_EQ(plan_storage_windows(context, 100, 1000, {}, materials).texel_arrays, cpu);
    EXPECT_FALSE(plan_storage_windows(context, 100, 1000, {}, materials + 1).texel_arrays) << materials + 1 << " materials";
}

// The same kernels but for the loads: the images must be equal.
TEST_F(StorageWindowsGpu, RenderFromTexelArraysEqualsRenderFromStorageBuffers)
{
    const Scene scene = test::showcase_scene();
    const PackedScene packed = pack_scene(scene);
    const StorageWindows w = plan_storage_windows(context, device_bvh(packed).nodes.size(), packed.triangles.size());
    if (!w.texel_arrays)
        GTEST_SKIP() << "this device reads no texel arrays (" << context.info().name << ")";
    for (const std::string integrator : {"raycast", "whitted", "path"}) {
        const std::uint32_t spp = integrator == "raycast" ? 1 : 4;
        expect_equal_images(render(packed, *scene.camera, integrator, spp, {}),
                            render(packed, *scene.camera, integrator, spp, kStorageArrays),
                            integrator + " from texel against storage arrays");
    }
}

// The bench's trace kernel through texel arrays, against the CPU traversal.
TEST_F(StorageWindowsGpu, ClosestAndAnyHitsFromTexelArraysMatchTheCpuTraversal)
{
    const bench::BenchScene scene = bench::generate_scene(bench::Generator::random_triangles, 5000, 3);
    const bench::TracedScene traced = bench::prepare_scene(scene.positions, {});
    bench::GpuTracer tracer(context, traced, bench::TraceBackend::bvh);
    if (!tracer.storage_windows().texel_arrays)
        GTEST_SKIP() << "this device reads no texel arrays (" << context.info().name << ")";
    const std::vector<gpu::TraceRay> rays = bench::incoherent_rays(scene.bounds(), 4096, 11);
    for (bool any_hit : {false, true}) {
        std::size_t edges = 0;
        const std::vector<gpu::TraceHit> hits = trace_against_cpu(tracer, traced, scene.positions, rays, any_hit, edges);
        const auto hit_count = std::count_if(hits.begin(), hits.end(), [](const gpu::TraceHit& h) { return h.primitive != gpu::RS_TRACE_MISS; });
        EXPECT_GT(std::size_t(hit_count), rays.size() / 10) << "too few hits to prove anything";
    }
}

// Windows multiply a kernel's storage-buffer descriptors (four per windowed array); a device whose
// maxPerStageDescriptorStorageBuffers cannot hold them gets one line naming the shader and the limit rather
// than a failed vkCreatePipelineLayout (Vulkan 1.3, 14.2.2: exceeding the limit is invalid usage).
TEST(StorageWindowLimits, PipelineOverTheDevicesStorageBufferLimitIsRefusedWithIt)
{
    VulkanContext context{ContextOptions{true, std::nullopt}};
    const std::uint32_t limit = context.info().max_storage_buffers;
    ASSERT_GE(limit, 4u) << "the spec's minimum";
    try {
        ComputePipeline pipeline(context, "classic_terms_check",
                                 {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER}, 16u, {}, 0u,
                                 {limit, 1u});
        FAIL() << "a layout of " << limit + 1 << " storage buffers was accepted";
    } catch (const GpuError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("classic_terms_check"), std::string::npos) << what;
        EXPECT_NE(what.find(std::to_string(limit)), std::string::npos) << what;
        EXPECT_NE(what.find("maxPerStageDescriptorStorageBuffers"), std::string::npos) << what;
    }
    ComputePipeline within(context, "classic_terms_check",
                           {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER}, 16u, {}, 0u, {2u, 2u});
    EXPECT_EQ(context.validation_messages(), 0u);
}

} // namespace
} // namespace rs
