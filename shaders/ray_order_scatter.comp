#version 460
#extension GL_GOOGLE_include_directive : require
// Ray reordering, pass 3 of 3 (shared/ray_order.h): each ray is copied to its cell's first slot, which the
// scan left in the cell, plus its rank in the cell, its index beside it. The trace kernel then walks the
// slots.

#include "lib/ray_order_bindings.glsl"

layout(local_size_x = RS_ORDER_WORKGROUP_SIZE) in;

void main()
{
    // Loaded before the branch: lavapipe loads a storage buffer lane by lane inside one (docs/benchmarks.md).
    uint ray = min(gl_GlobalInvocationID.x, order.counts.x - 1u);
    uvec2 rank = order_ranks[ray];
    uint slot = order_cells[rank.x] + rank.y;
    TraceRay copy = order_rays[ray];
    if (gl_GlobalInvocationID.x < order.counts.x) {
        order_slots[slot] = ray;
        order_sorted[slot] = copy;
    }
}
