// Reorders a ray batch on the GPU by the Morton cells of its origins, so that the trace kernel walks rays
// that start near one another one after another (shared/ray_order.h has the why and the sources): three
// small dispatches (count and rank, scan, scatter) that the caller records in front of its trace, inside its
// timing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include <glm/glm.hpp>

#include "gpu/buffer.h"
#include "gpu/compute_pipeline.h"
#include "gpu/vulkan_context.h"
#include "shared/ray_order.h"

namespace rs::bench {

// The order in which a trace kernel's invocations take a batch's rays.
enum class RayOrdering {
    as_given,  // invocation i traces ray i
    by_origin, // the rays sorted by their origins' cells first (RayOrder), on the GPU and inside the timing
};
const char* ordering_name(RayOrdering ordering); // "as given", "by origin"

// The order for rays from anywhere in any direction over a scene whose traversal reads `scene_bytes` on the
// device: by origin from 16 MiB up. Measured on lavapipe (docs/benchmarks.md, 2026-12-25, third session),
// the sort costs 8-18% on scenes of 10k triangles (under 1 MiB, cached whatever the order) and pays 1.16-1.6x
// at 4M (240 MiB of soup or city); 16 MiB is half this machine's last-level cache and a third of an H100's L2.
inline constexpr std::uint64_t reorder_from_scene_bytes = std::uint64_t(16) << 20;
RayOrdering incoherent_ordering_for(std::uint64_t scene_bytes);

class RayOrder {
public:
    // grid_min, grid_max: the box the cells divide (the scene's bounds); a flat or empty box still works,
    // with every ray in the cells along its flat axes' first layer.
    RayOrder(const VulkanContext& context, glm::vec3 grid_min, glm::vec3 grid_max);

    // A new batch of `count` rays in `rays` (gpu::TraceRay[]); the buffer must outlive the next record().
    void set_rays(const Buffer& rays, std::size_t count);
    // Records the three passes; when the command buffer has run, order() holds per slot the index of the ray
    // to trace there, the rays in their cells' Morton order, and sorted() that ray (gpu::TraceRay[]). Ends
    // with a barrier that makes both visible to compute shaders.
    void record(VkCommandBuffer cmd) const;
    const Buffer& order() const { return *order_; }
    const Buffer& sorted() const { return *sorted_; }
    const gpu::OrderParams& params() const { return params_; }

    // Cells per axis as a power of two: about one cell per ray (2^(3 bits) ~ rays), within
    // [RS_ORDER_MIN_BITS, RS_ORDER_MAX_BITS].
    static std::uint32_t bits_for(std::size_t rays);

private:
    const VulkanContext& context_;
    glm::vec3 grid_min_, grid_extent_;
    ComputePipeline count_, scan_, scatter_;
    std::unique_ptr<Buffer> cells_, order_, ranks_, sorted_;
    gpu::OrderParams params_{};
};

} // namespace rs::bench
