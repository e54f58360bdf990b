#include "scene/material.h"

#include <algorithm>
#include <cmath>

#include "shared/hit_filter.h"
#include "shared/texture_layout.h"

namespace rs {

float phong_exponent(float roughness) { return gpu::phong_exponent_for_roughness(roughness); }

glm::vec4 volume_record(const Material& m)
{
    if (!m.volume)
        return glm::vec4(0.0f);
    // Beer-Lambert: white light becomes attenuation_color after attenuation_distance, so
    // sigma_a = -ln(attenuation_color) / attenuation_distance per channel.
    glm::vec3 sigma(0.0f);
    if (m.attenuation_distance > 0.0f && std::isfinite(m.attenuation_distance))
        for (int c = 0; c < 3; ++c) {
            const float color = std::clamp(m.attenuation_color[c], 0.0f, 1.0f);
            sigma[c] = color > 0.0f ? std::min(-std::log(color) / m.attenuation_distance, max_absorption) : max_absorption;
        }
    return glm::vec4(sigma, m.thickness > 0.0f ? m.thickness : 1.0f);
}

gpu::Material to_gpu_material(const Material& m)
{
    const float ior = std::max(m.ior, 0.0f);
    // The mapping itself is shared with the shaders, which apply it again after texturing.
    const gpu::ClassicTerms c = gpu::classic_terms(m.base_color, m.metallic, m.roughness, m.specular, m.specular_color,
                                                   m.transmission, m.ior);

    gpu::Material g{};
    g.ambient = glm::vec4(c.ka, 0.0f);
    g.diffuse = glm::vec4(c.kd, c.q);
    g.specular = glm::vec4(c.ks, 0.0f);
    g.emission = glm::vec4(glm::max(m.emission, 0.0f), 0.0f);
    g.base_color = glm::vec4(glm::clamp(m.base_color, 0.0f, 1.0f), std::clamp(m.alpha, 0.0f, 1.0f));
    g.pbr = glm::vec4(std::clamp(m.metallic, 0.0f, 1.0f), std::clamp(m.roughness, 0.0f, 1.0f),
                      std::clamp(m.specular, 0.0f, 1.0f), std::clamp(m.transmission, 0.0f, 1.0f));
    g.specular_color = glm::vec4(glm::max(m.specular_color, 0.0f), -1.0f);
    g.reflection = glm::vec4(c.k_refl, c.lobe);
    g.transmission = glm::vec4(c.k_trans, ior);
    g.flags.x = m.double_sided ? gpu::RS_MATERIAL_DOUBLE_SIDED : 0u;
    if (c.fresnel > 0.0f)
        g.flags.x |= gpu::RS_MATERIAL_FRESNEL;
    if (g.pbr.w > 0.0f && !m.volume)
        g.flags.x |= gpu::RS_MATERIAL_THIN_WALLED;
    // Alpha modes and culling act in the traversal (shaders/lib/hit_filter.glsl, docs/textures.md). A
    // transmissive surface is never culled: light leaves a closed glass mesh through its back faces.
    if (m.alpha_mode == Material::AlphaMode::mask)
        g.flags.x |= gpu::RS_MATERIAL_ALPHA_MASK;
    else if (m.alpha_mode == Material::AlphaMode::blend)
        g.flags.x |= gpu::RS_MATERIAL_ALPHA_BLEND;
    g.flags.y = gpu::alpha_cutoff_bits(m.alpha_cutoff);
    if (m.cull_back_faces && !m.double_sided && !(g.pbr.w > 0.0f))
        g.flags.x |= gpu::RS_MATERIAL_CULL_BACK_FACES;

    g.volume = volume_record(m);
    g.clearcoat = glm::vec4(std::clamp(m.clearcoat, 0.0f, 1.0f), std::clamp(m.clearcoat_roughness, 0.0f, 1.0f), 0.0f, 0.0f);
    g.clearcoat_textures = glm::uvec4(gpu::RS_TEXTURE_NONE); // pack_textures sets them

    if (m.classic) {
        const ClassicMaterial& c = *m.classic;
        g.ambient = glm::vec4(glm::max(c.ka, 0.0f), 0.0f);
        g.diffuse = glm::vec4(glm::max(c.kd, 0.0f), std::max(c.q, 0.0f));
        g.specular = glm::vec4(glm::max(c.ks, 0.0f), 0.0f);
        g.reflection = glm::vec4(glm::max(c.k_refl, 0.0f), std::max(c.glossy_exponent, 0.0f));
        g.transmission = glm::vec4(glm::max(c.k_trans, 0.0f), ior);
        g.specular_color.w = c.f0 ? std::clamp(*c.f0, 0.0f, 1.0f) : -1.0f;
        g.flags.x = (g.flags.x & ~gpu::RS_MATERIAL_FRESNEL) | (c.fresnel ? gpu::RS_MATERIAL_FRESNEL : 0u);
    }
    if (m.checker && m.checker->scale > 0.0f)
        g.checker = glm::vec4(glm::max(m.checker->color, 0.0f), m.checker->scale);
    return g;
}

float roughness_for_exponent(float q)
{
    if (!(q > min_phong_exponent))
        return 1.0f;
    return std::clamp(std::pow(2.0f / (q + 2.0f), 0.25f), 0.0f, 1.0f);
}

void pbr_from_classic(const ClassicMaterial& c, Material& m)
{
    auto max_of = [](glm::vec3 v) { return std::max({v.r, v.g, v.b}); };
    m.metallic = 0.0f;
    m.transmission = 0.0f;
    if (max_of(c.k_trans) > 0.0f) {
        m.transmission = 1.0f;
        m.volume = true; // whitted refracts through it: a solid, not a thin wall
        m.base_color = glm::clamp(c.k_trans, 0.0f, 1.0f);
        m.specular = 1.0f;
    } else if (max_of(c.k_refl) > 0.0f && max_of(c.kd) <= 0.0f) {
        m.metallic = 1.0f;
        m.base_color = glm::clamp(c.k_refl, 0.0f, 1.0f);
    } else {
        m.base_color = glm::clamp(c.kd, 0.0f, 1.0f);
        m.specular = max_of(c.ks) > 0.0f || max_of(c.k_refl) > 0.0f ? 1.0f : 0.0f;
    }
    if (c.glossy_exponent > 0.0f)
        m.roughness = roughness_for_exponent(c.glossy_exponent);
    else if (max_of(c.k_refl) > 0.0f || max_of(c.k_trans) > 0.0f)
        m.roughness = 0.0f;
    else
        m.roughness = roughness_for_exponent(c.q);
}

} // namespace rs
