// A compute pipeline built from embedded SPIR-V, with its descriptor set layout, one descriptor set and a
// push-constant range.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "gpu/buffer.h"
#include "gpu/vulkan_context.h"

namespace rs {

class ComputePipeline {
public:
    // bindings[i] is the descriptor type of binding i in set 0; specialization[i] the 32-bit value of the
    // shader's specialization constant with constant_id i (a bool as 0 or 1), where it has one.
    // descriptor_counts[i] (1 where absent) is the array size of binding i: several descriptors of one buffer
    // (storage windows, render/storage_windows.h).
    // sampled_images > 0 adds set 1 with binding 0 an array of that many combined image samplers, partially
    // bound (bindless textures: the device needs VulkanContext::bindless_textures_enabled()).
    ComputePipeline(const VulkanContext& context, const std::string& shader_name,
                    const std::vector<VkDescriptorType>& bindings, std::uint32_t push_constant_bytes,
                    const std::vector<std::uint32_t>& specialization = {}, std::uint32_t sampled_images = 0,
                    const std::vector<std::uint32_t>& descriptor_counts = {});
    ~ComputePipeline();
    ComputePipeline(const ComputePipeline&) = delete;
    ComputePipeline& operator=(const ComputePipeline&) = delete;

    // Every element of the binding's array to the whole buffer.
    void bind_buffer(std::uint32_t binding, const Buffer& buffer);
    // Element `element` of the binding's array to `range` bytes of the buffer from `offset`.
    void bind_buffer_range(std::uint32_t binding, std::uint32_t element, const Buffer& buffer, VkDeviceSize offset,
                           VkDeviceSize range);
    // For a binding of type VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER.
    void bind_texel_buffer(std::uint32_t binding, VkBufferView view);
    // For a binding of type VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR (ray queries).
    void bind_acceleration_structure(std::uint32_t binding, VkAccelerationStructureKHR structure);
    // Elements 0 .. images.size() - 1 of set 1's image array (images in SHADER_READ_ONLY_OPTIMAL).
    void bind_sampled_images(const std::vector<VkDescriptorImageInfo>& images);
    // Binds the pipeline and its descriptor set and sets the push constants.
    void record_bind(VkCommandBuffer cmd, const void* push_constants) const;

private:
    VkDevice device_ = VK_NULL_HANDLE;
    std::vector<VkDescriptorType> bindings_;
    std::vector<std::uint32_t> descriptor_counts_; // per binding
    std::uint32_t push_constant_bytes_ = 0;
    VkShaderModule module_ = VK_NULL_HANDLE;
    VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
    std::uint32_t sampled_images_ = 0;
    VkDescriptorSetLayout image_set_layout_ = VK_NULL_HANDLE; // set 1, with sampled_images_ > 0
    VkDescriptorSet image_set_ = VK_NULL_HANDLE;
    VkPipelineLayout layout_ = VK_NULL_HANDLE;
    VkPipeline pipeline_ = VK_NULL_HANDLE;
    VkDescriptorPool pool_ = VK_NULL_HANDLE;
    VkDescriptorSet set_ = VK_NULL_HANDLE;
    void release();
};

// GPU time between two points of a command buffer, from timestamp queries (where the queue has them).
class GpuTimer {
public:
    explicit GpuTimer(const VulkanContext& context);
    ~GpuTimer();
    GpuTimer(const GpuTimer&) = delete;
    GpuTimer& operator=(const GpuTimer&) = delete;
    bool available() const { return pool_ != VK_NULL_HANDLE; }
    void record_start(VkCommandBuffer cmd) const;
    void record_stop(VkCommandBuffer cmd) const;
    // Seconds between start and stop of the last submission that recorded both (after it finished).
    double seconds() const;

private:
    VkDevice device_ = VK_NULL_HANDLE;
    VkQueryPool pool_ = VK_NULL_HANDLE;
    double period_ns_ = 0.0;
};

} // namespace rs
