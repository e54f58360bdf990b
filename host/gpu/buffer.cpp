#include "gpu/buffer.h"

#include <algorithm>
#include <cstring>
#include <string>

#include "gpu/vk_check.h"

namespace rs {

Buffer::Buffer(const VulkanContext& context, VkDeviceSize size, VkBufferUsageFlags usage, Memory memory)
    : device_(context.device()), size_(std::max<VkDeviceSize>(size, 16))
{
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = size_;
    info.usage = usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    vk_check(vkCreateBuffer(device_, &info, nullptr, &buffer_), "vkCreateBuffer");

    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(device_, buffer_, &req);
    const VkMemoryPropertyFlags mappable = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    std::optional<std::uint32_t> type;
    if (memory == Memory::device) {
        type = context.find_memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT | mappable);
        if (!type)
            type = context.find_memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    } else {
        type = context.find_memory_type(req.memoryTypeBits, mappable | VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
        if (!type)
            type = context.find_memory_type(req.memoryTypeBits, mappable);
    }
    if (!type) {
        vkDestroyBuffer(device_, buffer_, nullptr);
        throw GpuError("no suitable memory type for a buffer of " + std::to_string(size_) + " bytes");
    }
    VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex = *type;
    // A buffer whose address shaders or acceleration-structure builds read needs memory allocated for it.
    VkMemoryAllocateFlagsInfo address_flags{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_FLAGS_INFO};
    address_flags.flags = VK_MEMORY_ALLOCATE_DEVICE_ADDRESS_BIT;
    if (usage & VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT)
        alloc.pNext = &address_flags;
    VkResult r = vkAllocateMemory(device_, &alloc, nullptr, &memory_);
    if (r != VK_SUCCESS) {
        vkDestroyBuffer(device_, buffer_, nullptr);
        throw GpuError("vkAllocateMemory of " + std::to_string(req.size) + " bytes failed: " + vk_result_name(r));
    }
    try {
        vk_check(vkBindBufferMemory(device_, buffer_, memory_, 0), "vkBindBufferMemory");
        VkPhysicalDeviceMemoryProperties props;
        vkGetPhysicalDeviceMemoryProperties(context.physical_device(), &props);
        if ((props.memoryTypes[*type].propertyFlags & mappable) == mappable)
            vk_check(vkMapMemory(device_, memory_, 0, VK_WHOLE_SIZE, 0, &mapped_), "vkMapMemory");
    } catch (...) {
        vkDestroyBuffer(device_, buffer_, nullptr);
        vkFreeMemory(device_, memory_, nullptr);
        throw;
    }
}

Buffer::Buffer(Buffer&& other) noexcept
    : device_(other.device_), buffer_(other.buffer_), memory_(other.memory_), size_(other.size_), mapped_(other.mapped_)
{
    other.buffer_ = VK_NULL_HANDLE;
    other.memory_ = VK_NULL_HANDLE;
    other.mapped_ = nullptr;
}

Buffer::~Buffer()
{
    if (buffer_)
        vkDestroyBuffer(device_, buffer_, nullptr);
    if (memory_)
        vkFreeMemory(device_, memory_, nullptr); // unmaps implicitly
}

Buffer make_device_buffer(const VulkanContext& context, std::span<const std::byte> data, VkBufferUsageFlags usage)
{
    Buffer buffer(context, data.size(), usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                  Buffer::Memory::device);
    if (!data.empty())
        upload(context, buffer, data);
    return buffer;
}

void upload(const VulkanContext& context, Buffer& destination, std::span<const std::byte> data)
{
    if (data.size() > destination.size())
        throw GpuError("upload of " + std::to_string(data.size()) + " bytes into a buffer of " +
                       std::to_string(destination.size()));
    if (destination.mapped()) {
        // Host writes before vkQueueSubmit are visible to the device (Vulkan spec, 7.9 "Host Write Ordering
        // Guarantees"); the memory is coherent, so no flush is needed.
        std::memcpy(destination.mapped(), data.data(), data.size());
        return;
    }
    Buffer staging(context, data.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, Buffer::Memory::host);
    std::memcpy(staging.mapped(), data.data(), data.size());
    context.submit_and_wait([&](VkCommandBuffer cmd) {
        VkBufferCopy region{0, 0, data.size()};
        vkCmdCopyBuffer(cmd, staging.handle(), destination.handle(), 1, &region);
        VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
        barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_UNIFORM_READ_BIT;
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &barrier, 0,
                             nullptr, 0, nullptr);
    });
}

void download(const VulkanContext& context, const Buffer& source, std::span<std::byte> out)
{
    if (out.size() > source.size())
        throw GpuError("download of " + std::to_string(out.size()) + " bytes from a buffer of " +
                       std::to_string(source.size()));
    VkMemoryBarrier to_host{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    to_host.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
    if (source.mapped()) {
        // Shader writes and transfer writes (clears) both end up here.
        to_host.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
        context.submit_and_wait([&](VkCommandBuffer cmd) {
            vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                                 VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &to_host, 0, nullptr, 0, nullptr);
        });
        std::memcpy(out.data(), source.mapped(), out.size());
        return;
    }
    Buffer staging(context, out.size(), VK_BUFFER_USAGE_TRANSFER_DST_BIT, Buffer::Memory::host);
    context.submit_and_wait([&](VkCommandBuffer cmd) {
        VkMemoryBarrier to_transfer{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
        to_transfer.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
        to_transfer.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                             VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &to_transfer, 0, nullptr, 0, nullptr);
        VkBufferCopy region{0, 0, out.size()};
        vkCmdCopyBuffer(cmd, source.handle(), staging.handle(), 1, &region);
        to_host.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &to_host, 0, nullptr,
                             0, nullptr);
    });
    std::memcpy(out.data(), staging.mapped(), out.size());
}

} // namespace rs
