// One step of the 4-wide BVH traversal (WideBvhNode, shared/layout.h): the slab tests of a node's four child
// boxes and the near-to-far order of the children hit. Shared by the GPU traversal (lib/traverse.glsl) and the
// host's replica of it that counts the work per ray (host/bench/traversal_profile.cpp), so that both visit
// the same nodes in the same order.
#ifndef RAYSTACK_SHADERS_SHARED_WIDE_TRAVERSAL_H
#define RAYSTACK_SHADERS_SHARED_WIDE_TRAVERSAL_H

#include "shared/intersect.h"
#include "shared/lang.h"
#include "shared/layout.h"

#ifdef __cplusplus
namespace rs::gpu {
#endif

// The entry distance of a child the ray misses: above every distance a ray can have (and finite, so that
// comparisons with it never meet an infinity or a NaN).
RS_CONST(float, RS_WIDE_MISS, 3.0e38f);

// intersect_box (shared/intersect.h) for the four children at once, the same arithmetic per component:
// (bound - origin) * inv_direction per axis, the far distance enlarged by RS_SLAB_FAR_SCALE. Returns each child's entry distance, RS_WIDE_MISS where the ray misses
// its box within (t_min, t_max) or the slot is RS_WIDE_EMPTY.
RS_FN vec4 intersect_child_boxes(vec3 origin, vec3 inv_direction, WideBvhNode node, float t_min, float t_max)
{
    vec4 x0 = (node.lo_x - origin.x) * inv_direction.x;
    vec4 x1 = (node.hi_x - origin.x) * inv_direction.x;
    vec4 y0 = (node.lo_y - origin.y) * inv_direction.y;
    vec4 y1 = (node.hi_y - origin.y) * inv_direction.y;
    vec4 z0 = (node.lo_z - origin.z) * inv_direction.z;
    vec4 z1 = (node.hi_z - origin.z) * inv_direction.z;
    vec4 enter = max(max(min(x0, x1), min(y0, y1)), max(min(z0, z1), vec4(t_min)));
    vec4 leave = min(min(max(x0, x1), max(y0, y1)), min(max(z0, z1), vec4(t_max))) * RS_SLAB_FAR_SCALE;
    vec4 t;
    t.x = enter.x <= leave.x && node.child.x != RS_WIDE_EMPTY ? enter.x : RS_WIDE_MISS;
    t.y = enter.y <= leave.y && node.child.y != RS_WIDE_EMPTY ? enter.y : RS_WIDE_MISS;
    t.z = enter.z <= leave.z && node.child.z != RS_WIDE_EMPTY ? enter.z : RS_WIDE_MISS;
    t.w = enter.w <= leave.w && node.child.w != RS_WIDE_EMPTY ? enter.w : RS_WIDE_MISS;
    return t;
}

RS_FN void order_child_pair(RS_INOUT(float) t_a, RS_INOUT(uint) child_a, RS_INOUT(float) t_b, RS_INOUT(uint) child_b)
{
    bool swap = t_b < t_a;
    float t = swap ? t_b : t_a;
    uint child = swap ? child_b : child_a;
    t_b = swap ? t_a : t_b;
    child_b = swap ? child_a : child_b;
    t_a = t;
    child_a = child;
}

// Sorts the children by entry distance, nearest in x, with the five compare-exchanges of the optimal sorting
// network on four keys (Knuth, TAOCP vol. 3, 5.3.4): branch-free selects, which suit lanes that run in
// lockstep. Children hit come before the misses (RS_WIDE_MISS), so the hits are a prefix.
RS_FN void order_children(RS_INOUT(vec4) t, RS_INOUT(uvec4) child)
{
    order_child_pair(t.x, child.x, t.y, child.y);
    order_child_pair(t.z, child.z, t.w, child.w);
    order_child_pair(t.x, child.x, t.z, child.z);
    order_child_pair(t.y, child.y, t.w, child.w);
    order_child_pair(t.y, child.y, t.z, child.z);
}

// Whether a child pushed with entry distance t_entry may still hold a hit closer than t_closest, the
// closest found since: a hit at t_closest may lie in a box whose rounded entry distance is a little beyond
// it, by the slab test's enlargement.
RS_FN bool child_may_hold_closer(float t_entry, float t_closest) { return t_entry <= t_closest * RS_SLAB_FAR_SCALE; }

#ifdef __cplusplus
} // namespace rs::gpu
#endif
#endif
