// The sampler and texture coordinate set of a test's texture on the head-on quad of support/quad_render_check.h
// (uv spans [0, 2] there), and the samplings the texture GPU tests share. Header-only so that every test
// binary can use it.
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

#include "scene/gltf_textures.h"
#include "scene/scene.h"

namespace rs::test {

struct TextureSampling {
    Texture::Wrap wrap_s = Texture::Wrap::repeat;
    Texture::Wrap wrap_t = Texture::Wrap::repeat;
    bool nearest = false;
    std::uint32_t texcoord = 0;
    glm::mat3 transform = texture_transform(glm::vec2(0.25f, -0.1f), 0.3f, glm::vec2(1.0f, 1.5f));
};

// s with wrap modes wrap_s and wrap_t.
inline TextureSampling with_wrap_modes(TextureSampling s, Texture::Wrap wrap_s, Texture::Wrap wrap_t)
{
    s.wrap_s = wrap_s;
    s.wrap_t = wrap_t;
    return s;
}

// KHR_texture_transform taking the quad's uv [0, 2] to s in [-0.6, 1.4], t in [-0.5, 2.5]: outside [0, 1] on
// both sides of both axes, so every wrap mode decides texels.
inline glm::mat3 transform_past_every_edge() { return texture_transform(glm::vec2(-0.6f, -0.5f), 0.0f, glm::vec2(1.0f, 1.5f)); }

// CLAMP_TO_EDGE along s, MIRRORED_REPEAT along t, NEAREST, read through TEXCOORD_1, past every edge.
inline TextureSampling clamp_mirror_nearest_texcoord_one()
{
    TextureSampling s;
    s.nearest = true;
    s.texcoord = 1;
    s.transform = transform_past_every_edge();
    return with_wrap_modes(s, Texture::Wrap::clamp, Texture::Wrap::mirror);
}

} // namespace rs::test
