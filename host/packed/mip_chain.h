// Mip chains for the packed textures (shaders/shared/texture_layout.h, docs/textures.md).
#pragma once

#include <cstdint>
#include <vector>

#include "scene/scene.h"

namespace rs {

// The number of levels of a width x height texture: down to 1 x 1, at most RS_TEXTURE_MAX_LEVELS.
std::uint32_t mip_level_count(std::uint32_t width, std::uint32_t height);

// Every level of `texture` one after another, RGBA8 in one uint each (R in the low byte), level 0 as stored.
// Level k + 1 is a box filter of level k: each texel averages the part of level k that it covers, weighted
// by area (for odd sizes a texel straddles its neighbours), with all four channels averaged as stored. The
// colour textures are stored linear (Texture), so sRGB data is averaged in linear space, as it must be.
std::vector<std::uint32_t> build_mip_chain(const Texture& texture);

} // namespace rs
