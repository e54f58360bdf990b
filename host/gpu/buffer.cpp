#include "gpu/buffer.h"

#include <algorithm>
#include <cstring>
#include <string>
#include <utility>

#include "gpu/vk_check.h"

namespace rs {

namespace {
// Device buffers this large are imported host memory on a CPU device: a smaller one cannot hold a huge page.
constexpr VkDeviceSize kImportMin = HostAllocation::kAlignment;
}

Buffer::Buffer(const VulkanContext& context, VkDeviceSize size, VkBufferUsageFlags usage, Memory memory)
    : device_(context.device()), size_(std::max<VkDeviceSize>(size, 16))
{
    if (memory == Memory::device && size_ >= kImportMin && context.host_pointer_properties() &&
        import_host_memory(context, usage))
        return;
    allocate(context, usage, memory);
}

// Any step the device refuses leaves nothing behind and returns false: the buffer is then allocated by the
// driver as usual, only without huge pages.
bool Buffer::import_host_memory(const VulkanContext& context, VkBufferUsageFlags usage)
{
    constexpr auto kHandle = VK_EXTERNAL_MEMORY_HANDLE_TYPE_HOST_ALLOCATION_BIT_EXT;
    // A buffer bound to imported memory must be created for that handle type, and the handle type must be
    // importable for the buffer's usage (Vulkan spec, "External Memory Capabilities").
    VkPhysicalDeviceExternalBufferInfo query{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_EXTERNAL_BUFFER_INFO};
    query.usage = usage;
    query.handleType = kHandle;
    VkExternalBufferProperties support{VK_STRUCTURE_TYPE_EXTERNAL_BUFFER_PROPERTIES};
    vkGetPhysicalDeviceExternalBufferProperties(context.physical_device(), &query, &support);
    if (!(support.externalMemoryProperties.externalMemoryFeatures & VK_EXTERNAL_MEMORY_FEATURE_IMPORTABLE_BIT))
        return false;

    VkExternalMemoryBufferCreateInfo external{VK_STRUCTURE_TYPE_EXTERNAL_MEMORY_BUFFER_CREATE_INFO};
    external.handleTypes = kHandle;
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO, &external};
    info.size = size_;
    info.usage = usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    if (vkCreateBuffer(device_, &info, nullptr, &buffer_) != VK_SUCCESS) {
        buffer_ = VK_NULL_HANDLE;
        return false;
    }
    auto give_up = [&] {
        vkDestroyBuffer(device_, buffer_, nullptr);
        buffer_ = VK_NULL_HANDLE;
        host_.reset();
        return false;
    };
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(device_, buffer_, &req);
    const std::uint64_t alignment = std::max<std::uint64_t>(context.info().host_pointer_alignment, req.alignment);
    if (alignment & (alignment - 1) || alignment > HostAllocation::kAlignment)
        return give_up();
    try {
        host_.emplace(std::size_t(req.size), std::size_t(alignment));
    } catch (const GpuError&) {
        return give_up();
    }
    VkMemoryHostPointerPropertiesEXT pointer{VK_STRUCTURE_TYPE_MEMORY_HOST_POINTER_PROPERTIES_EXT};
    if (context.host_pointer_properties()(device_, kHandle, host_->data(), &pointer) != VK_SUCCESS)
        return give_up();
    const VkMemoryPropertyFlags mappable = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    const std::optional<std::uint32_t> type =
        context.find_memory_type(req.memoryTypeBits & pointer.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT | mappable);
    if (!type)
        return give_up();
    VkImportMemoryHostPointerInfoEXT import{VK_STRUCTURE_TYPE_IMPORT_MEMORY_HOST_POINTER_INFO_EXT};
    import.handleType = kHandle;
    import.pHostPointer = host_->data();
    VkMemoryAllocateFlagsInfo address_flags{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_FLAGS_INFO, &import};
    address_flags.flags = VK_MEMORY_ALLOCATE_DEVICE_ADDRESS_BIT;
    VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    alloc.pNext = (usage & VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT) ? static_cast<const void*>(&address_flags) : &import;
    alloc.allocationSize = host_->size();
    alloc.memoryTypeIndex = *type;
    if (vkAllocateMemory(device_, &alloc, nullptr, &memory_) != VK_SUCCESS) {
        memory_ = VK_NULL_HANDLE;
        return give_up();
    }
    if (vkBindBufferMemory(device_, buffer_, memory_, 0) != VK_SUCCESS) {
        vkFreeMemory(device_, memory_, nullptr);
        memory_ = VK_NULL_HANDLE;
        return give_up();
    }
    mapped_ = host_->data(); // coherent: the memory type is HOST_COHERENT
    return true;
}

void Buffer::allocate(const VulkanContext& context, VkBufferUsageFlags usage, Memory memory)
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
    : device_(other.device_), buffer_(other.buffer_), memory_(other.memory_), size_(other.size_), mapped_(other.mapped_),
      host_(std::move(other.host_))
{
    other.host_.reset();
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
