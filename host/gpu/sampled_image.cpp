#include "gpu/sampled_image.h"

#include <algorithm>
#include <cstring>
#include <string>

#include "gpu/buffer.h"
#include "gpu/image_barrier.h"
#include "gpu/vk_check.h"

namespace rs {

SampledImage::SampledImage(const VulkanContext& context, std::uint32_t width, std::uint32_t height,
                           std::uint32_t levels, VkFormat format)
    : device_(context.device()), levels_(levels)
{
    try {
        VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
        info.imageType = VK_IMAGE_TYPE_2D;
        info.format = format;
        info.extent = {width, height, 1};
        info.mipLevels = levels;
        info.arrayLayers = 1;
        info.samples = VK_SAMPLE_COUNT_1_BIT;
        info.tiling = VK_IMAGE_TILING_OPTIMAL;
        info.usage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
        info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
        info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
        vk_check(vkCreateImage(device_, &info, nullptr, &image_), "vkCreateImage");
        VkMemoryRequirements req;
        vkGetImageMemoryRequirements(device_, image_, &req);
        std::optional<std::uint32_t> type = context.find_memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
        if (!type)
            type = context.find_memory_type(req.memoryTypeBits, 0);
        if (!type)
            throw GpuError("no memory type for a " + std::to_string(width) + "x" + std::to_string(height) + " image");
        VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
        alloc.allocationSize = req.size;
        alloc.memoryTypeIndex = *type;
        vk_check(vkAllocateMemory(device_, &alloc, nullptr, &memory_), "vkAllocateMemory (image)");
        bytes_ = req.size;
        vk_check(vkBindImageMemory(device_, image_, memory_, 0), "vkBindImageMemory");
        VkImageViewCreateInfo view{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        view.image = image_;
        view.viewType = VK_IMAGE_VIEW_TYPE_2D;
        view.format = format;
        view.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, levels, 0, 1};
        vk_check(vkCreateImageView(device_, &view, nullptr, &view_), "vkCreateImageView");
    } catch (...) {
        release();
        throw;
    }
}

SampledImage::SampledImage(SampledImage&& other) noexcept
    : device_(other.device_), image_(other.image_), memory_(other.memory_), view_(other.view_), levels_(other.levels_),
      bytes_(other.bytes_)
{
    other.image_ = VK_NULL_HANDLE;
    other.memory_ = VK_NULL_HANDLE;
    other.view_ = VK_NULL_HANDLE;
}

SampledImage::~SampledImage() { release(); }

void SampledImage::release()
{
    if (view_)
        vkDestroyImageView(device_, view_, nullptr);
    if (image_)
        vkDestroyImage(device_, image_, nullptr);
    if (memory_)
        vkFreeMemory(device_, memory_, nullptr);
    view_ = VK_NULL_HANDLE;
    image_ = VK_NULL_HANDLE;
    memory_ = VK_NULL_HANDLE;
}

void upload_images(const VulkanContext& context, std::span<SampledImage* const> images,
                   std::span<const SampledImage::Levels> data)
{
    if (images.size() != data.size())
        throw GpuError("upload_images: " + std::to_string(images.size()) + " images, " + std::to_string(data.size()) +
                       " sets of levels");
    if (images.empty())
        return;
    // Every level at an offset aligned to 16 bytes (a multiple of the texel size, 4, which is what
    // vkCmdCopyBufferToImage requires of bufferOffset for a colour format, Vulkan 1.3, 20.4).
    VkDeviceSize total = 0;
    for (std::size_t i = 0; i < data.size(); ++i) {
        if (data[i].levels.size() != images[i]->levels())
            throw GpuError("upload_images: image " + std::to_string(i) + " has " + std::to_string(images[i]->levels()) +
                           " levels, the data " + std::to_string(data[i].levels.size()));
        for (std::size_t k = 0; k < data[i].levels.size(); ++k) {
            const std::uint64_t w = std::max(data[i].width >> k, 1u), h = std::max(data[i].height >> k, 1u);
            if (data[i].levels[k].size() != w * h)
                throw GpuError("upload_images: level " + std::to_string(k) + " of image " + std::to_string(i) +
                               " holds " + std::to_string(data[i].levels[k].size()) + " texels, not " +
                               std::to_string(w * h));
            total += (w * h * 4 + 15) / 16 * 16;
        }
    }
    Buffer staging(context, total, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, Buffer::Memory::host);
    std::vector<std::vector<VkBufferImageCopy>> regions(images.size());
    VkDeviceSize offset = 0;
    for (std::size_t i = 0; i < data.size(); ++i)
        for (std::size_t k = 0; k < data[i].levels.size(); ++k) {
            const std::uint32_t w = std::max(data[i].width >> k, 1u), h = std::max(data[i].height >> k, 1u);
            std::memcpy(static_cast<char*>(staging.mapped()) + offset, data[i].levels[k].data(), std::size_t(w) * h * 4);
            VkBufferImageCopy region{};
            region.bufferOffset = offset;
            region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, std::uint32_t(k), 0, 1};
            region.imageExtent = {w, h, 1};
            regions[i].push_back(region);
            offset += (std::uint64_t(w) * h * 4 + 15) / 16 * 16;
        }
    auto barriers = [&](VkImageLayout from, VkImageLayout to, VkAccessFlags src, VkAccessFlags dst) {
        std::vector<VkImageMemoryBarrier> out;
        for (SampledImage* image : images)
            out.push_back(image_memory_barrier(image->image(), image->levels(), from, to, src, dst));
        return out;
    };
    const std::vector<VkImageMemoryBarrier> to_transfer =
        barriers(VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 0, VK_ACCESS_TRANSFER_WRITE_BIT);
    const std::vector<VkImageMemoryBarrier> to_shader =
        barriers(VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                 VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_SHADER_READ_BIT);
    context.submit_and_wait([&](VkCommandBuffer cmd) {
        // The images are new: nothing to wait for before the transition (TOP_OF_PIPE, no access).
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0,
                             nullptr, std::uint32_t(to_transfer.size()), to_transfer.data());
        for (std::size_t i = 0; i < images.size(); ++i)
            vkCmdCopyBufferToImage(cmd, staging.handle(), images[i]->image(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                                   std::uint32_t(regions[i].size()), regions[i].data());
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 0, nullptr, 0,
                             nullptr, std::uint32_t(to_shader.size()), to_shader.data());
    });
}

namespace {

VkSampler create_sampler(VkDevice device, VkSamplerAddressMode address_u, VkSamplerAddressMode address_v, VkFilter mag_filter)
{
    VkSamplerCreateInfo info{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    info.magFilter = mag_filter;
    info.minFilter = VK_FILTER_LINEAR;
    info.mipmapMode = VK_SAMPLER_MIPMAP_MODE_LINEAR;
    info.addressModeU = address_u;
    info.addressModeV = address_v;
    info.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    info.minLod = 0.0f;
    info.maxLod = VK_LOD_CLAMP_NONE; // the view's level count clamps
    info.borderColor = VK_BORDER_COLOR_FLOAT_TRANSPARENT_BLACK;
    VkSampler sampler = VK_NULL_HANDLE;
    vk_check(vkCreateSampler(device, &info, nullptr, &sampler), "vkCreateSampler");
    return sampler;
}

} // namespace

Sampler::Sampler(const VulkanContext& context, VkSamplerAddressMode address_u, VkSamplerAddressMode address_v,
                 VkFilter mag_filter)
    : DeviceObject(context.device(), create_sampler(context.device(), address_u, address_v, mag_filter))
{
}

} // namespace rs
