// A view of a buffer as texels of one format (VkBufferView), for uniform texel buffer descriptors.
#pragma once

#include <vulkan/vulkan.h>

#include "gpu/buffer.h"
#include "gpu/vulkan_context.h"

namespace rs {

class BufferView {
public:
    // `range` bytes of `buffer` from `offset` as texels of `format`; the buffer needs the texel-buffer usage.
    BufferView(const VulkanContext& context, const Buffer& buffer, VkFormat format, VkDeviceSize offset, VkDeviceSize range);
    ~BufferView();
    BufferView(BufferView&& other) noexcept;
    BufferView& operator=(BufferView&&) = delete;
    BufferView(const BufferView&) = delete;

    VkBufferView handle() const { return view_; }

private:
    VkDevice device_ = VK_NULL_HANDLE;
    VkBufferView view_ = VK_NULL_HANDLE;
};

} // namespace rs
