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
    return g;
}

} // namespace rs
