// The trace-only GPU kernel over a scene and a ray batch uploaded once: each pass traces the whole batch,
// timed with GPU timestamps, and the hits can be read back. Two backends behind the same kernel body
// (shaders/lib/trace_kernel.glsl): raystack's BVH (shaders/trace_rays.comp, the default) and, where the
// device offers VK_KHR_ray_query, the driver's own acceleration structure built from the same triangles
// (shaders/trace_rays_rq.comp).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "bench/ray_order.h"
#include "bench/traced_scene.h"
#include "gpu/acceleration_structure.h"
#include "gpu/buffer.h"
#include "gpu/compute_pipeline.h"
#include "gpu/vulkan_context.h"
#include "render/storage_windows.h"
#include "shared/trace_layout.h"

namespace rs::bench {

enum class TraceBackend {
    bvh,       // lib/traverse.glsl over raystack's nodes
    ray_query, // lib/traverse_ray_query.glsl: needs context.ray_query_enabled()
};

class GpuTracer {
public:
    // Uploads the nodes and triangles (ray_query: the triangles, and builds a BLAS over them and a TLAS with
    // one instance). Throws DeviceLimitError (render/renderer.h) when a buffer exceeds the device's
    // maxStorageBufferRange, GpuError otherwise (also for ray_query on a context without ray queries, or a
    // scene with non-triangle primitives or filtered hits, which only the BVH backend traces). Nodes and
    // triangles are bound as storage windows (render/storage_windows.h), so they may exceed
    // maxStorageBufferRange up to RS_STORAGE_WINDOWS windows; window_caps cap the windows (tests).
    // while_while picks the traversal's loop shape (packed/packed_scene.h, traversal_specialization) instead
    // of the scene's size.
    GpuTracer(const VulkanContext& context, const TracedScene& scene, TraceBackend backend = TraceBackend::bvh,
              StorageWindowCaps window_caps = {}, std::optional<bool> while_while = std::nullopt);

    // Replaces the ray batch (one upload; every trace() after it reuses it).
    void set_rays(std::span<const gpu::TraceRay> rays);
    // Traces the batch once and returns the GPU seconds (timestamps) the dispatches took, the reordering's
    // included; where the queue has no timestamps, the wall-clock seconds of the submissions. Either order
    // gives every ray the same hit, at the ray's own index.
    double trace(bool any_hit, RayOrdering ordering = RayOrdering::as_given);
    std::vector<gpu::TraceHit> hits() const; // of the last trace()
    std::size_t ray_count() const { return ray_count_; }

    const StorageWindows& storage_windows() const { return windows_; }
    // Bytes the traversal reads on the device: nodes and triangles (ray_query: triangles and both
    // acceleration structures).
    std::uint64_t scene_bytes() const { return scene_bytes_; }
    TraceBackend backend() const { return backend_; }

    // Rays in one submission, so that no submission runs long enough for a GPU watchdog.
    static constexpr std::uint32_t rays_per_submission = 1u << 18;

private:
    const VulkanContext& context_;
    TraceBackend backend_;
    Buffer frame_;
    StorageWindows windows_; // how nodes_ and triangles_ are bound
    Buffer nodes_;
    Buffer triangles_;
    Buffer unused_; // bound to the integrators' bindings that the kernel does not read
    std::unique_ptr<AccelerationStructure> blas_, tlas_; // ray_query only
    std::unique_ptr<Buffer> rays_;
    std::unique_ptr<Buffer> hits_;
    std::unique_ptr<SceneArrayViews> scene_views_; // the texel arrays' views (render/storage_windows.h)
    std::unique_ptr<ComputePipeline> pipeline_;
    // Made, and given the batch, at the batch's first trace by origin: a batch traced as given costs no
    // sort pipelines and none of the sort's buffers (a copy of the rays among them).
    glm::vec3 grid_min_, grid_max_; // the scene's bounds, which the sort's cells divide
    std::unique_ptr<RayOrder> order_;
    bool order_has_batch_ = false;
    GpuTimer timer_;
    std::size_t ray_count_ = 0;
    std::uint64_t scene_bytes_ = 0;
};

} // namespace rs::bench
