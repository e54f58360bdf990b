#include "gpu/buffer_view.h"

#include "gpu/vk_check.h"

namespace rs {

BufferView::BufferView(const VulkanContext& context, const Buffer& buffer, VkFormat format, VkDeviceSize offset,
                       VkDeviceSize range)
    : device_(context.device())
{
    VkBufferViewCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
    info.buffer = buffer.handle();
    info.format = format;
    info.offset = offset;
    info.range = range;
    vk_check(vkCreateBufferView(device_, &info, nullptr, &view_), "vkCreateBufferView");
}

BufferView::BufferView(BufferView&& other) noexcept : device_(other.device_), view_(other.view_)
{
    other.view_ = VK_NULL_HANDLE;
}

BufferView::~BufferView()
{
    if (view_)
        vkDestroyBufferView(device_, view_, nullptr);
}

} // namespace rs
