#include "bench/inner_loop.h"

#include <atomic>
#include <chrono>
#include <limits>
#include <vector>

#include "bench/cpu_tracer.h"
#include "bench/random_stream.h"
#include "gpu/buffer.h"
#include "gpu/compute_pipeline.h"
#include "gpu/vk_check.h"
#include "shared/intersect.h"
#include "shared/trace_layout.h"

namespace rs::bench {
namespace {

// Rays from around the origin in random directions, and boxes or triangles scattered around them so that
// about half of the tests hit: neither outcome lets a branch predictor or a uniform branch have it easy.
struct LoopData {
    std::vector<gpu::TraceRay> rays;
    std::vector<gpu::BvhNode> boxes;
    std::vector<gpu::Triangle> triangles;
};

LoopData make_data(std::uint32_t rays, std::uint32_t primitives)
{
    RandomStream random(0x100b);
    LoopData d;
    for (std::uint32_t i = 0; i < rays; ++i) {
        glm::vec3 dir(random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1));
        dir = glm::normalize(dir + glm::vec3(1e-3f)); // no zero components: the loop divides by them
        d.rays.push_back({glm::vec3(random.uniform(-0.1f, 0.1f), random.uniform(-0.1f, 0.1f), random.uniform(-0.1f, 0.1f)),
                          0.0f, dir, std::numeric_limits<float>::infinity()});
    }
    for (std::uint32_t i = 0; i < primitives; ++i) {
        const glm::vec3 c(random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1));
        const float h = random.uniform(0.3f, 0.9f);
        d.boxes.push_back({c - h, 0u, c + h, 0u});
        gpu::Triangle t{};
        t.v0 = c + glm::vec3(-h, -h, 0.0f);
        t.v1 = c + glm::vec3(h, -h, 0.3f * h);
        t.v2 = c + glm::vec3(0.0f, h, -0.3f * h);
        d.triangles.push_back(t);
    }
    return d;
}

// The native loop, the same as bench_loop.comp's.
std::uint32_t cpu_loop(LoopKind kind, const LoopData& d, std::size_t ray, std::uint32_t passes)
{
    const gpu::TraceRay& r = d.rays[ray];
    std::uint32_t hits = 0;
    if (kind == LoopKind::boxes) {
        const glm::vec3 inv_dir = 1.0f / r.direction;
        for (std::uint32_t pass = 0; pass < passes; ++pass)
            for (const gpu::BvhNode& b : d.boxes)
                hits += gpu::intersect_box(r.origin, inv_dir, b.bounds_min, b.bounds_max, r.t_min, r.t_max) >= 0.0f ? 1u : 0u;
    } else {
        const gpu::WatertightRay wr = gpu::watertight_ray(r.origin, r.direction);
        for (std::uint32_t pass = 0; pass < passes; ++pass)
            for (const gpu::Triangle& t : d.triangles) {
                float hit_t;
                glm::vec3 bary;
                hits += gpu::intersect_triangle(wr, t.v0, t.v1, t.v2, r.t_min, r.t_max, hit_t, bary) ? 1u : 0u;
            }
    }
    return hits;
}

} // namespace

const char* loop_kind_name(LoopKind kind) { return kind == LoopKind::boxes ? "slab test" : "watertight triangle test"; }

InnerLoopResult run_inner_loop(const VulkanContext& context, LoopKind kind, std::uint32_t rays, std::uint32_t primitives,
                               std::uint32_t passes, int repeats)
{
    const LoopData data = make_data(rays, primitives);
    const double tests = double(rays) * primitives * passes;
    InnerLoopResult result;

    Buffer ray_buffer = make_device_buffer(context, std::as_bytes(std::span(data.rays)), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    Buffer primitive_buffer =
        kind == LoopKind::boxes
            ? make_device_buffer(context, std::as_bytes(std::span(data.boxes)), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT)
            : make_device_buffer(context, std::as_bytes(std::span(data.triangles)), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    Buffer results(context, std::size_t(rays) * 4, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                   Buffer::Memory::device);
    ComputePipeline pipeline(context, "bench_loop", std::vector<VkDescriptorType>(3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER),
                             std::uint32_t(sizeof(gpu::DispatchParams)));
    pipeline.bind_buffer(gpu::RS_LOOP_BINDING_RAYS, ray_buffer);
    pipeline.bind_buffer(gpu::RS_LOOP_BINDING_BOXES, primitive_buffer);
    pipeline.bind_buffer(gpu::RS_LOOP_BINDING_RESULTS, results);
    GpuTimer timer(context);
    gpu::DispatchParams params{};
    params.tile = glm::uvec4(rays, primitives, kind == LoopKind::boxes ? gpu::RS_LOOP_BOXES : gpu::RS_LOOP_TRIANGLES, passes);
    result.gpu = measure_rate(repeats, tests * 1e-6, [&] {
        const auto start = std::chrono::steady_clock::now();
        context.submit_and_wait([&](VkCommandBuffer cmd) {
            VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
            barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
            barrier.dstAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
            vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1,
                                 &barrier, 0, nullptr, 0, nullptr);
            timer.record_start(cmd);
            pipeline.record_bind(cmd, &params);
            vkCmdDispatch(cmd, (rays + gpu::RS_TRACE_WORKGROUP_SIZE - 1) / gpu::RS_TRACE_WORKGROUP_SIZE, 1, 1);
            timer.record_stop(cmd);
        });
        return timer.available() ? timer.seconds()
                                 : std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    });
    std::vector<std::uint32_t> counts(rays);
    download(context, results, std::as_writable_bytes(std::span(counts)));
    for (std::uint32_t c : counts)
        result.gpu_hits += c;

    std::vector<std::uint32_t> cpu_counts(rays);
    auto run_cpu = [&](unsigned threads) {
        return wall_seconds([&] {
            parallel_chunks(rays, threads, [&](std::size_t begin, std::size_t end) {
                for (std::size_t i = begin; i < end; ++i)
                    cpu_counts[i] = cpu_loop(kind, data, i, passes);
            });
        });
    };
    result.cpu_one = measure_rate(repeats, tests * 1e-6, [&] { return run_cpu(1); });
    result.cpu_all = measure_rate(repeats, tests * 1e-6, [&] { return run_cpu(0); });
    for (std::uint32_t c : cpu_counts)
        result.cpu_hits += c;
    return result;
}

} // namespace rs::bench
