// Acceleration structures of VK_KHR_acceleration_structure, for ray queries (VK_KHR_ray_query): the driver
// builds its own BVH over triangles it reads through buffer device addresses. Each object owns its
// VkAccelerationStructureKHR and the buffer that stores it. Needs a context with ray_query_enabled().
#pragma once

#include <cstdint>
#include <memory>

#include <vulkan/vulkan.h>

#include "gpu/buffer.h"
#include "gpu/vulkan_context.h"

namespace rs {

// The device address of a buffer made with VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT.
VkDeviceAddress buffer_device_address(const VulkanContext& context, const Buffer& buffer);

class AccelerationStructure {
public:
    // A bottom level over `triangle_count` triangles whose vertices lie in `vertices` three per triangle in
    // order (no index buffer), `vertex_stride` bytes apart, each starting with f32 x, y, z. The buffer needs
    // VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_BIT_KHR and _SHADER_DEVICE_ADDRESS_BIT;
    // it is read during the build only. Every triangle is opaque, so a ray query commits each hit itself.
    static AccelerationStructure bottom_level(const VulkanContext& context, const Buffer& vertices,
                                              std::uint32_t triangle_count, VkDeviceSize vertex_stride);
    // A top level with one instance of `blas`: identity transform, mask 0xff, opaque, no face culling
    // (raystack's own traversal is two-sided). `blas` must outlive it.
    static AccelerationStructure top_level(const VulkanContext& context, const AccelerationStructure& blas);

    ~AccelerationStructure();
    AccelerationStructure(AccelerationStructure&& other) noexcept;
    AccelerationStructure& operator=(AccelerationStructure&&) = delete;
    AccelerationStructure(const AccelerationStructure&) = delete;

    VkAccelerationStructureKHR handle() const { return handle_; }
    VkDeviceAddress address() const { return address_; }
    // Bytes of its storage buffer (what the driver asked for; scratch memory is freed after the build).
    VkDeviceSize bytes() const { return storage_ ? storage_->size() : 0; }

private:
    AccelerationStructure(const VulkanContext& context, VkAccelerationStructureTypeKHR type,
                          const VkAccelerationStructureGeometryKHR& geometry, std::uint32_t primitive_count);

    VkDevice device_ = VK_NULL_HANDLE;
    PFN_vkDestroyAccelerationStructureKHR destroy_ = nullptr;
    std::unique_ptr<Buffer> storage_;
    VkAccelerationStructureKHR handle_ = VK_NULL_HANDLE;
    VkDeviceAddress address_ = 0;
};

} // namespace rs
