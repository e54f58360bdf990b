#include "view/display_pass.h"

#include <cmath>
#include <vector>

#include "gpu/vk_check.h"
#include "shared/display.h"
#include "shared/tone_curves.h"

namespace rs {

static_assert(std::uint32_t(ToneCurve::clamp) == gpu::RS_TONE_CLAMP && std::uint32_t(ToneCurve::reinhard) == gpu::RS_TONE_REINHARD &&
              std::uint32_t(ToneCurve::aces) == gpu::RS_TONE_ACES);

namespace {

std::vector<VkDescriptorType> display_bindings()
{
    return std::vector<VkDescriptorType>(gpu::RS_DISPLAY_BINDING_COUNT, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER);
}

} // namespace

DisplayPass::DisplayPass(const VulkanContext& context)
    : context_(context), pipeline_(context, "display", display_bindings(), std::uint32_t(sizeof(gpu::DisplayParams)))
{
}

void DisplayPass::prepare(const Buffer& accumulation, glm::uvec2 target)
{
    if (target.x == 0 || target.y == 0)
        throw GpuError("display pass: empty target");
    VkDeviceSize bytes = VkDeviceSize(target.x) * target.y * 4;
    if (!pixels_ || pixels_->size() < bytes) {
        pixels_.reset();
        pixels_.emplace(context_, bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                        Buffer::Memory::device);
        pipeline_.bind_buffer(gpu::RS_DISPLAY_BINDING_PIXELS, *pixels_);
    }
    if (accumulation.handle() != bound_accumulation_) {
        pipeline_.bind_buffer(gpu::RS_DISPLAY_BINDING_ACCUMULATION, accumulation);
        bound_accumulation_ = accumulation.handle();
    }
    target_ = target;
}

void DisplayPass::record_encode(VkCommandBuffer cmd, glm::uvec2 source, const ToneMapping& mapping, bool bgra) const
{
    // The integrator's writes to the sums become visible to this pass's reads; the previous frame's copy
    // out of the pixel buffer finishes before this pass overwrites it.
    VkMemoryBarrier before{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    before.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
    before.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &before, 0, nullptr, 0, nullptr);
    gpu::DisplayParams params{};
    params.source = glm::uvec4(source, std::uint32_t(mapping.curve), bgra ? gpu::RS_DISPLAY_BGRA : 0u);
    params.target = glm::uvec4(target_, 0u, 0u);
    params.tone = glm::vec4(std::exp2(mapping.exposure_stops), 0.0f, 0.0f, 0.0f);
    pipeline_.record_bind(cmd, &params);
    vkCmdDispatch(cmd, (target_.x + gpu::RS_DISPLAY_WORKGROUP_SIZE - 1) / gpu::RS_DISPLAY_WORKGROUP_SIZE,
                  (target_.y + gpu::RS_DISPLAY_WORKGROUP_SIZE - 1) / gpu::RS_DISPLAY_WORKGROUP_SIZE, 1);
}

void DisplayPass::record_copy(VkCommandBuffer cmd, VkImage image) const
{
    VkMemoryBarrier written{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    written.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
    written.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &written, 0,
                         nullptr, 0, nullptr);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {target_.x, target_.y, 1};
    vkCmdCopyBufferToImage(cmd, pixels_->handle(), image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
}

} // namespace rs
