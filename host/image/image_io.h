// Reading and writing images. Output goes to a temporary file beside the target that is renamed over it
// only when complete, so a failed write never leaves a truncated image or destroys an existing one.
#pragma once

#include <filesystem>
#include <stdexcept>

#include "image/image.h"
#include "image/tonemap.h"

namespace rs {

struct ImageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

enum class ImageFormat { png, exr };

// The format a path's extension names (.png, .exr; any case), or an ImageError naming the path.
ImageFormat image_format_for(const std::filesystem::path& path);

// PNG: tone-mapped 8-bit sRGB. EXR: linear 32-bit float RGB.
void write_image(const std::filesystem::path& path, const Image& image, const ToneMapping& mapping = {});

// EXR and Radiance .hdr as stored (linear); PNG decoded from sRGB to linear. Throws ImageError.
Image read_image(const std::filesystem::path& path);

} // namespace rs
