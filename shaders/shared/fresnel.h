// Fresnel reflectance and refraction, shared by the shaders and the CPU tests.
//
// Conventions: cosines are measured on the side the light arrives from (>= 0); eta is the relative index
// of refraction eta_t / eta_i, the index of the side the light enters over the index of the side it comes
// from; directions are unit vectors pointing away from the surface.
#ifndef RAYSTACK_SHADERS_SHARED_FRESNEL_H
#define RAYSTACK_SHADERS_SHARED_FRESNEL_H

#include "shared/lang.h"

#ifdef __cplusplus
namespace rs::gpu {
#endif

// Schlick's approximation, F0 + (1 - F0)(1 - cos)^5 ("An Inexpensive BRDF Model for Physically-based
// Rendering", 1994), as glTF 2.0's Appendix B prescribes for its metal and its dielectric layer, with
// F90 = 1. cos_theta is |V.H|.
RS_FN vec3 fresnel_schlick(vec3 f0, float cos_theta)
{
    float m = clamp(1.0f - cos_theta, 0.0f, 1.0f);
    float m2 = m * m;
    return f0 + (vec3(1.0f) - f0) * (m2 * m2 * m);
}

// The exact Fresnel reflectance of unpolarised light at a smooth dielectric interface: the mean of the s-
// and p-polarised reflectances (Born and Wolf, Principles of Optics, 1.5.2). 1 under total internal
// reflection.
RS_FN float fresnel_dielectric(float cos_i, float eta)
{
    cos_i = clamp(cos_i, 0.0f, 1.0f);
    float sin2_t = (1.0f - cos_i * cos_i) / (eta * eta);
    if (sin2_t >= 1.0f)
        return 1.0f;
    float cos_t = sqrt(1.0f - sin2_t);
    float rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    float rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    return 0.5f * (rs * rs + rp * rp);
}

// The mirror direction of w about the unit normal n.
RS_FN vec3 reflect_about(vec3 w, vec3 n) { return 2.0f * dot(w, n) * n - w; }

// Snell's law: the direction refracted from w (on the side n points to) through the interface with normal
// n, or false under total internal reflection.
RS_FN bool refract_through(vec3 w, vec3 n, float eta, RS_OUT(vec3) wt)
{
    float cos_i = dot(w, n);
    float sin2_t = max(0.0f, 1.0f - cos_i * cos_i) / (eta * eta);
    if (sin2_t >= 1.0f) {
        wt = vec3(0.0f);
        return false;
    }
    float cos_t = sqrt(1.0f - sin2_t);
    wt = -w / eta + (cos_i / eta - cos_t) * n;
    return true;
}

#ifdef __cplusplus
} // namespace rs::gpu
#endif
#endif
