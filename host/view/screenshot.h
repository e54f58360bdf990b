// Screenshots of the viewer's accumulation: the mean radiance as a tone-mapped PNG and a linear EXR, named
// after the scene, the integrator and the samples per pixel.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "image/image.h"
#include "image/tonemap.h"

namespace rs {

struct ScreenshotPaths {
    std::filesystem::path png;
    std::filesystem::path exr;
};

// <dir>/<scene stem>-<integrator>-<spp>spp.png and .exr; when either exists already, "-2", "-3", ...
// before the extensions, so that no screenshot overwrites another.
ScreenshotPaths screenshot_paths(const std::filesystem::path& dir, const std::filesystem::path& scene,
                                 const std::string& integrator, std::uint32_t spp);

// Writes both files (each to a temporary name, then renamed; see image_io.h). Throws ImageError.
ScreenshotPaths save_screenshot(const std::filesystem::path& dir, const std::filesystem::path& scene,
                                const std::string& integrator, std::uint32_t spp, const Image& mean,
                                const ToneMapping& mapping);

} // namespace rs
