// Which way the shaders read textures (docs/textures.md): from storage buffers with filtering written in the
// shader (every device), or as bindless sampled images with the hardware's filtering (devices with
// descriptor indexing).
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "gpu/vulkan_context.h"
#include "packed/texture_packing.h"

namespace rs {

enum class TexturePath {
    automatic, // bindless where the device has descriptor indexing and the scene fits its limits, else buffers
    buffers,   // one texel storage buffer, software bilinear / trilinear (lib/texture_sampling.glsl)
    bindless,  // an array of combined image samplers indexed with nonuniformEXT (render/bindless_textures.h)
};

// "auto", "buffers", "bindless"; std::nullopt otherwise.
std::optional<TexturePath> parse_texture_path(std::string_view text);
const char* texture_path_name(TexturePath path);

// The path a scene's textures take on this context's device: never `automatic`. `automatic` picks bindless
// where the device has it (VulkanContext::bindless_textures_enabled), the scene has textures, and they fit
// the device's sampled-image and image-size limits; else buffers. `bindless` where that is impossible throws
// GpuError (no descriptor indexing) or DeviceLimitError (render/renderer.h: too many or too large images).
TexturePath resolve_texture_path(TexturePath requested, const VulkanContext& context, const PackedTextures& textures);

} // namespace rs
