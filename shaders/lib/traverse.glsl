// Iterative BVH traversal with an explicit stack (no recursion): closest-hit and any-hit queries over the
// flattened nodes of shared/layout.h. The nearer child is visited first and the farther one pushed, so
// closest-hit queries shrink t_max early and cull more boxes. Two-level BVHs (instancing, docs/instancing.md)
// go through the same loop.
#ifndef RAYSTACK_LIB_TRAVERSE_GLSL
#define RAYSTACK_LIB_TRAVERSE_GLSL

#include "lib/bindings.glsl"
#include "lib/hit_filter.glsl"
#include "lib/instances.glsl"
#include "shared/intersect_shapes.h"

// True unless the host says the scene has no such thing; the defaults are right for every scene.
layout(constant_id = RS_SPEC_TWO_LEVEL) const bool rs_two_level = true;
layout(constant_id = RS_SPEC_HIT_FILTER) const bool rs_hit_filter = true;
layout(constant_id = RS_SPEC_ANALYTIC) const bool rs_analytic = true;

struct Hit {
    float t;
    uint triangle; // index into triangles[] (leaf order): a triangle or an analytic primitive
    vec3 bary;     // weights of v0, v1, v2; for analytic primitives what shared/intersect_shapes.h says
    uint instance; // index into instances[] whose BLAS holds the primitive: 0 the world BLAS (world space),
                   // else the primitive is in that instance's object space (lib/instances.glsl)
};

// Zero components become a tiny value of the same sign, so that the slab test never computes 0 * inf.
vec3 safe_inverse(vec3 d)
{
    const float tiny = 1e-30;
    return vec3(1.0) / vec3(abs(d.x) < tiny ? (d.x < 0.0 ? -tiny : tiny) : d.x,
                            abs(d.y) < tiny ? (d.y < 0.0 ? -tiny : tiny) : d.y,
                            abs(d.z) < tiny ? (d.z < 0.0 ? -tiny : tiny) : d.z);
}

// One routine for both queries: any_hit stops at the first triangle in (t_min, t_max).
// With instances (frame.options.w > 0), nodes[0] is the root of the top level, whose leaves hold one instance
// each. At such a leaf the ray is taken into the instance's object space, not renormalised, so that t means
// the same in both spaces, and the instance's BLAS is walked on the same stack; popping the stack back to
// the size it had on entry returns the ray to world space. pack_scene keeps the two levels' depths together
// within RS_BVH_STACK_SIZE (host/packed/instancing.h).
bool traverse(vec3 world_origin, vec3 world_direction, float t_min, float t_max, bool any_hit, out Hit hit)
{
    hit.t = t_max;
    hit.triangle = 0u;
    hit.bary = vec3(0.0);
    hit.instance = 0u;
    if (frame.image.w == 0u)
        return false;
    // The ray in the space of the nodes being walked: world space, or the current instance's object space.
    vec3 origin = world_origin;
    vec3 direction = world_direction;
    WatertightRay wr = watertight_ray(origin, direction);
    vec3 inv_dir = safe_inverse(direction);
    BvhNode root = load_node(0u); // every node read goes through lib/storage_windows.glsl
    if (intersect_box(origin, inv_dir, root.bounds_min, root.bounds_max, t_min, t_max) < 0.0)
        return false;

    const uint no_base = 0xFFFFFFFFu;
    bool in_blas = !rs_two_level || frame.options.w == 0u; // a single-level BVH is one BLAS in world space
    uint blas_base = no_base;             // the stack size when the current instance was entered
    uint instance = 0u;
    uint stack[RS_BVH_STACK_SIZE];
    uint stack_size = 0u;
    uint node = 0u;
    bool found = false;
    while (true) {
        BvhNode n = load_node(node);
        if (rs_two_level && n.count > 0u && !in_blas) {
            instance = n.first;
            origin = affine_point(instances[instance].world_to_object, world_origin);
            direction = affine_vector(instances[instance].world_to_object, world_direction);
            wr = watertight_ray(origin, direction);
            inv_dir = safe_inverse(direction);
            in_blas = true;
            blas_base = stack_size;
            node = instances[instance].blas.x;
            continue;
        }
        if (n.count > 0u) {
            for (uint i = n.first; i < n.first + n.count; ++i) {
                Triangle tri = load_triangle(i);
                float t;
                vec3 bary;
                bool intersected = rs_analytic ? intersect_primitive(wr, origin, direction, tri, t_min, hit.t, t, bary)
                                           : intersect_triangle(wr, tri.v0, tri.v1, tri.v2, t_min, hit.t, t, bary);
                if (intersected &&
                    (!rs_hit_filter || (tri.flags & RS_TRIANGLE_HIT_FILTERED) == 0u || hit_exists(tri, i, bary, origin, direction))) {
                    hit.t = t;
                    hit.triangle = i;
                    hit.bary = bary;
                    hit.instance = instance;
                    found = true;
                    if (any_hit)
                        return true;
                }
            }
        } else {
            uint left = node + 1u;
            uint right = n.first;
            BvhNode l = load_node(left), r = load_node(right);
            float t_left = intersect_box(origin, inv_dir, l.bounds_min, l.bounds_max, t_min, hit.t);
            float t_right = intersect_box(origin, inv_dir, r.bounds_min, r.bounds_max, t_min, hit.t);
            if (t_left >= 0.0 && t_right >= 0.0) {
                bool left_first = t_left <= t_right;
                stack[stack_size++] = left_first ? right : left;
                node = left_first ? left : right;
                continue;
            }
            if (t_left >= 0.0) {
                node = left;
                continue;
            }
            if (t_right >= 0.0) {
                node = right;
                continue;
            }
        }
        if (rs_two_level && in_blas && stack_size == blas_base) {
            in_blas = false;
            blas_base = no_base;
            origin = world_origin;
            direction = world_direction;
            wr = watertight_ray(origin, direction);
            inv_dir = safe_inverse(direction);
        }
        if (stack_size == 0u)
            break;
        node = stack[--stack_size];
    }
    return found;
}

bool trace_closest(vec3 origin, vec3 direction, float t_min, float t_max, out Hit hit)
{
    return traverse(origin, direction, t_min, t_max, false, hit);
}

bool trace_any(vec3 origin, vec3 direction, float t_min, float t_max)
{
    Hit ignored;
    return traverse(origin, direction, t_min, t_max, true, ignored);
}

#endif
