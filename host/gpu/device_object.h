// The owner of one Vulkan object that a single vkDestroy* call frees (a buffer view, a sampler): destroyed
// with its owner, movable, never copied.
#pragma once

#include <utility>

#include <vulkan/vulkan.h>

namespace rs {

// Destroy: the vkDestroy* function (any calling convention: `auto`, so VKAPI_CALL need not be spelled).
template <class Handle, auto Destroy>
class DeviceObject {
public:
    DeviceObject(VkDevice device, Handle handle) : device_(device), handle_(handle) {}
    ~DeviceObject()
    {
        if (handle_)
            Destroy(device_, handle_, nullptr);
    }
    DeviceObject(DeviceObject&& other) noexcept : device_(other.device_), handle_(std::exchange(other.handle_, VK_NULL_HANDLE)) {}
    DeviceObject& operator=(DeviceObject&&) = delete;
    DeviceObject(const DeviceObject&) = delete;
    DeviceObject& operator=(const DeviceObject&) = delete;

    Handle handle() const { return handle_; }

private:
    VkDevice device_ = VK_NULL_HANDLE;
    Handle handle_ = VK_NULL_HANDLE;
};

} // namespace rs
