// Mirror reflection, Snell refraction and Schlick's Fresnel approximation in the seed lecture's notation
// (shared/seed/lecture-11-ray-tracing.md), for the whitted integrator. Valid GLSL and C++, so that the unit
// tests check the very functions the shader runs against the lecture's equations.
//
// Directions here follow the lecture, not the "pointing away" convention: v is the direction the ray
// travels (towards the surface), and the result is the direction the new ray travels.
#ifndef RAYSTACK_SHADERS_SHARED_OPTICS_H
#define RAYSTACK_SHADERS_SHARED_OPTICS_H

#include "shared/lang.h"

#ifdef __cplusplus
namespace rs::gpu {
#endif

// v' = v - 2 (v.n) n, for a unit normal n of either orientation.
RS_FN vec3 mirror_direction(vec3 v, vec3 n)
{
    return v - 2.0f * dot(v, n) * n;
}

// Snell's law eta1 sin(phi1) = eta2 sin(phi2) in vector form, with n the unit normal on the side the ray
// goes to (n.v >= 0):
//   v' = (eta1 / eta2) ([sqrt((n.v)^2 + (eta2 / eta1)^2 - 1) - n.v] n + v).
// A refracted direction exists only if (n.v)^2 > 1 - (eta2 / eta1)^2; otherwise the light is totally
// internally reflected and this returns false. v must be a unit vector; so is v'.
RS_FN bool refract_direction(vec3 v, vec3 n, float eta1, float eta2, RS_OUT(vec3) refracted)
{
    float nv = dot(n, v);
    float ratio = eta2 / eta1;
    float radicand = nv * nv + ratio * ratio - 1.0f;
    if (!(radicand > 0.0f))
        return false;
    refracted = (eta1 / eta2) * ((sqrt(radicand) - nv) * n + v);
    return true;
}

// Schlick's approximation F(theta) = F0 + (1 - F0) (1 - cos theta)^5 ("An Inexpensive BRDF Model for
// Physically-based Rendering", Computer Graphics Forum 13(3), 1994).
RS_FN float schlick_fresnel(float f0, float cos_theta)
{
    float m = 1.0f - cos_theta;
    float m2 = m * m;
    return f0 + (1.0f - f0) * (m2 * m2 * m);
}

// Reflectance at normal incidence between media of indices eta1 and eta2: ((eta1 - eta2) / (eta1 + eta2))^2.
RS_FN float fresnel_f0(float eta1, float eta2)
{
    float r = (eta1 - eta2) / (eta1 + eta2);
    return r * r;
}

#ifdef __cplusplus
} // namespace rs::gpu
#endif
#endif
