// The Trowbridge-Reitz (GGX) microfacet distribution, isotropic, with Smith's masking-shadowing, and the
// sampling of its visible normals. Shared by the shaders and the CPU tests.
//
// Conventions: vectors are in the local shading frame (normal +z), unit length; alpha is the width
// parameter, glTF's roughness squared (glTF 2.0 Appendix B.3.2).
#ifndef RAYSTACK_SHADERS_SHARED_MICROFACET_H
#define RAYSTACK_SHADERS_SHARED_MICROFACET_H

#include "shared/lang.h"
#include "shared/sampling.h"

#ifdef __cplusplus
namespace rs::gpu {
#endif

// D(h) = alpha^2 / (pi ((n.h)^2 (alpha^2 - 1) + 1)^2) (Walter et al., "Microfacet Models for Refraction
// through Rough Surfaces", EGSR 2007, eq. 33), per steradian of microfacet normal; 0 below the surface.
RS_FN float ggx_d(float alpha, vec3 h)
{
    if (h.z <= 0.0f)
        return 0.0f;
    float a2 = alpha * alpha;
    float d = h.z * h.z * (a2 - 1.0f) + 1.0f;
    return a2 / (RS_PI * d * d);
}

// Smith's Lambda for GGX, (sqrt(1 + alpha^2 tan^2 theta) - 1) / 2 (Heitz, "Understanding the Masking-
// Shadowing Function in Microfacet-Based BRDFs", JCGT 3(2), 2014, eq. 72), written with cosines so that
// it needs no tangent. Grazing directions give a huge value, so that G tends to 0.
RS_FN float ggx_lambda(float alpha, vec3 w)
{
    float z2 = w.z * w.z;
    if (z2 <= 0.0f)
        return 1e30f;
    float a2 = alpha * alpha;
    return 0.5f * (sqrt((z2 + a2 * (1.0f - z2)) / z2) - 1.0f);
}

RS_FN float ggx_g1(float alpha, vec3 w) { return 1.0f / (1.0f + ggx_lambda(alpha, w)); }

// Height-correlated masking-shadowing G2 = 1 / (1 + Lambda(wo) + Lambda(wi)) (Heitz 2014, eq. 99), the form
// glTF 2.0's Appendix B.3.2 uses (its V_GGX is G2 / (4 |n.l| |n.v|)).
RS_FN float ggx_g2(float alpha, vec3 wo, vec3 wi)
{
    return 1.0f / (1.0f + ggx_lambda(alpha, wo) + ggx_lambda(alpha, wi));
}

// A microfacet normal distributed as the normals visible from wo (wo.z > 0), density
// D_wo(h) = G1(wo) max(wo.h, 0) D(h) / wo.z (Heitz and d'Eon, "Importance Sampling Microfacet-Based BSDFs
// using the Distribution of Visible Normals", EGSR 2014), by the spherical-cap construction of Dupuy and
// Benyoub, "Sampling Visible GGX Normals with Spherical Caps", HPG 2023: in the configuration stretched to
// alpha = 1 the visible normals are the half vectors of wo and a uniform point on the part of the unit
// sphere that lies above -wo.z.
RS_FN vec3 ggx_sample_visible_normal(float alpha, vec3 wo, vec2 u)
{
    vec3 ws = normalize(vec3(alpha * wo.x, alpha * wo.y, wo.z));
    float phi = 2.0f * RS_PI * u.x;
    float z = (1.0f - u.y) * (1.0f + ws.z) - ws.z;
    float r = sqrt(max(0.0f, 1.0f - z * z));
    vec3 hs = vec3(r * cos(phi), r * sin(phi), z) + ws;
    vec3 h = vec3(alpha * hs.x, alpha * hs.y, max(hs.z, 0.0f));
    float len = length(h);
    return len > 0.0f ? h / len : vec3(0.0f, 0.0f, 1.0f);
}

RS_FN float ggx_visible_normal_pdf(float alpha, vec3 wo, vec3 h)
{
    if (wo.z <= 0.0f)
        return 0.0f;
    return ggx_g1(alpha, wo) * max(dot(wo, h), 0.0f) * ggx_d(alpha, h) / wo.z;
}

#ifdef __cplusplus
} // namespace rs::gpu
#endif
#endif
