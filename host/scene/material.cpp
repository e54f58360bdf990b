#include "scene/material.h"

#include <algorithm>
#include <cmath>

namespace rs {

float phong_exponent(float roughness)
{
    float r = std::clamp(roughness, 0.0f, 1.0f);
    float alpha2 = r * r * r * r;
    // Compared before dividing so that roughness 0 (a mirror) reaches the upper clamp without an infinity.
    if (alpha2 <= 2.0f / (max_phong_exponent + 2.0f))
        return max_phong_exponent;
    return std::clamp(2.0f / alpha2 - 2.0f, min_phong_exponent, max_phong_exponent);
}

gpu::Material to_gpu_material(const Material& m)
{
    const glm::vec3 base = glm::clamp(m.base_color, 0.0f, 1.0f);
    const float metallic = std::clamp(m.metallic, 0.0f, 1.0f);
    const float transmission = std::clamp(m.transmission, 0.0f, 1.0f);
    const float specular = std::clamp(m.specular, 0.0f, 1.0f);
    const float ior = std::max(m.ior, 0.0f);

    const float f0 = ((ior - 1.0f) / (ior + 1.0f)) * ((ior - 1.0f) / (ior + 1.0f));
    const glm::vec3 f0_dielectric = glm::min(f0 * glm::max(m.specular_color, 0.0f), glm::vec3(1.0f));
    const float layer = specular * std::max({f0_dielectric.r, f0_dielectric.g, f0_dielectric.b});

    const glm::vec3 ks = glm::mix(specular * f0_dielectric, base, metallic);
    const glm::vec3 kd = base * (1.0f - metallic) * (1.0f - transmission) * (1.0f - layer);
    const glm::vec3 ka = ambient_fraction * glm::min(kd + ks, glm::vec3(1.0f));

    gpu::Material g{};
    g.ambient = glm::vec4(ka, 0.0f);
    g.diffuse = glm::vec4(kd, phong_exponent(m.roughness));
    g.specular = glm::vec4(ks, 0.0f);
    g.emission = glm::vec4(glm::max(m.emission, 0.0f), 0.0f);
    g.base_color = glm::vec4(base, std::clamp(m.alpha, 0.0f, 1.0f));
    g.pbr = glm::vec4(metallic, std::clamp(m.roughness, 0.0f, 1.0f), specular, transmission);
    g.specular_color = glm::vec4(glm::max(m.specular_color, 0.0f), -1.0f);
    g.transmission.w = ior;
    g.flags.x = m.double_sided ? gpu::RS_MATERIAL_DOUBLE_SIDED : 0u;
    if (transmission > 0.0f && !m.volume)
        g.flags.x |= gpu::RS_MATERIAL_THIN_WALLED;

    const float q = phong_exponent(m.roughness);
    const float lobe = q >= max_phong_exponent ? 0.0f : q;
    const float reflects = q >= min_glossy_exponent ? 1.0f : 0.0f;
    if (metallic > 0.0f) {
        g.reflection = glm::vec4(reflects * ks, lobe);
    } else {
        g.reflection = glm::vec4(reflects * specular * glm::max(m.specular_color, 0.0f), lobe);
        g.transmission = glm::vec4(transmission * base, ior);
        g.flags.x |= gpu::RS_MATERIAL_FRESNEL;
    }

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
