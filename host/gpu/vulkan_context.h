// The Vulkan context: instance (with the validation layers on request), the chosen physical device, one
// compute queue, and one-shot command submission. Owns its objects; destroyed in reverse order.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

namespace rs {

struct ContextOptions {
    // Validation layers with synchronization validation; also switched on by RAYSTACK_VALIDATE=1.
    bool validate = false;
    std::optional<std::uint32_t> device_index; // index in enumeration order; none: the preferred device
    // A window to present to (the viewer): the instance extensions its surface needs, and a function that
    // creates the surface once the instance exists. With it the context owns the surface, enables
    // VK_KHR_swapchain, and chooses only a device with a queue family that has graphics, compute and
    // presentation to the surface. Headless use leaves both empty and needs none of this.
    std::vector<std::string> surface_extensions;
    std::function<VkSurfaceKHR(VkInstance)> create_surface;
    // Enable VK_KHR_ray_query with VK_KHR_acceleration_structure and buffer device address where the device
    // offers all three (DeviceInfo::ray_query); elsewhere the context is made without them and
    // ray_query_enabled() says so. Off by default: only the bench's ray-query tracer uses them.
    bool ray_query = false;
};

// What raystack needs to know about a device, queried at run time rather than assumed.
struct DeviceInfo {
    std::uint32_t index = 0;
    std::string name;
    VkPhysicalDeviceType type = VK_PHYSICAL_DEVICE_TYPE_OTHER;
    std::string driver_name;
    std::string driver_info;
    std::uint32_t api_version = 0;
    std::uint64_t max_storage_buffer_range = 0;
    std::uint32_t max_compute_workgroup_invocations = 0;
    std::uint32_t max_push_constants_size = 0;
    std::uint32_t subgroup_size = 0;
    float timestamp_period_ns = 0.0f;
    bool has_compute_queue = false;
    bool presents = false;            // with a surface: a graphics + compute queue presents to it, and VK_KHR_swapchain
    bool timestamps = false;          // the compute queue supports timestamp queries
    bool descriptor_indexing = false; // runtimeDescriptorArray + non-uniform indexing of storage buffers
    // Bindless textures (docs/textures.md): runtimeDescriptorArray, shaderSampledImageArrayNonUniformIndexing
    // and descriptorBindingPartiallyBound; enabled on the device wherever present.
    bool bindless_textures = false;
    // The most sampled images one compute shader may see: the least of maxPerStageDescriptorSampledImages,
    // maxDescriptorSetSampledImages and maxPerStageResources.
    std::uint32_t max_sampled_images = 0;
    std::uint32_t max_image_dimension_2d = 0;
    // The most storage-buffer descriptors one compute shader may see: the least of
    // maxPerStageDescriptorStorageBuffers, maxDescriptorSetStorageBuffers and maxPerStageResources (the
    // spec's minimum is 4; storage windows bind several descriptors per array, shared/storage_windows.h).
    std::uint32_t max_storage_buffers = 0;
    // VK_KHR_ray_query, VK_KHR_acceleration_structure (+ VK_KHR_deferred_host_operations) and the features
    // rayQuery, accelerationStructure and bufferDeviceAddress: what a ray-query trace kernel needs.
    bool ray_query = false;
    // VkPhysicalDeviceAccelerationStructurePropertiesKHR::minAccelerationStructureScratchOffsetAlignment
    // (0 without ray_query).
    std::uint32_t acceleration_structure_scratch_alignment = 0;
    std::uint64_t device_local_bytes = 0;
    // VK_EXT_external_memory_host: minImportedHostPointerAlignment, 0 without the extension.
    std::uint64_t host_pointer_alignment = 0;
};

const char* device_type_name(VkPhysicalDeviceType type);

class VulkanContext {
public:
    explicit VulkanContext(const ContextOptions& options = {});
    ~VulkanContext();
    VulkanContext(const VulkanContext&) = delete;
    VulkanContext& operator=(const VulkanContext&) = delete;

    VkInstance instance() const { return instance_; }
    VkSurfaceKHR surface() const { return surface_; } // VK_NULL_HANDLE when headless
    VkDevice device() const { return device_; }
    VkPhysicalDevice physical_device() const { return physical_device_; }
    VkQueue queue() const { return queue_; }
    std::uint32_t queue_family() const { return queue_family_; }
    const DeviceInfo& info() const { return devices_[chosen_]; }
    const std::vector<DeviceInfo>& devices() const { return devices_; }
    bool validating() const { return messenger_ != VK_NULL_HANDLE; }
    // Ray queries were asked for (ContextOptions::ray_query) and the device has them: enabled on the device.
    bool ray_query_enabled() const { return ray_query_enabled_; }
    // The device has DeviceInfo::bindless_textures, and its features are enabled.
    bool bindless_textures_enabled() const { return bindless_textures_enabled_; }
    // A CPU device with VK_EXT_external_memory_host, enabled: its large device buffers live in host memory
    // raystack maps (gpu/host_allocation.h). Null elsewhere. On a GPU, imported host memory would be read
    // across the bus, so it is never used there.
    PFN_vkGetMemoryHostPointerPropertiesEXT host_pointer_properties() const { return host_pointer_properties_; }

    // Warnings and errors the validation layers reported so far.
    std::uint32_t validation_messages() const { return validation_messages_.load(); }

    // A memory type with all of `required` among those in type_bits, or none.
    std::optional<std::uint32_t> find_memory_type(std::uint32_t type_bits, VkMemoryPropertyFlags required) const;

    // Records commands into a fresh command buffer, submits it and waits on a fence.
    void submit_and_wait(const std::function<void(VkCommandBuffer)>& record) const;

private:
    void release();
    static VKAPI_ATTR VkBool32 VKAPI_CALL on_validation_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                                VkDebugUtilsMessageTypeFlagsEXT type,
                                                                const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                                void* self);

    VkInstance instance_ = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    VkSurfaceKHR surface_ = VK_NULL_HANDLE;
    VkPhysicalDevice physical_device_ = VK_NULL_HANDLE;
    VkDevice device_ = VK_NULL_HANDLE;
    VkQueue queue_ = VK_NULL_HANDLE;
    std::uint32_t queue_family_ = 0;
    VkCommandPool command_pool_ = VK_NULL_HANDLE;
    std::vector<DeviceInfo> devices_;
    std::size_t chosen_ = 0;
    bool ray_query_enabled_ = false;
    bool bindless_textures_enabled_ = false;
    PFN_vkGetMemoryHostPointerPropertiesEXT host_pointer_properties_ = nullptr;
    std::atomic<std::uint32_t> validation_messages_{0};
};

} // namespace rs
