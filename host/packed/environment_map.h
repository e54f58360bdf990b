// The environment map packed for the GPU: the texels of an equirectangular image with the tables that
// sample it by importance, in the layout of shaders/shared/environment_map.h (RS_BINDING_ENVIRONMENT).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include <glm/glm.hpp>

#include "image/image.h"

namespace rs {

struct EnvironmentMap {
    std::uint32_t width = 0; // 0 x 0: no map, the environment is its constant colour
    std::uint32_t height = 0;
    std::vector<glm::vec4> table; // width * height texels (rgb, conditional CDF), then height rows

    bool empty() const { return width == 0 || height == 0; }
};

// Builds the texels and the sampling tables of an equirectangular image (linear radiance). Texels are
// weighted by luminance x sin(theta); an image that is black everywhere gets uniform weights, so that the
// tables stay valid.
EnvironmentMap pack_environment_map(const Image& image);

// Reads an equirectangular .hdr or .exr file and packs it; throws ImageError naming the file.
EnvironmentMap load_environment_map(const std::filesystem::path& path);

// The probability pack_environment_map gives texel (x, y): what the shader's sampling chooses it with.
double environment_texel_probability(const EnvironmentMap& map, std::uint32_t x, std::uint32_t y);

} // namespace rs
