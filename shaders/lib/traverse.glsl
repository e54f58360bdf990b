// Iterative BVH traversal with an explicit stack (no recursion): closest-hit and any-hit queries over the
// 4-wide nodes of shared/layout.h (WideBvhNode). A visit tests the node's four child boxes together
// (shared/wide_traversal.h), goes on to the nearest child hit and pushes the others, farthest first, with
// their entry distances: closest-hit queries shrink t_max early, and a popped child that lies beyond the
// closest hit found since it was pushed is dropped without a load. Two-level BVHs (instancing,
// docs/instancing.md) go through the same loop.
#ifndef RAYSTACK_LIB_TRAVERSE_GLSL
#define RAYSTACK_LIB_TRAVERSE_GLSL

#include "lib/bindings.glsl"
#include "lib/hit_filter.glsl"
#include "lib/instances.glsl"
#include "lib/scene_features.glsl"
#include "shared/intersect_shapes.h"
#include "shared/wide_traversal.h"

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
// Each turn of the loop is a leaf or an inner node. Lavapipe on Mesa 22.3 runs both sides of that branch for
// the lanes of a subgroup, so a turn costs a node and a leaf whichever a lane needed; with rs_while_while
// (RS_SPEC_WHILE_WHILE, small scenes) a turn descends through inner nodes in a loop of its own until a leaf
// or a miss (Aila and Laine's while-while, "Understanding the Efficiency of Ray Traversal on GPUs", HPG
// 2009), so that a turn's node work is the lanes' whole descent (docs/benchmarks.md).
// With instances (frame.options.w > 0), nodes[0] is the root of the top level, whose leaves hold one instance
// each. At such a leaf the ray is taken into the instance's object space, not renormalised, so that t means
// the same in both spaces, and the instance's BLAS is walked on the same stack; popping the stack back to
// the size it had on entry returns the ray to world space. RS_WIDE_BVH_STACK_SIZE bounds what the two
// levels push together (shared/layout.h).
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

    const uint no_base = 0xFFFFFFFFu;
    bool in_blas = !rs_two_level || frame.options.w == 0u; // a single-level BVH is one BLAS in world space
    uint blas_base = no_base;             // the stack size when the current instance was entered
    uint instance = 0u;
    uint stack[RS_WIDE_BVH_STACK_SIZE];   // child words (shared/layout.h, WideBvhNode)
    float stack_t[RS_WIDE_BVH_STACK_SIZE]; // their entry distances
    uint stack_size = 0u;
    uint item = 0u; // the root, an inner node
    bool found = false;
    while (true) {
        if ((item & RS_WIDE_LEAF) != 0u) {
            uint first = item & RS_WIDE_LEAF_FIRST_MASK;
            if (rs_two_level && !in_blas) {
                instance = first;
                origin = affine_point(instances[instance].world_to_object, world_origin);
                direction = affine_vector(instances[instance].world_to_object, world_direction);
                wr = watertight_ray(origin, direction);
                inv_dir = safe_inverse(direction);
                in_blas = true;
                blas_base = stack_size;
                item = instances[instance].blas.x;
                continue;
            }
            uint end = first + ((item & ~RS_WIDE_LEAF) >> RS_WIDE_LEAF_COUNT_SHIFT) + 1u;
            for (uint i = first; i < end; ++i) {
                Triangle tri = load_triangle(i);
                float t;
                vec3 bary;
                bool intersected = rs_analytic ? intersect_primitive(wr, origin, direction, tri, t_min, hit.t, t, bary)
                                           : intersect_triangle(wr, tri.v0, tri.v1, tri.v2, t_min, hit.t, t, bary);
                if (intersected && !(rs_cull_back_faces && back_face_culled(tri, direction)) &&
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
            // One node, or with rs_while_while every inner node down to a leaf or a miss (a loop of its own).
            bool entered;
            do {
                WideBvhNode n = load_node(item); // every node read goes through lib/storage_windows.glsl
                vec4 t = intersect_child_boxes(origin, inv_dir, n, t_min, hit.t);
                uvec4 child = n.child;
                order_children(t, child);
                entered = t.x < RS_WIDE_MISS;
                if (entered) {
                    if (t.w < RS_WIDE_MISS) {
                        stack[stack_size] = child.w;
                        stack_t[stack_size++] = t.w;
                    }
                    if (t.z < RS_WIDE_MISS) {
                        stack[stack_size] = child.z;
                        stack_t[stack_size++] = t.z;
                    }
                    if (t.y < RS_WIDE_MISS) {
                        stack[stack_size] = child.y;
                        stack_t[stack_size++] = t.y;
                    }
                    item = child.x;
                }
            } while (rs_while_while && entered && (item & RS_WIDE_LEAF) == 0u);
            if (entered)
                continue;
        }
        // Pop the nearest pending child that can still hold a closer hit.
        bool popped = false;
        while (stack_size > 0u) {
            if (rs_two_level && in_blas && stack_size == blas_base) {
                in_blas = false;
                blas_base = no_base;
                origin = world_origin;
                direction = world_direction;
                wr = watertight_ray(origin, direction);
                inv_dir = safe_inverse(direction);
            }
            --stack_size;
            if (child_may_hold_closer(stack_t[stack_size], hit.t)) {
                item = stack[stack_size];
                popped = true;
                break;
            }
        }
        if (!popped)
            break;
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
