// The classic (Phong / Whitted) terms of a glTF metallic-roughness material: the one definition of the
// mapping, compiled by the host (host/scene/material.cpp, for every material) and by the shaders
// (lib/textures.glsl, again after textures changed the parameters). host/scene/material.h explains and
// justifies it; tests/gpu/test_classic_terms_gpu.cpp checks that both sides give the same numbers.
#ifndef RAYSTACK_SHADERS_SHARED_CLASSIC_TERMS_H
#define RAYSTACK_SHADERS_SHARED_CLASSIC_TERMS_H

#include "shared/lang.h"

#ifdef __cplusplus
namespace rs::gpu {
#endif

RS_CONST(float, RS_AMBIENT_FRACTION, 0.05f);     // ka = this x (kd + ks)
RS_CONST(float, RS_MIN_PHONG_EXPONENT, 1.0f);
RS_CONST(float, RS_MAX_PHONG_EXPONENT, 10000.0f); // at or above: a perfect mirror for whitted's reflection
RS_CONST(float, RS_MIN_GLOSSY_EXPONENT, 4.0f);   // below: no reflection rays (a uniform blur kd stands for)

// What glTF's parameters become; Material (layout.h) stores them as ambient.rgb, diffuse (kd, q),
// specular.rgb, reflection (k_refl, lobe), transmission.rgb and RS_MATERIAL_FRESNEL.
struct ClassicTerms {
    vec3 ka;
    float q;      // Phong exponent
    vec3 kd;
    float lobe;   // glossy reflection exponent, 0 = perfect mirror
    vec3 ks;
    float fresnel; // 1: whitted mixes reflection and transmission by Schlick's F (a dielectric); 0: constants
    vec3 k_refl;
    vec3 k_trans;
};

// Phong exponent equivalent to glTF roughness r: 2 / alpha^2 - 2 with alpha = r^2 (Walter et al. 2007),
// clamped to [RS_MIN_PHONG_EXPONENT, RS_MAX_PHONG_EXPONENT].
RS_FN float phong_exponent_for_roughness(float roughness)
{
    float r = clamp(roughness, 0.0f, 1.0f);
    float alpha2 = r * r * r * r;
    // Compared before dividing so that roughness 0 (a mirror) reaches the upper clamp without an infinity.
    if (alpha2 <= 2.0f / (RS_MAX_PHONG_EXPONENT + 2.0f))
        return RS_MAX_PHONG_EXPONENT;
    return clamp(2.0f / alpha2 - 2.0f, RS_MIN_PHONG_EXPONENT, RS_MAX_PHONG_EXPONENT);
}

// base_color linear RGB; specular, specular_color: KHR_materials_specular; transmission:
// KHR_materials_transmission; ior: KHR_materials_ior. Out-of-range parameters are clamped.
RS_FN ClassicTerms classic_terms(vec3 base_color, float metallic, float roughness, float specular, vec3 specular_color,
                                 float transmission, float ior)
{
    vec3 base = clamp(base_color, 0.0f, 1.0f);
    float m = clamp(metallic, 0.0f, 1.0f);
    float s = clamp(specular, 0.0f, 1.0f);
    float tr = clamp(transmission, 0.0f, 1.0f);
    float n = max(ior, 0.0f);
    vec3 tint = max(specular_color, vec3(0.0f));
    float f0 = ((n - 1.0f) / (n + 1.0f)) * ((n - 1.0f) / (n + 1.0f));
    vec3 f0d = min(f0 * tint, vec3(1.0f));
    float layer = s * max(f0d.x, max(f0d.y, f0d.z));

    ClassicTerms c;
    c.ks = mix(s * f0d, base, m);
    c.kd = base * (1.0f - m) * (1.0f - tr) * (1.0f - layer);
    c.ka = RS_AMBIENT_FRACTION * min(c.kd + c.ks, vec3(1.0f));
    c.q = phong_exponent_for_roughness(roughness);
    c.lobe = c.q >= RS_MAX_PHONG_EXPONENT ? 0.0f : c.q;
    float reflects = c.q >= RS_MIN_GLOSSY_EXPONENT ? 1.0f : 0.0f;
    if (m > 0.0f) {
        c.k_refl = reflects * c.ks;
        c.k_trans = vec3(0.0f);
        c.fresnel = 0.0f;
    } else {
        c.k_refl = reflects * s * tint;
        c.k_trans = tr * base;
        c.fresnel = 1.0f;
    }
    return c;
}

#ifdef __cplusplus
} // namespace rs::gpu
#endif
#endif
