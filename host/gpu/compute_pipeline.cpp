#include "gpu/compute_pipeline.h"

#include <algorithm>
#include <map>

#include "gpu/embedded_spirv.h"
#include "gpu/vk_check.h"

namespace rs {

ComputePipeline::ComputePipeline(const VulkanContext& context, const std::string& shader_name,
                                 const std::vector<VkDescriptorType>& bindings, std::uint32_t push_constant_bytes,
                                 const std::vector<std::uint32_t>& specialization, std::uint32_t sampled_images,
                                 const std::vector<std::uint32_t>& descriptor_counts)
    : device_(context.device()), bindings_(bindings), descriptor_counts_(bindings.size(), 1u),
      push_constant_bytes_(push_constant_bytes),
      sampled_images_(sampled_images)
{
    if (sampled_images > 0 && !context.bindless_textures_enabled())
        throw GpuError(shader_name + ": an image array needs descriptor indexing, which " + context.info().name + " lacks");
    std::vector<std::uint32_t> spirv = embedded_spirv(shader_name);
    if (spirv.empty())
        throw GpuError("no embedded shader named " + shader_name);
    if (push_constant_bytes > context.info().max_push_constants_size)
        throw GpuError(shader_name + ": " + std::to_string(push_constant_bytes) + " bytes of push constants exceed the device's " +
                       std::to_string(context.info().max_push_constants_size));
    try {
        VkShaderModuleCreateInfo module_info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
        module_info.codeSize = spirv.size() * 4;
        module_info.pCode = spirv.data();
        vk_check(vkCreateShaderModule(device_, &module_info, nullptr, &module_), "vkCreateShaderModule");

        std::vector<VkDescriptorSetLayoutBinding> layout_bindings;
        std::map<VkDescriptorType, std::uint32_t> counts;
        for (std::uint32_t i = 0; i < bindings.size(); ++i) {
            if (i < descriptor_counts.size())
                descriptor_counts_[i] = std::max(descriptor_counts[i], 1u);
            layout_bindings.push_back({i, bindings[i], descriptor_counts_[i], VK_SHADER_STAGE_COMPUTE_BIT, nullptr});
            counts[bindings[i]] += descriptor_counts_[i];
        }
        if (counts[VK_DESCRIPTOR_TYPE_STORAGE_BUFFER] > context.info().max_storage_buffers)
            throw GpuError(shader_name + ": " + std::to_string(counts[VK_DESCRIPTOR_TYPE_STORAGE_BUFFER]) +
                           " storage-buffer descriptors exceed the device's limit of " +
                           std::to_string(context.info().max_storage_buffers) +
                           " per shader (maxPerStageDescriptorStorageBuffers)");
        VkDescriptorSetLayoutCreateInfo set_info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
        set_info.bindingCount = static_cast<std::uint32_t>(layout_bindings.size());
        set_info.pBindings = layout_bindings.data();
        vk_check(vkCreateDescriptorSetLayout(device_, &set_info, nullptr, &set_layout_), "vkCreateDescriptorSetLayout");
        std::vector<VkDescriptorSetLayout> set_layouts{set_layout_};
        if (sampled_images > 0) {
            // Partially bound: elements past those written (none, for a scene without textures) are never read
            // (Vulkan 1.3, 14.2.1, VK_DESCRIPTOR_BINDING_PARTIALLY_BOUND_BIT).
            VkDescriptorSetLayoutBinding images{0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, sampled_images,
                                                VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
            VkDescriptorBindingFlags flags = VK_DESCRIPTOR_BINDING_PARTIALLY_BOUND_BIT;
            VkDescriptorSetLayoutBindingFlagsCreateInfo flags_info{
                VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_BINDING_FLAGS_CREATE_INFO};
            flags_info.bindingCount = 1;
            flags_info.pBindingFlags = &flags;
            VkDescriptorSetLayoutCreateInfo image_set_info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO, &flags_info};
            image_set_info.bindingCount = 1;
            image_set_info.pBindings = &images;
            vk_check(vkCreateDescriptorSetLayout(device_, &image_set_info, nullptr, &image_set_layout_),
                     "vkCreateDescriptorSetLayout (images)");
            set_layouts.push_back(image_set_layout_);
            counts[VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER] += sampled_images;
        }

        VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, push_constant_bytes};
        VkPipelineLayoutCreateInfo layout_info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
        layout_info.setLayoutCount = std::uint32_t(set_layouts.size());
        layout_info.pSetLayouts = set_layouts.data();
        layout_info.pushConstantRangeCount = push_constant_bytes ? 1 : 0;
        layout_info.pPushConstantRanges = &range;
        vk_check(vkCreatePipelineLayout(device_, &layout_info, nullptr, &layout_), "vkCreatePipelineLayout");

        VkComputePipelineCreateInfo pipeline_info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
        pipeline_info.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
        pipeline_info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
        pipeline_info.stage.module = module_;
        pipeline_info.stage.pName = "main";
        std::vector<VkSpecializationMapEntry> entries;
        for (std::uint32_t id = 0; id < specialization.size(); ++id)
            entries.push_back({id, id * std::uint32_t(sizeof(std::uint32_t)), sizeof(std::uint32_t)});
        VkSpecializationInfo specialization_info{std::uint32_t(entries.size()), entries.data(),
                                                 specialization.size() * sizeof(std::uint32_t), specialization.data()};
        if (!specialization.empty())
            pipeline_info.stage.pSpecializationInfo = &specialization_info;
        pipeline_info.layout = layout_;
        vk_check(vkCreateComputePipelines(device_, VK_NULL_HANDLE, 1, &pipeline_info, nullptr, &pipeline_),
                 ("vkCreateComputePipelines (" + shader_name + ")").c_str());

        std::vector<VkDescriptorPoolSize> sizes;
        for (auto [type, count] : counts)
            sizes.push_back({type, count});
        VkDescriptorPoolCreateInfo pool_info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
        pool_info.maxSets = std::uint32_t(set_layouts.size());
        pool_info.poolSizeCount = static_cast<std::uint32_t>(sizes.size());
        pool_info.pPoolSizes = sizes.data();
        vk_check(vkCreateDescriptorPool(device_, &pool_info, nullptr, &pool_), "vkCreateDescriptorPool");
        VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
        alloc.descriptorPool = pool_;
        alloc.descriptorSetCount = 1;
        alloc.pSetLayouts = &set_layout_;
        vk_check(vkAllocateDescriptorSets(device_, &alloc, &set_), "vkAllocateDescriptorSets");
        if (image_set_layout_) {
            alloc.pSetLayouts = &image_set_layout_;
            vk_check(vkAllocateDescriptorSets(device_, &alloc, &image_set_), "vkAllocateDescriptorSets (images)");
        }
    } catch (...) {
        release();
        throw;
    }
}

ComputePipeline::~ComputePipeline() { release(); }

void ComputePipeline::release()
{
    if (pool_)
        vkDestroyDescriptorPool(device_, pool_, nullptr);
    if (pipeline_)
        vkDestroyPipeline(device_, pipeline_, nullptr);
    if (layout_)
        vkDestroyPipelineLayout(device_, layout_, nullptr);
    if (set_layout_)
        vkDestroyDescriptorSetLayout(device_, set_layout_, nullptr);
    if (image_set_layout_)
        vkDestroyDescriptorSetLayout(device_, image_set_layout_, nullptr);
    image_set_layout_ = VK_NULL_HANDLE;
    image_set_ = VK_NULL_HANDLE; // freed with the pool
    if (module_)
        vkDestroyShaderModule(device_, module_, nullptr);
    pool_ = VK_NULL_HANDLE;
    pipeline_ = VK_NULL_HANDLE;
    layout_ = VK_NULL_HANDLE;
    set_layout_ = VK_NULL_HANDLE;
    module_ = VK_NULL_HANDLE;
}

void ComputePipeline::bind_buffer(std::uint32_t binding, const Buffer& buffer)
{
    if (binding >= bindings_.size())
        throw GpuError("descriptor binding " + std::to_string(binding) + " does not exist");
    for (std::uint32_t element = 0; element < descriptor_counts_[binding]; ++element)
        bind_buffer_range(binding, element, buffer, 0, VK_WHOLE_SIZE);
}

void ComputePipeline::bind_buffer_range(std::uint32_t binding, std::uint32_t element, const Buffer& buffer,
                                        VkDeviceSize offset, VkDeviceSize range)
{
    if (binding >= bindings_.size() || element >= descriptor_counts_[binding])
        throw GpuError("descriptor binding " + std::to_string(binding) + "[" + std::to_string(element) + "] does not exist");
    VkDescriptorBufferInfo info{buffer.handle(), offset, range};
    VkWriteDescriptorSet write{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    write.dstSet = set_;
    write.dstBinding = binding;
    write.dstArrayElement = element;
    write.descriptorCount = 1;
    write.descriptorType = bindings_[binding];
    write.pBufferInfo = &info;
    vkUpdateDescriptorSets(device_, 1, &write, 0, nullptr);
}

void ComputePipeline::bind_texel_buffer(std::uint32_t binding, VkBufferView view)
{
    if (binding >= bindings_.size() || bindings_[binding] != VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER)
        throw GpuError("descriptor binding " + std::to_string(binding) + " is not a uniform texel buffer");
    VkWriteDescriptorSet write{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    write.dstSet = set_;
    write.dstBinding = binding;
    write.descriptorCount = 1;
    write.descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
    write.pTexelBufferView = &view;
    vkUpdateDescriptorSets(device_, 1, &write, 0, nullptr);
}

void ComputePipeline::bind_acceleration_structure(std::uint32_t binding, VkAccelerationStructureKHR structure)
{
    if (binding >= bindings_.size() || bindings_[binding] != VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR)
        throw GpuError("descriptor binding " + std::to_string(binding) + " is not an acceleration structure");
    VkWriteDescriptorSetAccelerationStructureKHR info{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET_ACCELERATION_STRUCTURE_KHR};
    info.accelerationStructureCount = 1;
    info.pAccelerationStructures = &structure;
    VkWriteDescriptorSet write{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    write.pNext = &info;
    write.dstSet = set_;
    write.dstBinding = binding;
    write.descriptorCount = 1;
    write.descriptorType = VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR;
    vkUpdateDescriptorSets(device_, 1, &write, 0, nullptr);
}

void ComputePipeline::bind_sampled_images(const std::vector<VkDescriptorImageInfo>& images)
{
    if (images.size() > sampled_images_)
        throw GpuError(std::to_string(images.size()) + " images for an array of " + std::to_string(sampled_images_));
    if (images.empty())
        return;
    VkWriteDescriptorSet write{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    write.dstSet = image_set_;
    write.dstBinding = 0;
    write.descriptorCount = std::uint32_t(images.size());
    write.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    write.pImageInfo = images.data();
    vkUpdateDescriptorSets(device_, 1, &write, 0, nullptr);
}

void ComputePipeline::record_bind(VkCommandBuffer cmd, const void* push_constants) const
{
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_);
    const VkDescriptorSet sets[] = {set_, image_set_};
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_, 0, image_set_ ? 2 : 1, sets, 0, nullptr);
    if (push_constant_bytes_)
        vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, push_constant_bytes_, push_constants);
}

GpuTimer::GpuTimer(const VulkanContext& context) : device_(context.device())
{
    if (!context.info().timestamps)
        return;
    period_ns_ = context.info().timestamp_period_ns;
    VkQueryPoolCreateInfo info{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    info.queryType = VK_QUERY_TYPE_TIMESTAMP;
    info.queryCount = 2;
    vk_check(vkCreateQueryPool(device_, &info, nullptr, &pool_), "vkCreateQueryPool");
}

GpuTimer::~GpuTimer()
{
    if (pool_)
        vkDestroyQueryPool(device_, pool_, nullptr);
}

void GpuTimer::record_start(VkCommandBuffer cmd) const
{
    if (!pool_)
        return;
    vkCmdResetQueryPool(cmd, pool_, 0, 2);
    vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, pool_, 0);
}

void GpuTimer::record_stop(VkCommandBuffer cmd) const
{
    if (pool_)
        vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, pool_, 1);
}

double GpuTimer::seconds() const
{
    if (!pool_)
        return 0.0;
    std::uint64_t ticks[2] = {0, 0};
    vk_check(vkGetQueryPoolResults(device_, pool_, 0, 2, sizeof(ticks), ticks, sizeof(std::uint64_t),
                                   VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
             "vkGetQueryPoolResults");
    return ticks[1] > ticks[0] ? double(ticks[1] - ticks[0]) * period_ns_ * 1e-9 : 0.0;
}

} // namespace rs
