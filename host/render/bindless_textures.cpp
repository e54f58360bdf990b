#include "render/bindless_textures.h"

#include <algorithm>
#include <map>
#include <string>
#include <utility>

#include "gpu/vk_check.h"

namespace rs {
namespace {

constexpr std::uint32_t sampler_bits_mask =
    (3u << gpu::RS_TEXTURE_WRAP_S_SHIFT) | (3u << gpu::RS_TEXTURE_WRAP_T_SHIFT) | gpu::RS_TEXTURE_NEAREST;

std::uint32_t level_count(const gpu::TextureRecord& r)
{
    return std::clamp((r.image.w >> gpu::RS_TEXTURE_LEVELS_SHIFT) & gpu::RS_TEXTURE_LEVELS_MASK, 1u,
                      gpu::RS_TEXTURE_MAX_LEVELS);
}

// glTF's wrap modes (3.8.4.2) are OpenGL's, which Vulkan's address modes reproduce texel for texel
// (Vulkan 1.3, 16.9.1 "Wrapping Operation").
VkSamplerAddressMode address_mode(std::uint32_t wrap)
{
    switch (wrap) {
    case gpu::RS_TEXTURE_WRAP_CLAMP: return VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    case gpu::RS_TEXTURE_WRAP_MIRROR: return VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT;
    default: return VK_SAMPLER_ADDRESS_MODE_REPEAT;
    }
}

// (first texel of level 0, sampler bits) of every record, in the order records first name them.
std::vector<std::pair<std::uint32_t, std::uint32_t>> elements(const PackedTextures& textures)
{
    std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
    for (const gpu::TextureRecord& r : textures.records) {
        std::pair<std::uint32_t, std::uint32_t> key{r.image.x, r.image.w & sampler_bits_mask};
        if (std::find(out.begin(), out.end(), key) == out.end())
            out.push_back(key);
    }
    return out;
}

} // namespace

std::uint32_t BindlessTextures::element_count(const PackedTextures& textures)
{
    return std::uint32_t(elements(textures).size());
}

BindlessTextures::BindlessTextures(const VulkanContext& context, const PackedTextures& textures)
    : records_(textures.records)
{
    if (!context.bindless_textures_enabled())
        throw GpuError("bindless textures need descriptor indexing, which " + context.info().name + " lacks");
    // One image per distinct level-0 texel range, its levels exactly the ones the buffer path samples.
    std::map<std::uint32_t, std::size_t> image_of_texel;
    std::vector<SampledImage::Levels> data;
    for (const gpu::TextureRecord& r : textures.records) {
        if (image_of_texel.count(r.image.x))
            continue;
        SampledImage::Levels levels{r.image.y, r.image.z, {}};
        std::size_t first = r.image.x;
        for (std::uint32_t k = 0; k < level_count(r); ++k) {
            const std::size_t n = std::size_t(std::max(r.image.y >> k, 1u)) * std::max(r.image.z >> k, 1u);
            if (first + n > textures.texels.size())
                throw GpuError("a texture record points past the packed texels");
            levels.levels.push_back(std::span(textures.texels).subspan(first, n));
            first += n;
        }
        image_of_texel[r.image.x] = images_.size();
        // UNORM, not SRGB: the loader decoded sRGB colour textures to linear before quantising (and the mip
        // chain averaged them in linear space), so the texels are linear already, as the buffer path reads
        // them; an _SRGB view would decode them a second time.
        images_.emplace_back(context, r.image.y, r.image.z, level_count(r), VK_FORMAT_R8G8B8A8_UNORM);
        data.push_back(std::move(levels));
    }
    std::vector<SampledImage*> targets;
    for (SampledImage& image : images_)
        targets.push_back(&image);
    upload_images(context, targets, data);

    std::map<std::uint32_t, std::size_t> sampler_of_bits;
    const std::vector<std::pair<std::uint32_t, std::uint32_t>> keys = elements(textures);
    for (auto [texel, bits] : keys) {
        if (!sampler_of_bits.count(bits)) {
            sampler_of_bits[bits] = samplers_.size();
            samplers_.emplace_back(context, address_mode((bits >> gpu::RS_TEXTURE_WRAP_S_SHIFT) & 3u),
                                   address_mode((bits >> gpu::RS_TEXTURE_WRAP_T_SHIFT) & 3u),
                                   (bits & gpu::RS_TEXTURE_NEAREST) ? VK_FILTER_NEAREST : VK_FILTER_LINEAR);
        }
        descriptors_.push_back({samplers_[sampler_of_bits[bits]].handle(), images_[image_of_texel[texel]].view(),
                                VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL});
    }
    for (gpu::TextureRecord& r : records_) {
        std::pair<std::uint32_t, std::uint32_t> key{r.image.x, r.image.w & sampler_bits_mask};
        r.image.x = std::uint32_t(std::find(keys.begin(), keys.end(), key) - keys.begin());
    }
}

std::uint64_t BindlessTextures::image_bytes() const
{
    std::uint64_t total = 0;
    for (const SampledImage& image : images_)
        total += image.bytes();
    return total;
}

} // namespace rs
