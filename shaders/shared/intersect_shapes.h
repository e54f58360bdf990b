// Exact ray tests of the analytic primitives (spheres, rectangles, disks) by their implicit equations, and the
// dispatch over every primitive kind of shared/layout.h's Triangle record. Shared by the GPU traversal (GLSL)
// and the CPU traversal (C++ with glm), so that the CPU reference and the shaders run the same arithmetic.
//
// A hit returns t and a vec3 `local` that surface_point() turns into the hit point and normal:
//   triangle: the barycentric weights of (v0, v1, v2);
//   sphere:   the hit point relative to the centre, (origin - centre) + t direction;
//   plane, disk: (a, b, 0) with hit point centre + a v1 + b v2.
#ifndef RAYSTACK_SHADERS_SHARED_INTERSECT_SHAPES_H
#define RAYSTACK_SHADERS_SHARED_INTERSECT_SHAPES_H

#include "shared/intersect.h"
#include "shared/lang.h"
#include "shared/layout.h"

#ifdef __cplusplus
namespace rs::gpu {
#endif

// Sphere |p - c| = r along p = o + t d: a t^2 - 2 beta t + gamma = 0 with f = o - c, a = d.d, beta = -f.d,
// gamma = f.f - r^2. The discriminant is taken as a (r^2 - |f - (f.d / a) d|^2), which does not cancel
// catastrophically for a small sphere far from the origin, and the roots as gamma / q and q / a with
// q = beta + sign(beta) sqrt(disc), which avoids subtracting nearly equal numbers (Haines, Guenther,
// Akenine-Moeller, "Precision Improvements for Ray/Sphere Intersection", Ray Tracing Gems ch. 7, 2019).
RS_FN bool intersect_sphere(vec3 origin, vec3 direction, vec3 center, float radius, float t_min, float t_max,
                            RS_OUT(float) t, RS_OUT(vec3) local)
{
    vec3 f = origin - center;
    float a = dot(direction, direction);
    float beta = -dot(f, direction);
    vec3 l = f + (beta / a) * direction; // the point of the line closest to the centre, relative to it
    float disc = a * (radius * radius - dot(l, l));
    if (!(disc >= 0.0f))
        return false;
    float q = beta + (beta >= 0.0f ? sqrt(disc) : -sqrt(disc));
    if (q == 0.0f)
        return false; // the ray grazes the sphere exactly at its origin
    float gamma = dot(f, f) - radius * radius;
    float t0 = gamma / q;
    float t1 = q / a;
    float near_t = min(t0, t1);
    float far_t = max(t0, t1);
    if (near_t > t_min && near_t < t_max)
        t = near_t;
    else if (far_t > t_min && far_t < t_max)
        t = far_t;
    else
        return false;
    local = f + t * direction;
    return true;
}

// The plane of centre + a u + b v meets the ray where n.(o + t d - centre) = 0, n = u x v; (a, b) are the
// coordinates in the (generally oblique) basis u, v: a = ((p - c) x v).n / n.n, b = (u x (p - c)).n / n.n.
// disk: the ellipse a^2 + b^2 <= 1; else the parallelogram |a|, |b| <= 1.
RS_FN bool intersect_flat(vec3 origin, vec3 direction, vec3 center, vec3 u, vec3 v, bool disk, float t_min,
                          float t_max, RS_OUT(float) t, RS_OUT(vec3) local)
{
    vec3 n = cross(u, v);
    float denom = dot(n, direction);
    if (denom == 0.0f)
        return false;
    vec3 f = origin - center;
    float th = -dot(n, f) / denom;
    if (!(th > t_min && th < t_max))
        return false;
    vec3 p = f + th * direction;
    float nn = dot(n, n);
    float a = dot(cross(p, v), n) / nn;
    float b = dot(cross(u, p), n) / nn;
    bool inside = disk ? (a * a + b * b <= 1.0f) : (abs(a) <= 1.0f && abs(b) <= 1.0f);
    if (!inside)
        return false;
    t = th;
    local = vec3(a, b, 0.0f);
    return true;
}

// One primitive of any kind; wr is watertight_ray(origin, direction) (used by triangles only).
RS_FN bool intersect_primitive(WatertightRay wr, vec3 origin, vec3 direction, Triangle prim, float t_min,
                               float t_max, RS_OUT(float) t, RS_OUT(vec3) local)
{
    uint kind = prim.flags & RS_PRIMITIVE_KIND_MASK;
    if (kind == RS_PRIMITIVE_TRIANGLE)
        return intersect_triangle(wr, prim.v0, prim.v1, prim.v2, t_min, t_max, t, local);
    if (kind == RS_PRIMITIVE_SPHERE)
        return intersect_sphere(origin, direction, prim.v0, prim.v1.x, t_min, t_max, t, local);
    return intersect_flat(origin, direction, prim.v0, prim.v1, prim.v2, kind == RS_PRIMITIVE_DISK, t_min, t_max, t,
                          local);
}

// The hit point and the unit geometric normal of the primitive's front side (a triangle's counter-clockwise
// side, a sphere's outside, a flat shape's u x v side) from what intersect_primitive returned. Interpolating
// or reprojecting onto the surface is more accurate than origin + t direction for the ray offset that
// follows (Waechter and Binder, Ray Tracing Gems ch. 6).
RS_FN void surface_point(Triangle prim, vec3 local, RS_OUT(vec3) position, RS_OUT(vec3) normal)
{
    uint kind = prim.flags & RS_PRIMITIVE_KIND_MASK;
    if (kind == RS_PRIMITIVE_TRIANGLE) {
        position = prim.v0 * local.x + prim.v1 * local.y + prim.v2 * local.z;
        normal = normalize(cross(prim.v1 - prim.v0, prim.v2 - prim.v0));
    } else if (kind == RS_PRIMITIVE_SPHERE) {
        normal = normalize(local);
        position = prim.v0 + prim.v1.x * normal;
    } else {
        position = prim.v0 + local.x * prim.v1 + local.y * prim.v2;
        normal = normalize(cross(prim.v1, prim.v2));
    }
}

#ifdef __cplusplus
} // namespace rs::gpu
#endif
#endif
