// Ray-primitive tests shared by the GPU traversal (GLSL) and the CPU traversal (C++ with glm), so that the
// CPU reference and the shaders run the same arithmetic. Directions need not be unit length; t is measured
// in units of the direction's length.
#ifndef RAYSTACK_SHADERS_SHARED_INTERSECT_H
#define RAYSTACK_SHADERS_SHARED_INTERSECT_H

#include "shared/lang.h"

#ifdef __cplusplus
namespace rs::gpu {
#endif

// Per-ray constants of the watertight ray-triangle test (Woop, Benthin, Wald, "Watertight Ray/Triangle
// Intersection", JCGT 2(1), 2013): the axis kz where the direction is largest, and the shear that maps the
// direction to +z, so that the 2D edge functions are evaluated in a frame where the ray is a point.
struct WatertightRay {
    vec3 origin;
    vec3 shear; // (dx/dz, dy/dz, 1/dz) in the permuted axes
    int kx;
    int ky;
    int kz;
};

RS_FN WatertightRay watertight_ray(vec3 origin, vec3 direction)
{
    WatertightRay r;
    vec3 a = abs(direction);
    r.kz = a.x > a.y ? (a.x > a.z ? 0 : 2) : (a.y > a.z ? 1 : 2);
    r.kx = (r.kz + 1) % 3;
    r.ky = (r.kx + 1) % 3;
    if (direction[r.kz] < 0.0f) { // keep the winding of the edge functions
        int k = r.kx;
        r.kx = r.ky;
        r.ky = k;
    }
    r.origin = origin;
    r.shear = vec3(direction[r.kx] / direction[r.kz], direction[r.ky] / direction[r.kz], 1.0f / direction[r.kz]);
    return r;
}

// Returns true for a hit with t in (t_min, t_max); bary receives the weights of (v0, v1, v2). Edges and
// vertices shared by two triangles are hit by exactly one of them or by both, never by neither.
RS_FN bool intersect_triangle(WatertightRay r, vec3 v0, vec3 v1, vec3 v2, float t_min, float t_max,
                              RS_OUT(float) t, RS_OUT(vec3) bary)
{
    vec3 a = v0 - r.origin;
    vec3 b = v1 - r.origin;
    vec3 c = v2 - r.origin;
    float ax = a[r.kx] - r.shear.x * a[r.kz];
    float ay = a[r.ky] - r.shear.y * a[r.kz];
    float bx = b[r.kx] - r.shear.x * b[r.kz];
    float by = b[r.ky] - r.shear.y * b[r.kz];
    float cx = c[r.kx] - r.shear.x * c[r.kz];
    float cy = c[r.ky] - r.shear.y * c[r.kz];
    // Scaled barycentric coordinates: 2D edge functions of the sheared triangle at the origin.
    float u = cx * by - cy * bx;
    float v = ax * cy - ay * cx;
    float w = bx * ay - by * ax;
    if ((u < 0.0f || v < 0.0f || w < 0.0f) && (u > 0.0f || v > 0.0f || w > 0.0f))
        return false;
    float det = u + v + w;
    if (det == 0.0f)
        return false;
    float z = u * (r.shear.z * a[r.kz]) + v * (r.shear.z * b[r.kz]) + w * (r.shear.z * c[r.kz]);
    float inv_det = 1.0f / det;
    t = z * inv_det;
    if (!(t > t_min && t < t_max))
        return false;
    bary = vec3(u, v, w) * inv_det;
    return true;
}

// The factor 1 + 2 gamma(3) by which a slab test enlarges its far distance (Ize, "Robust BVH Ray Traversal",
// JCGT 2(2), 2013), so that rounding never culls a box that the ray touches.
RS_CONST(float, RS_SLAB_FAR_SCALE, 1.0000004f);

// Slab test against an axis-aligned box. inv_direction is 1 / direction per component (infinities are
// fine); the far distance is enlarged by RS_SLAB_FAR_SCALE. Returns the entry distance, or a negative
// value when the ray misses the box within (t_min, t_max).
RS_FN float intersect_box(vec3 origin, vec3 inv_direction, vec3 bounds_min, vec3 bounds_max, float t_min,
                          float t_max)
{
    vec3 t0 = (bounds_min - origin) * inv_direction;
    vec3 t1 = (bounds_max - origin) * inv_direction;
    vec3 t_near = min(t0, t1);
    vec3 t_far = max(t0, t1);
    float enter = max(max(t_near.x, t_near.y), max(t_near.z, t_min));
    float leave = min(min(t_far.x, t_far.y), min(t_far.z, t_max)) * RS_SLAB_FAR_SCALE;
    return enter <= leave ? enter : -1.0f;
}

#ifdef __cplusplus
} // namespace rs::gpu
#endif
#endif
