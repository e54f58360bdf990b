// Layout transitions of colour images as pipeline barriers (Vulkan 1.3, 7.7.4 "Image Memory Barriers"):
// the texture upload (gpu/sampled_image.cpp) and the viewer's swapchain images (view/viewer.cpp) fill them
// alike, so the one definition lives here.
#pragma once

#include <cstdint>

#include <vulkan/vulkan.h>

namespace rs {

// The barrier that moves a colour image's mip levels [0, levels) of its one array layer from layout `from`
// to layout `to`, making src_access's writes available and visible to dst_access. No queue family ownership
// transfer (both indices VK_QUEUE_FAMILY_IGNORED): every command runs on the context's one queue.
VkImageMemoryBarrier image_memory_barrier(VkImage image, std::uint32_t levels, VkImageLayout from, VkImageLayout to,
                                          VkAccessFlags src_access, VkAccessFlags dst_access);

// Records that barrier alone, between src_stage and dst_stage, with no dependency flags.
void record_image_barrier(VkCommandBuffer cmd, VkImage image, std::uint32_t levels, VkImageLayout from,
                          VkImageLayout to, VkPipelineStageFlags src_stage, VkAccessFlags src_access,
                          VkPipelineStageFlags dst_stage, VkAccessFlags dst_access);

} // namespace rs
