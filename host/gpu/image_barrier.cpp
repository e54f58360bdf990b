#include "gpu/image_barrier.h"

namespace rs {

VkImageMemoryBarrier image_memory_barrier(VkImage image, std::uint32_t levels, VkImageLayout from, VkImageLayout to,
                                          VkAccessFlags src_access, VkAccessFlags dst_access)
{
    VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
    b.srcAccessMask = src_access;
    b.dstAccessMask = dst_access;
    b.oldLayout = from;
    b.newLayout = to;
    b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, levels, 0, 1};
    return b;
}

void record_image_barrier(VkCommandBuffer cmd, VkImage image, std::uint32_t levels, VkImageLayout from,
                          VkImageLayout to, VkPipelineStageFlags src_stage, VkAccessFlags src_access,
                          VkPipelineStageFlags dst_stage, VkAccessFlags dst_access)
{
    const VkImageMemoryBarrier b = image_memory_barrier(image, levels, from, to, src_access, dst_access);
    vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 0, nullptr, 0, nullptr, 1, &b);
}

} // namespace rs
