// The bindless texture path (docs/textures.md): every packed texture as a VkImage with the same mip levels the
// buffer path stores (packed/mip_chain.h), one VkSampler per distinct sampler state, and one array of combined
// image samplers (set 1, binding 0 of the *_bindless shaders, lib/texture_sampling.glsl) that the
// TextureRecords index.
#pragma once

#include <cstdint>
#include <vector>

#include <vulkan/vulkan.h>

#include "gpu/sampled_image.h"
#include "gpu/vulkan_context.h"
#include "packed/texture_packing.h"

namespace rs {

class BindlessTextures {
public:
    // Uploads the images (one submission). Requires context.bindless_textures_enabled().
    BindlessTextures(const VulkanContext& context, const PackedTextures& textures);

    // textures.records with image.x the element of the image array instead of the first texel; everything
    // else (size, level count, wrap / filter bits the ray-cone LOD and the records' users read) unchanged.
    const std::vector<gpu::TextureRecord>& records() const { return records_; }
    // One combined image sampler per array element, in element order.
    const std::vector<VkDescriptorImageInfo>& descriptors() const { return descriptors_; }
    std::size_t image_count() const { return images_.size(); }
    std::size_t sampler_count() const { return samplers_.size(); }
    std::uint64_t image_bytes() const;

    // The array elements a scene needs: distinct (image, sampler) pairs of its records.
    static std::uint32_t element_count(const PackedTextures& textures);

private:
    std::vector<SampledImage> images_;
    std::vector<Sampler> samplers_;
    std::vector<gpu::TextureRecord> records_;
    std::vector<VkDescriptorImageInfo> descriptors_;
};

} // namespace rs
