#include "bench/ray_order.h"

#include <algorithm>
#include <bit>
#include <vector>

#include "gpu/vk_check.h"
#include "shared/trace_layout.h"

namespace rs::bench {
namespace {

std::vector<VkDescriptorType> order_bindings()
{
    return std::vector<VkDescriptorType>(gpu::RS_ORDER_BINDING_COUNT, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER);
}

void compute_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src_stage, VkAccessFlags src_access)
{
    VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    barrier.srcAccessMask = src_access;
    barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;
    vkCmdPipelineBarrier(cmd, src_stage, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &barrier, 0, nullptr, 0, nullptr);
}

std::uint32_t groups(std::size_t invocations, std::uint32_t size)
{
    return std::uint32_t((invocations + size - 1) / size);
}

} // namespace

const char* ordering_name(RayOrdering ordering)
{
    return ordering == RayOrdering::by_origin ? "by origin" : "as given";
}

RayOrdering incoherent_ordering_for(std::uint64_t scene_bytes)
{
    return scene_bytes >= reorder_from_scene_bytes ? RayOrdering::by_origin : RayOrdering::as_given;
}

RayOrder::RayOrder(const VulkanContext& context, glm::vec3 grid_min, glm::vec3 grid_max)
    : context_(context),
      grid_min_(grid_min),
      grid_extent_(glm::max(grid_max - grid_min, glm::vec3(0.0f))),
      count_(context, "ray_order_count", order_bindings(), std::uint32_t(sizeof(gpu::OrderParams))),
      scan_(context, "ray_order_scan", order_bindings(), std::uint32_t(sizeof(gpu::OrderParams))),
      scatter_(context, "ray_order_scatter", order_bindings(), std::uint32_t(sizeof(gpu::OrderParams)))
{
}

std::uint32_t RayOrder::bits_for(std::size_t rays)
{
    // bit_width(rays) - 1 = floor(log2(rays)); a third of it per axis, rounded.
    const std::uint32_t log2_rays = rays > 1 ? std::uint32_t(std::bit_width(rays)) - 1u : 0u;
    return std::clamp((log2_rays + 1u) / 3u, gpu::RS_ORDER_MIN_BITS, gpu::RS_ORDER_MAX_BITS);
}

void RayOrder::set_rays(const Buffer& rays, std::size_t count)
{
    const std::uint32_t bits = bits_for(count);
    const std::uint32_t cells = 1u << (3u * bits);
    const float per_axis = float(1u << bits);
    params_.grid_min = glm::vec4(grid_min_, 0.0f);
    // A flat axis has one layer of cells: every position along it maps to cell 0 or the last.
    for (int a = 0; a < 3; ++a)
        params_.grid_scale[a] = grid_extent_[a] > 0.0f ? per_axis / grid_extent_[a] : 0.0f;
    params_.counts = glm::uvec4(std::uint32_t(count), bits, cells, 0u);
    // The previous batch's passes must be done before their buffers go.
    vk_check(vkQueueWaitIdle(context_.queue()), "vkQueueWaitIdle");
    cells_ = std::make_unique<Buffer>(context_, VkDeviceSize(cells) * sizeof(std::uint32_t),
                                      VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                      Buffer::Memory::device);
    order_ = std::make_unique<Buffer>(context_, std::max<VkDeviceSize>(count, 1) * sizeof(std::uint32_t),
                                      VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                      Buffer::Memory::device);
    sorted_ = std::make_unique<Buffer>(context_, std::max<VkDeviceSize>(count, 1) * sizeof(gpu::TraceRay),
                                       VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, Buffer::Memory::device);
    ranks_ = std::make_unique<Buffer>(context_, std::max<VkDeviceSize>(count, 1) * 2 * sizeof(std::uint32_t),
                                      VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, Buffer::Memory::device);
    for (ComputePipeline* pass : {&count_, &scan_, &scatter_}) {
        pass->bind_buffer(gpu::RS_ORDER_BINDING_RAYS, rays);
        pass->bind_buffer(gpu::RS_ORDER_BINDING_CELLS, *cells_);
        pass->bind_buffer(gpu::RS_ORDER_BINDING_ORDER, *order_);
        pass->bind_buffer(gpu::RS_ORDER_BINDING_RANKS, *ranks_);
        pass->bind_buffer(gpu::RS_ORDER_BINDING_SORTED, *sorted_);
    }
}

void RayOrder::record(VkCommandBuffer cmd) const
{
    if (!cells_ || params_.counts.x == 0)
        return;
    // The previous submission's passes and trace read and wrote the cells and slots.
    VkMemoryBarrier before{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    before.srcAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT;
    before.dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &before, 0, nullptr, 0, nullptr);
    vkCmdFillBuffer(cmd, cells_->handle(), 0, VK_WHOLE_SIZE, 0u);
    compute_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
    const std::uint32_t ray_groups = groups(params_.counts.x, gpu::RS_ORDER_WORKGROUP_SIZE);
    count_.record_bind(cmd, &params_);
    vkCmdDispatch(cmd, ray_groups, 1, 1);
    compute_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT);
    scan_.record_bind(cmd, &params_);
    vkCmdDispatch(cmd, 1, 1, 1);
    compute_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT);
    scatter_.record_bind(cmd, &params_);
    vkCmdDispatch(cmd, ray_groups, 1, 1);
    compute_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT);
}

} // namespace rs::bench
