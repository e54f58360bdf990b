#include "render/texture_path.h"

#include <algorithm>

#include "gpu/vk_check.h"
#include "render/bindless_textures.h"
#include "render/renderer.h"
#include "render/storage_windows.h"

namespace rs {

std::optional<TexturePath> parse_texture_path(std::string_view text)
{
    if (text == "auto")
        return TexturePath::automatic;
    if (text == "buffers")
        return TexturePath::buffers;
    if (text == "bindless")
        return TexturePath::bindless;
    return std::nullopt;
}

const char* texture_path_name(TexturePath path)
{
    switch (path) {
    case TexturePath::buffers: return "buffers";
    case TexturePath::bindless: return "bindless";
    default: return "auto";
    }
}

TexturePath resolve_texture_path(TexturePath requested, const VulkanContext& context, const PackedTextures& textures)
{
    if (requested == TexturePath::buffers)
        return TexturePath::buffers;
    const DeviceInfo& d = context.info();
    if (!context.bindless_textures_enabled()) {
        if (requested == TexturePath::bindless)
            throw GpuError("bindless textures need descriptor indexing of sampled images (runtimeDescriptorArray, "
                           "shaderSampledImageArrayNonUniformIndexing, descriptorBindingPartiallyBound), which " +
                           d.name + " (" + d.driver_name + " " + d.driver_info +
                           ") lacks; textures from buffers work on every device");
        return TexturePath::buffers;
    }
    // Nothing to sample: the buffer build of the shaders serves as well and needs no second kernel.
    if (requested == TexturePath::automatic && textures.records.empty())
        return TexturePath::buffers;
    const std::uint32_t elements = BindlessTextures::element_count(textures);
    std::string too_much;
    // The scene's texel arrays take their descriptors from the same limit (render/storage_windows.h).
    const std::uint32_t available = d.max_sampled_images - std::min(d.max_sampled_images, scene_texel_descriptors);
    if (elements > available)
        too_much = "the scene's " + std::to_string(elements) + " textures exceed the " + std::to_string(available) +
                   " sampled images per shader the device has beside the scene's own " +
                   std::to_string(scene_texel_descriptors);
    for (const gpu::TextureRecord& r : textures.records)
        if (too_much.empty() && (r.image.y > d.max_image_dimension_2d || r.image.z > d.max_image_dimension_2d))
            too_much = "a " + std::to_string(r.image.y) + "x" + std::to_string(r.image.z) +
                       " texture exceeds the device's maxImageDimension2D of " + std::to_string(d.max_image_dimension_2d);
    if (!too_much.empty()) {
        if (requested == TexturePath::bindless)
            throw DeviceLimitError("bindless textures: " + too_much + " (" + d.name + ")");
        return TexturePath::buffers;
    }
    return TexturePath::bindless;
}

} // namespace rs
