// A view of a buffer as texels of one format (VkBufferView), for uniform texel buffer descriptors.
#pragma once

#include <vulkan/vulkan.h>

#include "gpu/buffer.h"
#include "gpu/device_object.h"
#include "gpu/vulkan_context.h"

namespace rs {

class BufferView : public DeviceObject<VkBufferView, vkDestroyBufferView> {
public:
    // `range` bytes of `buffer` from `offset` as texels of `format`; the buffer needs the texel-buffer usage.
    BufferView(const VulkanContext& context, const Buffer& buffer, VkFormat format, VkDeviceSize offset, VkDeviceSize range);
};

} // namespace rs
