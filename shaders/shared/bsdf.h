// The BSDF of a glTF 2.0 material, for the path tracer: evaluation, sampling and the density of the
// sampling, shared by the shaders and the CPU tests (goodness of fit, reciprocity, energy conservation), so
// that the tests check the very code the GPU runs.
//
// The model (glTF 2.0 Appendix B; KHR_materials_specular, _ior, _transmission, _volume):
//   f = metallic           * metal
//     + (1 - metallic) (1 - transmission) * opaque dielectric
//     + (1 - metallic) transmission       * transmissive dielectric
//   metal               = F_schlick(F0 = base_color, |v.h|) D G2 / (4 |n.l| |n.v|)               (B.3.5)
//   opaque dielectric   = (1 - specular max(F)) base_color / pi + specular F D G2 / (4 |n.l| |n.v|),
//                         F = F_schlick(F0 = min(((ior - 1) / (ior + 1))^2 specular_color, 1), |v.h|)
//                         (B.3.5's fresnel_mix as KHR_materials_specular generalises it; specular = 0
//                         leaves the Lambertian base alone)
//   transmissive dielectric: the same fresnel_mix with the diffuse base replaced by base_color times the
//                         microfacet BTDF (KHR_materials_transmission), but with the exact unpolarised
//                         Fresnel reflectance F_exact(ior, |v.h|) in place of Schlick's, as a dielectric
//                         interface has it: reflection specular min(F_exact specular_color, 1), transmission
//                         (1 - specular max(that)) base_color. A volume (KHR_materials_volume) refracts
//                         (Walter et al. 2007, eq. 21, whose eta_o^2 factor is the radiance scaling
//                         1 / eta^2 of light entering a denser medium); a thin wall (no volume extension)
//                         lets light through without bending: the reflection lobe mirrored to the far side
//                         (the extension's thin-walled BTDF). The volume's index is the ior inside; the
//                         outside is vacuum.
//   D is GGX and G2 the height-correlated Smith term with alpha = roughness^2 (shared/microfacet.h).
// KHR_materials_clearcoat layers a dielectric coat of IOR 1.5 over all of it, as the extension's
// fresnel_coat mixes them:
//   f_coated = (1 - clearcoat F_c) f + clearcoat F_c D_c G2_c / (4 |n_c.l| |n_c.v|),
//   F_c = F_schlick(F0 = 0.04, |n_c.v|),
// with the coat's own normal n_c (clearcoatNormalTexture, else the interpolated normal) and width
// alpha_c = clearcoatRoughness^2. The coat's Fresnel term depends on the viewing direction alone, so the
// coated BSDF is not reciprocal (a property of the extension's model, not of its sampling). The coat
// conserves energy: the coat lobe without its Fresnel factor returns at most 1, and it takes F_c from
// everything beneath.
// Below alpha = RS_BSDF_SMOOTH_ALPHA the microfacet lobes are taken as perfectly smooth: Dirac deltas in
// the mirror and refracted directions, sampled exactly and never evaluated (pbrt-v4 does the same).
//
// Conventions: vectors are in the local shading frame (normal +z), unit, pointing away from the surface:
// wo towards the viewer (where the light goes), wi towards where the light comes from. eval returns
// f(wo, wi) |cos theta_i|; pdf and sample cover the non-delta lobes with densities per steradian. Both
// sides of a surface have the same BSDF; for a volume, the side wo is on decides the relative index eta.
#ifndef RAYSTACK_SHADERS_SHARED_BSDF_H
#define RAYSTACK_SHADERS_SHARED_BSDF_H

#include "shared/fresnel.h"
#include "shared/lang.h"
#include "shared/layout.h"
#include "shared/microfacet.h"
#include "shared/sampling.h"

#ifdef __cplusplus
namespace rs::gpu {
#endif

RS_CONST(float, RS_BSDF_SMOOTH_ALPHA, 1e-3f);

// The material's parameters as the BSDF uses them.
struct Bsdf {
    vec3 base_color;
    float metallic;
    vec3 layer_f0;       // Schlick F0 of the opaque dielectric's specular layer, specular colour included
    float alpha;         // GGX width, roughness^2
    vec3 specular_color; // KHR_materials_specular colour, scaling the transmissive dielectric's reflection
    float specular;      // KHR_materials_specular factor: the weight of the dielectric specular layer
    float transmission;  // KHR_materials_transmission factor
    float eta;           // volume: the index on the side opposite wo over the index on wo's side; thin: ior
    bool thin;           // transmission does not bend light
    bool is_smooth;      // alpha below RS_BSDF_SMOOTH_ALPHA: the microfacet lobes are deltas
    bool is_lambert;     // no metal, no transmission, no specular layer: exactly base_color / pi
    float clearcoat;     // KHR_materials_clearcoat factor; 0: no coat, the rest below is unused
    float coat_alpha;    // the coat's GGX width, clearcoatRoughness^2
    vec3 coat_normal;    // the coat's normal in the local shading frame: +z unless clearcoatNormalTexture
    bool coat_smooth;    // coat_alpha below RS_BSDF_SMOOTH_ALPHA: the coat is a delta mirror
};

// The coat's F0: ((1.5 - 1) / (1.5 + 1))^2, the extension's fixed index of refraction 1.5.
RS_CONST(float, RS_CLEARCOAT_F0, 0.04f);

// front_face: wo is on the side the geometric normal points to (outside, for a volume).
RS_FN Bsdf make_bsdf(Material m, bool front_face)
{
    Bsdf b;
    b.base_color = clamp(vec3(m.base_color.x, m.base_color.y, m.base_color.z), vec3(0.0f), vec3(1.0f));
    b.metallic = clamp(m.pbr.x, 0.0f, 1.0f);
    float roughness = clamp(m.pbr.y, 0.0f, 1.0f);
    b.alpha = roughness * roughness;
    b.specular = clamp(m.pbr.z, 0.0f, 1.0f);
    b.transmission = clamp(m.pbr.w, 0.0f, 1.0f);
    b.specular_color = max(vec3(m.specular_color.x, m.specular_color.y, m.specular_color.z), vec3(0.0f));
    float ior = max(m.transmission.w, 1.0f);
    float r0 = (ior - 1.0f) / (ior + 1.0f);
    b.layer_f0 = min(r0 * r0 * b.specular_color, vec3(1.0f));
    b.thin = (m.flags.x & RS_MATERIAL_THIN_WALLED) != 0u;
    // An index-matched volume has no interface to bend light at; the thin-walled lobe is its limit.
    if (abs(ior - 1.0f) < 1e-4f)
        b.thin = true;
    b.eta = (b.thin || front_face) ? ior : 1.0f / ior;
    b.is_smooth = b.alpha < RS_BSDF_SMOOTH_ALPHA;
    b.is_lambert = b.metallic == 0.0f && b.transmission == 0.0f && b.specular == 0.0f;
    b.clearcoat = clamp(m.clearcoat.x, 0.0f, 1.0f);
    float coat_roughness = clamp(m.clearcoat.y, 0.0f, 1.0f);
    b.coat_alpha = coat_roughness * coat_roughness;
    b.coat_normal = vec3(0.0f, 0.0f, 1.0f);
    b.coat_smooth = b.coat_alpha < RS_BSDF_SMOOTH_ALPHA;
    return b;
}

RS_FN float bsdf_average(vec3 v) { return (v.x + v.y + v.z) * (1.0f / 3.0f); }
RS_FN float bsdf_max_component(vec3 v) { return max(v.x, max(v.y, v.z)); }

// The transmissive dielectric's reflectance at a microfacet, per channel: specular min(F_exact
// specular_color, 1).
RS_FN vec3 bsdf_interface_reflectance(Bsdf b, float cos_h)
{
    return b.specular * min(fresnel_dielectric(cos_h, b.eta) * b.specular_color, vec3(1.0f));
}

// What the microfacet lobes reflect (R) and transmit (T) at a microfacet with |wo.h| = cos_h, summed over
// the three parts of the material, Fresnel factors included.
struct MicrofacetWeights {
    vec3 reflect;
    vec3 transmit;
    float reflect_probability; // of choosing reflection when sampling: the share of R in R + T
};

RS_FN MicrofacetWeights bsdf_microfacet_weights(Bsdf b, float cos_h)
{
    float opaque = (1.0f - b.metallic) * (1.0f - b.transmission);
    float transmissive = (1.0f - b.metallic) * b.transmission;
    vec3 interface_r = bsdf_interface_reflectance(b, cos_h);
    MicrofacetWeights w;
    w.reflect = b.metallic * fresnel_schlick(b.base_color, cos_h) +
                opaque * b.specular * fresnel_schlick(b.layer_f0, cos_h) + transmissive * interface_r;
    w.transmit = transmissive * (1.0f - bsdf_max_component(interface_r)) * b.base_color;
    float r = bsdf_average(w.reflect);
    float t = bsdf_average(w.transmit);
    w.reflect_probability = r + t > 0.0f ? r / (r + t) : 1.0f;
    return w;
}

// The opaque dielectric's Lambertian term f_d (without the cosine), with the energy its specular layer
// takes: (1 - specular max(F_schlick(layer_f0, |wo.h|))) base_color / pi.
RS_FN vec3 bsdf_diffuse(Bsdf b, float cos_h)
{
    float opaque = (1.0f - b.metallic) * (1.0f - b.transmission);
    float layer = b.specular * bsdf_max_component(fresnel_schlick(b.layer_f0, cos_h));
    return opaque * (1.0f - layer) * b.base_color * RS_INV_PI;
}

// The probability of sampling the diffuse lobe rather than the microfacet lobes, from estimates of what
// each returns towards wo (the Fresnel terms at the macro normal). Every lobe that can be non-zero gets a
// non-zero share, so that BSDF sampling covers the whole BSDF.
RS_FN float bsdf_diffuse_probability(Bsdf b, float cos_o)
{
    float opaque = (1.0f - b.metallic) * (1.0f - b.transmission);
    float transmissive = (1.0f - b.metallic) * b.transmission;
    float layer = b.specular * bsdf_max_component(fresnel_schlick(b.layer_f0, cos_o));
    float diffuse = opaque * (1.0f - layer) * bsdf_average(b.base_color);
    float interface_r = bsdf_max_component(bsdf_interface_reflectance(b, cos_o));
    float microfacet = b.metallic * bsdf_average(fresnel_schlick(b.base_color, cos_o)) + opaque * layer +
                       transmissive * (interface_r + (1.0f - interface_r) * bsdf_average(b.base_color));
    microfacet = max(microfacet, 1e-3f * (b.metallic + opaque * b.specular + transmissive));
    return diffuse + microfacet > 0.0f ? diffuse / (diffuse + microfacet) : 0.0f;
}

// Whether the material reflects and transmits nothing at all (an emitter's black base, say).
RS_FN bool bsdf_is_black(Bsdf b)
{
    return b.metallic == 0.0f && b.specular == 0.0f && bsdf_max_component(b.base_color) == 0.0f && b.clearcoat == 0.0f;
}

// Whether any lobe is not a delta, i.e. whether light sampling can reach the BSDF at all.
RS_FN bool bsdf_has_non_delta(Bsdf b)
{
    return !b.is_smooth || (1.0f - b.metallic) * (1.0f - b.transmission) * bsdf_max_component(b.base_color) > 0.0f ||
           (b.clearcoat > 0.0f && !b.coat_smooth);
}

// Puts wo on the +z side; the BSDF is the same from both sides except for a volume's relative index.
RS_FN void bsdf_orient(RS_INOUT(Bsdf) b, RS_INOUT(vec3) wo, RS_INOUT(vec3) wi)
{
    if (wo.z < 0.0f) {
        wo = -wo;
        wi = -wi;
        if (!b.thin)
            b.eta = 1.0f / b.eta;
    }
}

// The microfacet normal of a transmission from wo to wi (wi.z < 0): for a thin wall the half vector of wo
// and wi mirrored to the upper side; for a volume the generalised half vector wo + eta wi (Walter et al.
// 2007, eq. 16), on the upper side. False where no microfacet can produce the pair.
RS_FN bool bsdf_transmission_normal(Bsdf b, vec3 wo, vec3 wi, RS_OUT(vec3) h)
{
    h = vec3(0.0f, 0.0f, 1.0f);
    vec3 v = b.thin ? wo + vec3(wi.x, wi.y, -wi.z) : wo + b.eta * wi;
    float len = length(v);
    if (!(len > 0.0f))
        return false;
    h = v / len;
    if (h.z < 0.0f)
        h = -h;
    if (b.thin)
        return true;
    return dot(wo, h) > 0.0f && dot(wi, h) < 0.0f;
}

// The base material without its coat: f(wo, wi) |cos theta_i| over the non-delta lobes, per RGB channel,
// and in pdf the density per steradian with which bsdf_base_sample draws wi (the same terms, computed once
// for both).
RS_FN vec3 bsdf_base_eval_pdf(Bsdf b, vec3 wo, vec3 wi, RS_OUT(float) pdf)
{
    pdf = 0.0f;
    bsdf_orient(b, wo, wi);
    if (wo.z <= 0.0f || wi.z == 0.0f)
        return vec3(0.0f);
    if (b.is_lambert) {
        if (wi.z < 0.0f)
            return vec3(0.0f);
        pdf = cosine_hemisphere_pdf(wi.z);
        return b.base_color * (RS_INV_PI * wi.z);
    }
    float p_diffuse = bsdf_diffuse_probability(b, wo.z);
    if (wi.z > 0.0f) {
        vec3 h = normalize(wo + wi);
        float cos_h = dot(wo, h);
        vec3 f = bsdf_diffuse(b, cos_h) * wi.z;
        pdf = p_diffuse * cosine_hemisphere_pdf(wi.z);
        if (!b.is_smooth) {
            MicrofacetWeights w = bsdf_microfacet_weights(b, cos_h);
            float d = ggx_d(b.alpha, h);
            f += w.reflect * (d * ggx_g2(b.alpha, wo, wi) / (4.0f * wo.z));
            // The visible-normal density G1(wo) (wo.h) D / wo.z, times |d h / d wi| = 1 / (4 wo.h).
            pdf += (1.0f - p_diffuse) * w.reflect_probability * ggx_g1(b.alpha, wo) * d / (4.0f * wo.z);
        }
        return f;
    }
    if (b.is_smooth || b.transmission == 0.0f || b.metallic == 1.0f)
        return vec3(0.0f);
    vec3 h;
    if (!bsdf_transmission_normal(b, wo, wi, h))
        return vec3(0.0f);
    float cos_h = dot(wo, h);
    MicrofacetWeights w = bsdf_microfacet_weights(b, cos_h);
    float d = ggx_d(b.alpha, h);
    float p_h = (1.0f - p_diffuse) * (1.0f - w.reflect_probability) * ggx_visible_normal_pdf(b.alpha, wo, h);
    if (b.thin) {
        vec3 wm = vec3(wi.x, wi.y, -wi.z);
        pdf = p_h / (4.0f * cos_h);
        return w.transmit * (d * ggx_g2(b.alpha, wo, wm) / (4.0f * wo.z));
    }
    // Walter et al. 2007, eq. 21 (times |cos theta_i|), and |d h / d wi| for refraction, eq. 17.
    float denom = cos_h + b.eta * dot(wi, h);
    pdf = p_h * b.eta * b.eta * abs(dot(wi, h)) / (denom * denom);
    return w.transmit * (d * ggx_g2(b.alpha, wo, wi) * abs(dot(wi, h)) * cos_h / (wo.z * denom * denom));
}

struct BsdfSample {
    vec3 wi;      // local frame
    float pdf;    // bsdf_pdf(wo, wi); 0 for a delta lobe
    vec3 weight;  // f |cos theta_i| / pdf, or for a delta lobe its reflectance over its probability
    float eta;    // relative index crossed (refraction into a volume), else 1
    bool delta;
};

// Draws wi from u (three uniform numbers in [0, 1)) for the base material without its coat: a lobe, then
// a direction from it. False when the path ends here (absorbed, or the sampled direction falls below the
// surface).
RS_FN bool bsdf_base_sample(Bsdf b, vec3 wo_world_side, vec3 u, RS_OUT(BsdfSample) s)
{
    s.wi = vec3(0.0f);
    s.pdf = 0.0f;
    s.weight = vec3(0.0f);
    s.eta = 1.0f;
    s.delta = false;
    vec3 wo = wo_world_side;
    float side = 1.0f;
    if (wo.z < 0.0f) {
        side = -1.0f;
        wo = -wo;
        if (!b.thin)
            b.eta = 1.0f / b.eta;
    }
    if (wo.z <= 0.0f)
        return false;
    float p_diffuse = b.is_lambert ? 1.0f : bsdf_diffuse_probability(b, wo.z);
    vec3 wi;
    // is_lambert makes p_diffuse 1; testing it too lets a compiler drop the other lobes when it is constant.
    if (b.is_lambert || u.x < p_diffuse) {
        wi = sample_cosine_hemisphere(vec2(u.y, u.z));
        if (wi.z <= 0.0f)
            return false;
    } else {
        float u_lobe = (u.x - p_diffuse) / (1.0f - p_diffuse);
        vec3 h = b.is_smooth ? vec3(0.0f, 0.0f, 1.0f) : ggx_sample_visible_normal(b.alpha, wo, vec2(u.y, u.z));
        float cos_h = dot(wo, h);
        if (cos_h <= 0.0f)
            return false;
        MicrofacetWeights w = bsdf_microfacet_weights(b, cos_h);
        float p_lobe = 1.0f - p_diffuse;
        if (u_lobe < w.reflect_probability) {
            wi = reflect_about(wo, h);
            if (wi.z <= 0.0f)
                return false;
            if (b.is_smooth) {
                s.weight = w.reflect / (p_lobe * w.reflect_probability);
                s.delta = true;
            }
        } else {
            if (b.thin) {
                vec3 r = reflect_about(wo, h);
                wi = vec3(r.x, r.y, -r.z);
                if (wi.z >= 0.0f)
                    return false;
            } else {
                if (!refract_through(wo, h, b.eta, wi) || wi.z >= 0.0f)
                    return false;
                s.eta = b.eta;
            }
            if (b.is_smooth) {
                float scale = b.thin ? 1.0f : 1.0f / (b.eta * b.eta);
                s.weight = w.transmit * (scale / (p_lobe * (1.0f - w.reflect_probability)));
                s.delta = true;
            }
        }
    }
    if (!s.delta) {
        vec3 f = bsdf_base_eval_pdf(b, wo, wi, s.pdf);
        if (!(s.pdf > 0.0f))
            return false;
        s.weight = f / s.pdf;
    }
    s.wi = wi * side;
    return true;
}

// The coat's normal on wo's side of the surface (both sides of a surface scatter alike).
RS_FN vec3 bsdf_coat_normal(Bsdf b, vec3 wo) { return wo.z < 0.0f ? -b.coat_normal : b.coat_normal; }

// The weight fresnel_coat gives the coat, clearcoat F_schlick(0.04, n_c.wo), for n_c on wo's side; 0 where
// wo lies below the coat (a normal map can tilt it so), which leaves the base alone there.
RS_FN float bsdf_coat_weight(Bsdf b, vec3 n, vec3 wo)
{
    float c = dot(n, wo);
    if (!(c > 0.0f))
        return 0.0f;
    return b.clearcoat * fresnel_schlick(vec3(RS_CLEARCOAT_F0), c).x;
}

// The probability of sampling the coat rather than the base: the coat's weight against an estimate of
// what the base returns (its mean base colour, at least the 4% a dielectric layer reflects), so that a
// dark base under a coat is not sampled in vain. Below 1 wherever the base has any weight.
RS_FN float bsdf_coat_probability(Bsdf b, float coat_weight)
{
    float base = (1.0f - coat_weight) * max(bsdf_average(b.base_color), RS_CLEARCOAT_F0);
    return coat_weight + base > 0.0f ? coat_weight / (coat_weight + base) : 0.0f;
}

// The coat lobe without its Fresnel factor, D G2 / (4 |n_c.wo| |n_c.wi|) |n_c.wi| (glTF 2.0 Appendix B's
// specular BRDF with F = 1, as the extension's clearcoat_brdf), for the coat normal n on wo's side, and
// in pdf the density of its visible-normal sampling. 0 for a smooth coat, which is a delta.
RS_FN float bsdf_coat_eval_pdf(Bsdf b, vec3 n, vec3 wo, vec3 wi, RS_OUT(float) pdf)
{
    pdf = 0.0f;
    if (b.coat_smooth)
        return 0.0f;
    ShadingFrame f = make_frame(n);
    vec3 o = to_local(f, wo);
    vec3 i = to_local(f, wi);
    if (o.z <= 0.0f || i.z <= 0.0f)
        return 0.0f;
    vec3 h = normalize(o + i);
    float d = ggx_d(b.coat_alpha, h);
    pdf = ggx_g1(b.coat_alpha, o) * d / (4.0f * o.z);
    return d * ggx_g2(b.coat_alpha, o, i) / (4.0f * o.z);
}

// f(wo, wi) |cos theta_i| over the non-delta lobes, coat included, per RGB channel, and in pdf the density
// per steradian with which bsdf_sample draws wi: the mixture of the coat's and the base's densities by
// the probabilities bsdf_sample chooses them with, so that MIS weights and sample weights agree.
RS_FN vec3 bsdf_eval_pdf(Bsdf b, vec3 wo, vec3 wi, RS_OUT(float) pdf)
{
    float base_pdf;
    vec3 f = bsdf_base_eval_pdf(b, wo, wi, base_pdf);
    pdf = base_pdf;
    if (b.clearcoat == 0.0f)
        return f;
    vec3 n = bsdf_coat_normal(b, wo);
    float weight = bsdf_coat_weight(b, n, wo);
    float p_coat = bsdf_coat_probability(b, weight);
    float coat_pdf;
    float coat = bsdf_coat_eval_pdf(b, n, wo, wi, coat_pdf);
    pdf = p_coat * coat_pdf + (1.0f - p_coat) * base_pdf;
    return (1.0f - weight) * f + vec3(weight * coat);
}

RS_FN vec3 bsdf_eval(Bsdf b, vec3 wo, vec3 wi)
{
    float pdf;
    return bsdf_eval_pdf(b, wo, wi, pdf);
}

RS_FN float bsdf_pdf(Bsdf b, vec3 wo, vec3 wi)
{
    float pdf;
    bsdf_eval_pdf(b, wo, wi, pdf);
    return pdf;
}

// Draws wi from u (three uniform numbers in [0, 1)): the coat or the base (by bsdf_coat_probability, u.x
// rescaled for the base's own choice), then a direction from it. Non-delta samples are weighted by the
// whole BSDF over the whole mixture density (one-sample MIS over the lobes); a delta lobe by its
// reflectance over the probability of choosing it. False when the path ends here.
RS_FN bool bsdf_sample(Bsdf b, vec3 wo, vec3 u, RS_OUT(BsdfSample) s)
{
    if (b.clearcoat == 0.0f)
        return bsdf_base_sample(b, wo, u, s);
    vec3 n = bsdf_coat_normal(b, wo);
    float weight = bsdf_coat_weight(b, n, wo);
    float p_coat = bsdf_coat_probability(b, weight);
    vec3 wi;
    if (u.x < p_coat) {
        s.eta = 1.0f;
        s.pdf = 0.0f;
        if (b.coat_smooth) {
            s.wi = reflect_about(wo, n);
            s.weight = vec3(weight / p_coat);
            s.delta = true;
            return s.wi.z * wo.z > 0.0f;
        }
        ShadingFrame f = make_frame(n);
        vec3 o = to_local(f, wo);
        vec3 h = ggx_sample_visible_normal(b.coat_alpha, o, vec2(u.y, u.z));
        vec3 i = reflect_about(o, h);
        if (i.z <= 0.0f)
            return false;
        wi = to_world(f, i);
    } else {
        vec3 u_base = vec3(min((u.x - p_coat) / (1.0f - p_coat), 0.99999994f), u.y, u.z);
        if (!bsdf_base_sample(b, wo, u_base, s))
            return false;
        if (s.delta) {
            s.weight *= (1.0f - weight) / (1.0f - p_coat);
            return true;
        }
        wi = s.wi;
    }
    s.delta = false;
    s.wi = wi;
    vec3 f = bsdf_eval_pdf(b, wo, wi, s.pdf);
    if (!(s.pdf > 0.0f))
        return false;
    s.weight = f / s.pdf;
    return true;
}

#ifdef __cplusplus
} // namespace rs::gpu
#endif
#endif
