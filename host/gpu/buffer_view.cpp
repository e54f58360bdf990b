#include "gpu/buffer_view.h"

#include "gpu/vk_check.h"

namespace rs {

namespace {

VkBufferView create_view(VkDevice device, const Buffer& buffer, VkFormat format, VkDeviceSize offset, VkDeviceSize range)
{
    VkBufferViewCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
    info.buffer = buffer.handle();
    info.format = format;
    info.offset = offset;
    info.range = range;
    VkBufferView view = VK_NULL_HANDLE;
    vk_check(vkCreateBufferView(device, &info, nullptr, &view), "vkCreateBufferView");
    return view;
}

} // namespace

BufferView::BufferView(const VulkanContext& context, const Buffer& buffer, VkFormat format, VkDeviceSize offset,
                       VkDeviceSize range)
    : DeviceObject(context.device(), create_view(context.device(), buffer, format, offset, range))
{
}

} // namespace rs
