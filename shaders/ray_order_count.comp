#version 460
#extension GL_GOOGLE_include_directive : require
// Ray reordering, pass 1 of 3 (shared/ray_order.h): counts the rays that start in each grid cell, and keeps
// each ray's cell and its rank among them. The cells' counts were cleared to 0 before.

#include "lib/ray_order_bindings.glsl"

layout(local_size_x = RS_ORDER_WORKGROUP_SIZE) in;

void main()
{
    // Loaded before the branch: lavapipe loads a storage buffer lane by lane inside one (docs/benchmarks.md).
    uint ray = min(gl_GlobalInvocationID.x, order.counts.x - 1u);
    uint cell = ray_order_cell(order_rays[ray].origin, order);
    if (gl_GlobalInvocationID.x < order.counts.x)
        order_ranks[ray] = uvec2(cell, atomicAdd(order_cells[cell], 1u));
}
