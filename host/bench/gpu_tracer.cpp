#include "bench/gpu_tracer.h"

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdio>

#include "gpu/vk_check.h"
#include "render/renderer.h"
#include "shared/ray_query_layout.h"

namespace rs::bench {
namespace {

std::string mib(std::uint64_t bytes)
{
    char text[32];
    std::snprintf(text, sizeof(text), "%.1f MiB", double(bytes) / (1024.0 * 1024.0));
    return text;
}

void check_range(const VulkanContext& context, std::uint64_t bytes, const char* what)
{
    const std::uint64_t limit = context.info().max_storage_buffer_range;
    if (bytes > limit)
        throw DeviceLimitError(std::string(what) + " need " + mib(bytes) + ", over the device's maxStorageBufferRange of " +
                               mib(limit) + " (" + context.info().name + ")");
}

// The ray-query backend's acceleration structures read the triangles' vertices straight from the triangle
// buffer: v0, v1, v2 of gpu::Triangle lie 16 bytes apart, so triangle i's vertices are 3i .. 3i + 2 at
// stride 16 (no index buffer).
constexpr VkDeviceSize kVertexStride = offsetof(gpu::Triangle, v1) - offsetof(gpu::Triangle, v0);
static_assert(offsetof(gpu::Triangle, v0) == 0 && kVertexStride == 16 &&
              offsetof(gpu::Triangle, v2) - offsetof(gpu::Triangle, v1) == kVertexStride &&
              sizeof(gpu::Triangle) == 3 * kVertexStride);

VkBufferUsageFlags triangle_usage(TraceBackend backend)
{
    return backend == TraceBackend::ray_query
               ? VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_BIT_KHR | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT
               : 0;
}

// Only the BVH backend runs lib/hit_filter.glsl and the analytic shapes' intersection routines.
TraceBackend checked(const VulkanContext& context, const TracedScene& scene, TraceBackend backend)
{
    if (backend != TraceBackend::ray_query)
        return backend;
    if (!context.ray_query_enabled())
        throw GpuError("ray query: not offered by this device (" + context.info().name + ", " + context.info().driver_info + ")");
    if (scene.triangles.empty())
        throw GpuError("ray query backend: the scene has no triangles");
    for (const gpu::Triangle& t : scene.triangles)
        if ((t.flags & (gpu::RS_PRIMITIVE_KIND_MASK | gpu::RS_TRIANGLE_HIT_FILTERED | gpu::RS_TRIANGLE_CULL_BACK_FACES)) != 0)
            throw GpuError("ray query backend: triangle " + std::to_string(t.source) +
                           " is an analytic shape, has a hit filter or culls back faces; only the BVH backend traces those");
    return backend;
}

gpu::FrameParams frame_for(const TracedScene& scene)
{
    gpu::FrameParams f{};
    // traverse.glsl reads the triangle count from here: 0 means an empty scene.
    f.image = glm::uvec4(0u, 0u, 0u, std::uint32_t(scene.triangles.size()));
    return f;
}

// The nodes and triangles: plan_storage_windows checked their sizes, and they are bound as windows.
template <class T>
Buffer windowed(const VulkanContext& context, std::span<const T> values, VkBufferUsageFlags extra_usage = 0)
{
    return make_device_buffer(context, std::as_bytes(values), scene_array_usage | extra_usage);
}

} // namespace

GpuTracer::GpuTracer(const VulkanContext& context, const TracedScene& scene, TraceBackend backend, StorageWindowCaps window_caps,
                     std::optional<bool> while_while)
    : context_(context),
      backend_(checked(context, scene, backend)),
      frame_(context, sizeof(gpu::FrameParams), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
             Buffer::Memory::device),
      windows_(plan_storage_windows(context, backend == TraceBackend::bvh ? scene.wide_nodes.size() : 0,
                                    scene.triangles.size(), window_caps)),
      // The ray-query kernel reads no nodes: an empty buffer stands in for them.
      nodes_(windowed(context, backend == TraceBackend::bvh ? std::span<const gpu::WideBvhNode>(scene.wide_nodes)
                                                            : std::span<const gpu::WideBvhNode>())),
      triangles_(windowed(context, std::span<const gpu::Triangle>(scene.triangles), triangle_usage(backend))),
      unused_(context, 256, scene_array_usage, Buffer::Memory::device),
      grid_min_(scene.bvh.nodes.front().bounds_min),
      grid_max_(scene.bvh.nodes.front().bounds_max),
      timer_(context)
{
    const gpu::FrameParams frame = frame_for(scene);
    upload(context_, frame_, std::as_bytes(std::span(&frame, 1)));
    const bool ray_query = backend == TraceBackend::ray_query;
    std::vector<VkDescriptorType> bindings =
        scene_descriptor_types(ray_query ? gpu::RS_RAY_QUERY_TRACE_BINDING_COUNT : gpu::RS_TRACE_BINDING_COUNT);
    if (ray_query) {
        blas_ = std::make_unique<AccelerationStructure>(AccelerationStructure::bottom_level(
            context, triangles_, std::uint32_t(scene.triangles.size()), kVertexStride));
        tlas_ = std::make_unique<AccelerationStructure>(AccelerationStructure::top_level(context, *blas_));
        bindings[gpu::RS_BINDING_TRACE_TLAS] = VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR;
        scene_bytes_ = scene.triangles.size() * sizeof(gpu::Triangle) + blas_->bytes() + tlas_->bytes();
    } else {
        scene_bytes_ = scene.wide_nodes.size() * sizeof(gpu::WideBvhNode) + scene.triangles.size() * sizeof(gpu::Triangle);
    }
    pipeline_ = std::make_unique<ComputePipeline>(context, ray_query ? "trace_rays_rq" : "trace_rays", bindings,
                                                  std::uint32_t(sizeof(gpu::DispatchParams)),
                                                  specialization_with(traversal_specialization(scene.triangles, 0, while_while), windows_), 0u,
                                                  storage_window_descriptor_counts(std::uint32_t(bindings.size())));
    for (std::uint32_t b = 0; b < gpu::RS_BINDING_COUNT; ++b)
        if (bindings[b] == VK_DESCRIPTOR_TYPE_STORAGE_BUFFER)
            pipeline_->bind_buffer(b, unused_);
    pipeline_->bind_buffer(gpu::RS_BINDING_FRAME, frame_);
    // The trace kernel reads no materials and emitters (the bench's scenes have no alpha): stand-ins.
    scene_views_ = std::make_unique<SceneArrayViews>(
        bind_scene_arrays(context, *pipeline_, windows_, {nodes_, triangles_, unused_, unused_}));
    if (ray_query)
        pipeline_->bind_acceleration_structure(gpu::RS_BINDING_TRACE_TLAS, tlas_->handle());
    set_rays({});
}

void GpuTracer::set_rays(std::span<const gpu::TraceRay> rays)
{
    check_range(context_, rays.size_bytes(), "the rays");
    check_range(context_, rays.size() * sizeof(gpu::TraceHit), "the hits");
    // The previous batch's dispatches must be done before their buffers go.
    vk_check(vkQueueWaitIdle(context_.queue()), "vkQueueWaitIdle");
    rays_ = std::make_unique<Buffer>(make_device_buffer(context_, std::as_bytes(rays), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT));
    hits_ = std::make_unique<Buffer>(context_, std::max<std::size_t>(rays.size(), 1) * sizeof(gpu::TraceHit),
                                     VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                     Buffer::Memory::device);
    pipeline_->bind_buffer(gpu::RS_BINDING_TRACE_RAYS, *rays_);
    pipeline_->bind_buffer(gpu::RS_BINDING_TRACE_HITS, *hits_);
    // Read only by a trace by origin, which binds the sort's buffers first.
    pipeline_->bind_buffer(gpu::RS_BINDING_TRACE_ORDER, unused_);
    pipeline_->bind_buffer(gpu::RS_BINDING_TRACE_SORTED, unused_);
    order_has_batch_ = false;
    ray_count_ = rays.size();
}

double GpuTracer::trace(bool any_hit, RayOrdering ordering)
{
    const bool reorder = ordering == RayOrdering::by_origin;
    if (reorder && !order_has_batch_) {
        if (!order_)
            order_ = std::make_unique<RayOrder>(context_, grid_min_, grid_max_);
        order_->set_rays(*rays_, ray_count_);
        pipeline_->bind_buffer(gpu::RS_BINDING_TRACE_ORDER, order_->order());
        pipeline_->bind_buffer(gpu::RS_BINDING_TRACE_SORTED, order_->sorted());
        order_has_batch_ = true;
    }
    double seconds = 0.0;
    for (std::size_t first = 0; first < ray_count_; first += rays_per_submission) {
        gpu::DispatchParams params{};
        const std::uint32_t count = std::uint32_t(std::min<std::size_t>(rays_per_submission, ray_count_ - first));
        params.tile = glm::uvec4(std::uint32_t(first), count, any_hit ? gpu::RS_TRACE_ANY : gpu::RS_TRACE_CLOSEST,
                                 reorder ? gpu::RS_TRACE_REORDERED : gpu::RS_TRACE_AS_GIVEN);
        const auto start = std::chrono::steady_clock::now();
        context_.submit_and_wait([&](VkCommandBuffer cmd) {
            // Each pass overwrites the hits; the previous pass (and any readback) must be done with them.
            VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
            barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT;
            barrier.dstAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
            vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                                 VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &barrier, 0, nullptr, 0, nullptr);
            timer_.record_start(cmd);
            // The whole batch is sorted before its first slots are traced.
            if (reorder && first == 0)
                order_->record(cmd);
            pipeline_->record_bind(cmd, &params);
            vkCmdDispatch(cmd, (count + gpu::RS_TRACE_WORKGROUP_SIZE - 1) / gpu::RS_TRACE_WORKGROUP_SIZE, 1, 1);
            timer_.record_stop(cmd);
        });
        seconds += timer_.available() ? timer_.seconds()
                                      : std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    return seconds;
}

std::vector<gpu::TraceHit> GpuTracer::hits() const
{
    std::vector<gpu::TraceHit> hits(ray_count_);
    if (!hits.empty())
        download(context_, *hits_, std::as_writable_bytes(std::span(hits)));
    return hits;
}

} // namespace rs::bench
