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
//   light both faces). The glTF parameters themselves are copied for the path tracer. base_color's alpha
//   and the alpha mode are not mapped: everything renders opaque.
#pragma once

#include "scene/scene.h"
#include "shared/layout.h"

namespace rs {

inline constexpr float ambient_fraction = 0.05f;
inline constexpr float min_phong_exponent = 1.0f;
inline constexpr float max_phong_exponent = 10000.0f;

// Phong exponent equivalent to glTF roughness r: 2 / alpha^2 - 2 with alpha = r^2, clamped.
float phong_exponent(float roughness);

gpu::Material to_gpu_material(const Material& material);

} // namespace rs
