// The hit filter (alpha modes, back-face culling: shaders/shared/hit_filter.h) on the host: which primitives
// need it, and the CPU traversal's version of shaders/lib/hit_filter.glsl, so that the CPU references trace
// the same surfaces as the shaders.
#pragma once

#include <vector>

#include "bvh/bvh_traversal.h"
#include "packed/texture_packing.h"
#include "shared/layout.h"

namespace rs {

// Sets RS_TRIANGLE_HIT_FILTERED on every primitive whose material has RS_MATERIAL_ALPHA_MASK or _BLEND and
// RS_TRIANGLE_CULL_BACK_FACES on every triangle whose material has RS_MATERIAL_CULL_BACK_FACES, and clears
// them on the others, so that the rest cost the traversal one bit test.
void flag_hit_filtered(std::vector<gpu::Triangle>& triangles, const std::vector<gpu::Material>& materials);

// What lib/hit_filter.glsl's hit_exists decides (the alpha modes; the traversal culls back faces itself),
// for the CPU traversal (SceneBvh::filter). The arrays must outlive the returned function.
HitFilter make_hit_filter(const std::vector<gpu::Triangle>& triangles, const std::vector<gpu::Material>& materials,
                          const std::vector<gpu::TriangleTexcoords>& texcoords, const PackedTextures& textures);

// Record `index` at level 0 with its magFilter and wrap modes, at interpolated texture coordinates (xy:
// TEXCOORD_0, zw: TEXCOORD_1), as lib/texture_sampling.glsl's sample_texture.
glm::vec4 sample_texture_level0(const PackedTextures& textures, std::uint32_t index, glm::vec4 texcoords);

} // namespace rs
