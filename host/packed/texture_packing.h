// The scene's textures packed for the GPU without descriptor indexing (shaders/shared/texture_layout.h,
// docs/textures.md): every texture's RGBA8 texels one after another in one array, and one TextureRecord per
// texture reference of a material.
#pragma once

#include <cstdint>
#include <vector>

#include "scene/scene.h"
#include "shared/layout.h"
#include "shared/texture_layout.h"

namespace rs {

struct PackedTextures {
    std::vector<gpu::TextureRecord> records;
    std::vector<std::uint32_t> texels; // RGBA8, R in the low byte
};

// Fills materials[i].textures from scene.materials[i] (the two lists correspond one to one) and returns the
// records those indices name and the texels they point into. A texture used by several references is
// stored once.
PackedTextures pack_textures(const Scene& scene, std::vector<gpu::Material>& materials);

gpu::TextureRecord to_texture_record(const TextureRef& ref, const Texture& texture, std::uint32_t first_texel);

} // namespace rs
