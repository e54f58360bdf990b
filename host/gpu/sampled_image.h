// Sampled images with their mip chains and samplers, for bindless textures (render/bindless_textures.h,
// docs/textures.md). Each class owns its Vulkan objects.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <vulkan/vulkan.h>

#include "gpu/device_object.h"
#include "gpu/vulkan_context.h"

namespace rs {

// A 2D RGBA8 image with every mip level, in VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL once uploaded, and a
// view over all its levels.
class SampledImage {
public:
    // levels[k] is level k: max(1, width >> k) x max(1, height >> k) texels, rows top to bottom, R in the low
    // byte of each uint (the byte order of VK_FORMAT_R8G8B8A8_* on a little-endian host).
    struct Levels {
        std::uint32_t width = 0;
        std::uint32_t height = 0;
        std::vector<std::span<const std::uint32_t>> levels;
    };
    SampledImage(const VulkanContext& context, std::uint32_t width, std::uint32_t height, std::uint32_t levels,
                 VkFormat format);
    ~SampledImage();
    SampledImage(SampledImage&& other) noexcept;
    SampledImage(const SampledImage&) = delete;
    SampledImage& operator=(const SampledImage&) = delete;
    SampledImage& operator=(SampledImage&&) = delete;

    VkImage image() const { return image_; }
    VkImageView view() const { return view_; }
    std::uint32_t levels() const { return levels_; }
    VkDeviceSize bytes() const { return bytes_; } // the memory bound to it

private:
    VkDevice device_ = VK_NULL_HANDLE;
    VkImage image_ = VK_NULL_HANDLE;
    VkDeviceMemory memory_ = VK_NULL_HANDLE;
    VkImageView view_ = VK_NULL_HANDLE;
    std::uint32_t levels_ = 0;
    VkDeviceSize bytes_ = 0;
    void release();
};

// Copies every level of every image in one submission through one staging buffer, with the layout
// transitions UNDEFINED -> TRANSFER_DST_OPTIMAL before the copies and TRANSFER_DST_OPTIMAL ->
// SHADER_READ_ONLY_OPTIMAL after them, made visible to compute shader reads (Vulkan 1.3, 7.7.4 image memory
// barriers; the barrier's second scope covers the later submissions that dispatch the shaders).
// data[i] fills images[i]; its sizes and level count must match the image.
void upload_images(const VulkanContext& context, std::span<SampledImage* const> images,
                   std::span<const SampledImage::Levels> data);

// A sampler: wrap mode per axis, magnification filter, and linear minification between linear mipmaps
// (trilinear) over every level of the image it is combined with.
class Sampler : public DeviceObject<VkSampler, vkDestroySampler> {
public:
    Sampler(const VulkanContext& context, VkSamplerAddressMode address_u, VkSamplerAddressMode address_v,
            VkFilter mag_filter);
};

} // namespace rs
