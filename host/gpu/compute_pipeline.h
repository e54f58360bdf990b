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
    ComputePipeline(const VulkanContext& context, const std::string& shader_name,
                    const std::vector<VkDescriptorType>& bindings, std::uint32_t push_constant_bytes,
                    const std::vector<std::uint32_t>& specialization = {});
    ~ComputePipeline();
    ComputePipeline(const ComputePipeline&) = delete;
    ComputePipeline& operator=(const ComputePipeline&) = delete;

    void bind_buffer(std::uint32_t binding, const Buffer& buffer);
    // For a binding of type VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR (ray queries).
    void bind_acceleration_structure(std::uint32_t binding, VkAccelerationStructureKHR structure);
    // Binds the pipeline and its descriptor set and sets the push constants.
    void record_bind(VkCommandBuffer cmd, const void* push_constants) const;

private:
    VkDevice device_ = VK_NULL_HANDLE;
    std::vector<VkDescriptorType> bindings_;
    std::uint32_t push_constant_bytes_ = 0;
    VkShaderModule module_ = VK_NULL_HANDLE;
    VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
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
