// Warps from uniform random numbers to directions and points, their densities, the orthonormal frame
// around a normal, and the MIS power heuristic. Shared by the shaders and the CPU tests, so that the
// goodness-of-fit tests run the very arithmetic the GPU runs.
//
// Conventions: directions are unit vectors pointing away from the surface; in a local shading frame the
// normal is +z; densities are per steradian (solid angle) unless a name says otherwise.
#ifndef RAYSTACK_SHADERS_SHARED_SAMPLING_H
#define RAYSTACK_SHADERS_SHARED_SAMPLING_H

#include "shared/lang.h"

#ifdef __cplusplus
namespace rs::gpu {
#endif

RS_CONST(float, RS_PI, 3.14159265358979323846f);
RS_CONST(float, RS_INV_PI, 0.31830988618379067154f);
RS_CONST(float, RS_INV_4PI, 0.07957747154594766788f);

// An orthonormal basis (t, b, n) around a unit normal, continuous except at n.z = -1 where it switches
// branch without a singularity: Duff et al., "Building an Orthonormal Basis, Revisited", JCGT 6(1), 2017.
struct ShadingFrame {
    vec3 t;
    vec3 b;
    vec3 n;
};

RS_FN ShadingFrame make_frame(vec3 n)
{
    float s = n.z >= 0.0f ? 1.0f : -1.0f;
    float a = -1.0f / (s + n.z);
    float c = n.x * n.y * a;
    ShadingFrame f;
    f.t = vec3(1.0f + s * n.x * n.x * a, s * c, -s * n.x);
    f.b = vec3(c, s + n.y * n.y * a, -n.y);
    f.n = n;
    return f;
}

RS_FN vec3 to_local(ShadingFrame f, vec3 v) { return vec3(dot(v, f.t), dot(v, f.b), dot(v, f.n)); }
RS_FN vec3 to_world(ShadingFrame f, vec3 v) { return f.t * v.x + f.b * v.y + f.n * v.z; }

// Concentric map of the square to the unit disk (Shirley and Chiu, "A Low Distortion Map Between Disk
// and Square", JGT 2(3), 1997): uniform density 1/pi, adjacent squares stay adjacent.
RS_FN vec2 sample_concentric_disk(vec2 u)
{
    float a = 2.0f * u.x - 1.0f;
    float b = 2.0f * u.y - 1.0f;
    if (a == 0.0f && b == 0.0f)
        return vec2(0.0f);
    float r;
    float phi;
    if (abs(a) > abs(b)) {
        r = a;
        phi = (RS_PI / 4.0f) * (b / a);
    } else {
        r = b;
        phi = (RS_PI / 2.0f) - (RS_PI / 4.0f) * (a / b);
    }
    return vec2(r * cos(phi), r * sin(phi));
}

// Cosine-weighted hemisphere around +z (Malley's method: the disk projected up); density cos(theta) / pi.
RS_FN vec3 sample_cosine_hemisphere(vec2 u)
{
    vec2 d = sample_concentric_disk(u);
    float z = sqrt(max(0.0f, 1.0f - d.x * d.x - d.y * d.y));
    return vec3(d.x, d.y, z);
}

RS_FN float cosine_hemisphere_pdf(float cos_theta) { return max(cos_theta, 0.0f) * RS_INV_PI; }

// Uniform over the unit sphere; density 1 / (4 pi).
RS_FN vec3 sample_uniform_sphere(vec2 u)
{
    float z = 1.0f - 2.0f * u.x;
    float r = sqrt(max(0.0f, 1.0f - z * z));
    float phi = 2.0f * RS_PI * u.y;
    return vec3(r * cos(phi), r * sin(phi), z);
}

// Veach's power heuristic with beta = 2 ("Optimally Combining Sampling Techniques for Monte Carlo
// Rendering", SIGGRAPH 1995, eq. 9) for one sample from each of two techniques: the weight of the
// technique with density pdf_a.
RS_FN float power_heuristic(float pdf_a, float pdf_b)
{
    // As 1 / (1 + (b/a)^2), which neither overflows for the large densities of narrow lobes nor divides
    // 0 by 0.
    if (!(pdf_a > 0.0f))
        return 0.0f;
    float r = pdf_b / pdf_a;
    return 1.0f / (1.0f + r * r);
}

#ifdef __cplusplus
} // namespace rs::gpu
#endif
#endif
