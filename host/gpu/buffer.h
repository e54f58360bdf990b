// GPU buffers that own their memory, and uploads and readbacks through staging buffers where the memory
// the device reads fastest is not mappable.
#pragma once

#include <cstddef>
#include <optional>
#include <span>

#include <vulkan/vulkan.h>

#include "gpu/host_allocation.h"
#include "gpu/vulkan_context.h"

namespace rs {

class Buffer {
public:
    enum class Memory {
        device,  // device-local; mapped as well where the device shares memory with the host (lavapipe, UMA);
                 // on a CPU device, from 2 MiB up, host memory of raystack's imported (gpu/host_allocation.h)
        host,    // host-visible and coherent, for staging and readback
    };
    Buffer(const VulkanContext& context, VkDeviceSize size, VkBufferUsageFlags usage, Memory memory);
    ~Buffer();
    Buffer(Buffer&& other) noexcept;
    Buffer& operator=(Buffer&&) = delete;
    Buffer(const Buffer&) = delete;

    VkBuffer handle() const { return buffer_; }
    VkDeviceSize size() const { return size_; }
    // Host pointer to the whole buffer, or nullptr when its memory is not host-visible.
    void* mapped() const { return mapped_; }

private:
    bool import_host_memory(const VulkanContext& context, VkBufferUsageFlags usage);
    void allocate(const VulkanContext& context, VkBufferUsageFlags usage, Memory memory);

    VkDevice device_ = VK_NULL_HANDLE;
    VkBuffer buffer_ = VK_NULL_HANDLE;
    VkDeviceMemory memory_ = VK_NULL_HANDLE;
    VkDeviceSize size_ = 0;
    void* mapped_ = nullptr;
    std::optional<HostAllocation> host_; // the imported memory's backing; unmapped after memory_ is freed
};

// A device buffer of at least `bytes` (Vulkan forbids empty buffers) with `data` copied in.
Buffer make_device_buffer(const VulkanContext& context, std::span<const std::byte> data, VkBufferUsageFlags usage);

void upload(const VulkanContext& context, Buffer& destination, std::span<const std::byte> data);
// Copies the buffer's first bytes to `out` after compute shader writes (the barrier is part of the copy).
void download(const VulkanContext& context, const Buffer& source, std::span<std::byte> out);

} // namespace rs
