// The one place where glTF's physically based material (rs::Material, glTF 2.0 section 3.9 and Appendix B,
// plus KHR_materials_specular / _ior / _transmission) becomes the Appel/Phong terms of gpu::Material.
//
// What the GPU terms mean
//   kd  diffuse albedo: the fraction of incident energy the Lambertian lobe reflects (BRDF kd / pi).
//   ks  specular albedo at normal incidence: the fraction the glossy lobe reflects. A shader that wants the
//       lobe to keep this meaning evaluates the normalised Phong lobe ks (q + 2) / (2 pi) (r.v)^q (whose
//       integral over the hemisphere is ks at normal incidence) rather than the bare ks (r.v)^q.
//   q   Phong exponent.
//   ka  reflectance for ambient light, see below.
//
// The mapping
//   glTF's BRDF is mix(dielectric, metal, metallic) (Appendix B.1). The metal is a specular lobe with
//   F0 = base_color (B.2.1). The dielectric is a Fresnel-weighted mix of a specular lobe over a diffuse
//   base (B.2.2); KHR_materials_specular scales that specular layer by `specular` and its F0 by
//   `specular_color` and leaves the metal alone; KHR_materials_ior sets F0 = ((ior - 1) / (ior + 1))^2
//   (0.04 at the default 1.5); KHR_materials_transmission turns the fraction `transmission` of the
//   diffuse base into refraction, which Phong shading cannot show, so that part is dropped.
//   Taking every Fresnel term at normal incidence gives
//     F0d = min(F0(ior) * specular_color, 1)
//     ks  = mix(specular * F0d, base_color, metallic)
//     kd  = base_color * (1 - metallic) * (1 - transmission) * (1 - specular * max_component(F0d))
//   The last factor is the energy the dielectric's specular layer takes from the base (Appendix B's
//   fresnel_mix); it makes kd exactly base_color for the specular-free diffuse materials of the reference
//   scenes (specular = 0) and 0.96 base_color for a dielectric with the default specular layer and ior.
//   No extra factor brightens a dielectric's highlight: 4% is what glass and plastic reflect. With the
//   normalised lobe above the highlight's peak is F0 (q + 2) / 2 times a white diffuse surface's
//   radiance, e.g. 0.64 for roughness 0.5 (q = 30), which is as visible as it physically is.
//
//   q: glTF's microfacet lobe has width alpha = roughness^2 (Appendix B.2.3). Phong and Beckmann lobes
//   match for q = 2 / alpha^2 - 2 (Walter et al. 2007, "Microfacet models for refraction through rough
//   surfaces", on the Phong distribution),
//   and GGX and Beckmann agree near the peak for small alpha, where the highlight shape matters. The
//   result is clamped to [1, 10000]: below 1 the lobe would not fall off at all (roughness 1 gives 0),
//   above 10000 (roughness below 0.12) a point light's highlight is smaller than a pixel anyway.
//
//   ka = ambient_fraction * (kd + ks): under a uniform ambient radiance a surface reflects its total
//   albedo, kd + ks, and ambient_fraction (5%) makes FrameParams::ambient = 1 a dim fill light that keeps
//   regions no light reaches from being pure black without flattening the lit ones. Brighter or darker
//   ambient light is FrameParams::ambient's job, not the material's.
//
//   Emission is emitted radiance (emissiveFactor x KHR_materials_emissive_strength); the
//   RS_MATERIAL_DOUBLE_SIDED flag says whether the back face emits too (3.9.5: double-sided materials
//   light both faces). The glTF parameters themselves are copied for the path tracer. The alpha mode,
//   alphaCutoff and doubleSided's back-face culling become RS_MATERIAL_* flags that the traversal reads
//   (shaders/lib/hit_filter.glsl, docs/textures.md).
//
// Reflection and transmission for whitted (k_refl, k_trans, the glossy lobe, Fresnel mode)
//   A metal (metallic > 0) reflects its ks as a constant k_refl: glTF's metal Fresnel has F0 = base_color,
//   nearly constant over angle. A dielectric (metallic 0) uses Fresnel mode, whose reflected weight is
//   F(theta) k_refl and transmitted weight (1 - F(theta)) k_trans, with Schlick's F and F0 from the ior:
//   k_refl = specular x specular_color (the tint of its specular layer, 0 without one) and
//   k_trans = transmission x base_color (KHR_materials_transmission; the glass is solid, with the ior
//   inside: whitted ignores KHR_materials_volume's thin-walled case). The path tracer does not: a
//   transmissive material without a volume (Material::volume) gets RS_MATERIAL_THIN_WALLED, and its
//   transmission passes without bending (shaders/shared/bsdf.h).
//   The reflection is a Phong lobe of exponent phong_exponent(roughness) around the mirror direction,
//   the same lobe as the highlight, so its integral is k_refl; at the exponent's upper clamp
//   (roughness below about 0.12) it is a perfect mirror (lobe exponent 0). Below min_glossy_exponent
//   (roughness above about 0.75) the lobe is so wide that its reflection is a uniform blur, which the
//   highlight and kd already stand for: k_refl is 0 there, and such surfaces cost no reflection rays.
//
// Native materials (ClassicMaterial) give ka, kd, ks, q, k_refl, k_trans, the lobe, the mode and F0
// directly; they go to the record unchanged. pbr_from_classic() gives such a material the PBR parameters
// the path tracer reads when the file does not state them.
//
// A checker (Checker) alternates kd and base_color with its colour c; in c's cells ka becomes
// c x luminance(ka) / luminance(kd), so that both kinds of cell keep their ratio of ambient to diffuse.
#pragma once

#include "scene/scene.h"
#include "shared/classic_terms.h"
#include "shared/layout.h"

namespace rs {

// The mapping below is written once, in shaders/shared/classic_terms.h, which the shaders share.
inline constexpr float ambient_fraction = gpu::RS_AMBIENT_FRACTION;
inline constexpr float min_phong_exponent = gpu::RS_MIN_PHONG_EXPONENT;
inline constexpr float max_phong_exponent = gpu::RS_MAX_PHONG_EXPONENT;
inline constexpr float min_glossy_exponent = gpu::RS_MIN_GLOSSY_EXPONENT;

// Phong exponent equivalent to glTF roughness r: 2 / alpha^2 - 2 with alpha = r^2, clamped.
float phong_exponent(float roughness);

gpu::Material to_gpu_material(const Material& material);

// KHR_materials_volume as gpu::Material::volume: the absorption coefficient sigma_a per channel (m^-1, at
// most max_absorption) and the thickness (1 for a volume without one, 0 for no volume).
inline constexpr float max_absorption = 1e30f;
glm::vec4 volume_record(const Material& material);

// glTF roughness whose phong_exponent() is q (the inverse below the clamp).
float roughness_for_exponent(float q);

// PBR parameters that show a classic material in the path tracer about as whitted shows it:
//   glass (k_trans > 0):            transmission 1, base_color = k_trans, metallic 0, specular 1
//   mirror (k_refl > 0, kd = 0):    metallic 1, base_color = k_refl
//   otherwise:                      metallic 0, base_color = kd, specular 1 if ks or k_refl > 0 else 0
// roughness from the glossy lobe (0 for a perfect mirror or glass), else from q; ior is left as it is.
void pbr_from_classic(const ClassicMaterial& classic, Material& material);

} // namespace rs
