// Reordering a ray batch by where its rays start, before the trace kernel walks it (shaders/ray_order_*.comp,
// host/bench/ray_order.h). Rays with random origins and directions (the bench's incoherent batch, a
// wavefront's secondary rays) visit nodes and triangles all over the tree; in a scene larger than the caches
// every visit then misses. Traced in the Morton order of their origins' cells, rays that follow one another
// start near one another and share the subtrees around their origins while these are still cached: the ray
// sorting of Pharr et al., "Rendering complex scenes with memory-coherent ray tracing" (SIGGRAPH 1997), in
// the hashed form of Garanzha and Loop, "Fast ray sorting and breadth-first packet traversal for GPU ray
// tracing" (Eurographics 2010), here a counting sort over a grid of the scene's bounds:
//   1. count the rays per cell, each ray keeping its cell and its rank among the cell's rays;
//   2. scan the counts into each cell's first slot;
//   3. copy each ray to its cell's first slot plus its rank, its index beside it.
// The trace kernel then reads the copies in order and writes each hit at its ray's index. Read through the
// indices instead, the rays of a batch larger than the caches cost a memory access each (city-10k on
// lavapipe: 0.85x). One atomic per ray, in pass 1: on a CPU device every atomic is a locked instruction that
// stalls its core, and a second per ray (taking slots in pass 3) cost more than the rest of the passes. Rays
// within one cell keep no particular order (the ranks come from atomics); no ray's result depends on it.
// Valid C++ and GLSL like shared/layout.h.
#ifndef RAYSTACK_SHADERS_SHARED_RAY_ORDER_H
#define RAYSTACK_SHADERS_SHARED_RAY_ORDER_H

#include "shared/lang.h"

#ifdef __cplusplus
namespace rs::gpu {
#endif

RS_CONST(uint, RS_ORDER_BINDING_RAYS, 0u);  // TraceRay[] (shared/trace_layout.h), as given
RS_CONST(uint, RS_ORDER_BINDING_CELLS, 1u); // uint[] per cell: rays counted, then the scan's first slots
RS_CONST(uint, RS_ORDER_BINDING_ORDER, 2u); // uint[] per slot: the index of the ray traced there
RS_CONST(uint, RS_ORDER_BINDING_RANKS, 3u); // uvec2[] per ray: its cell, and how many rays of the cell counted before it
RS_CONST(uint, RS_ORDER_BINDING_SORTED, 4u); // TraceRay[] per slot: a copy of the ray traced there
RS_CONST(uint, RS_ORDER_BINDING_COUNT, 5u);

RS_CONST(uint, RS_ORDER_WORKGROUP_SIZE, 64u);       // ray_order_count.comp, ray_order_scatter.comp: one ray each
RS_CONST(uint, RS_ORDER_SCAN_WORKGROUP_SIZE, 256u); // ray_order_scan.comp: one workgroup over all cells

// Cells per axis are 2^bits; 3 bits at least, so that every scan invocation owns a whole number of cells
// (2^9 cells over 256 invocations), and at most 6 (2^18 cells, 1 MiB of counts): finer grids sorted the
// 4M-triangle soup no better (docs/benchmarks.md).
RS_CONST(uint, RS_ORDER_MIN_BITS, 3u);
RS_CONST(uint, RS_ORDER_MAX_BITS, 6u);

// Push constants of the three passes.
struct OrderParams {
    vec4 grid_min;   // xyz: the grid's minimum corner (world units); w unused
    vec4 grid_scale; // xyz: cells per world unit along each axis; w unused
    uvec4 counts;    // x: rays; y: bits per axis; z: cells, 2^(3y); w unused
};

// Bits 0 .. 6 of v moved to bits 0, 3, 6, ..., 18: one axis of a 3D Morton code (21 bits).
RS_FN uint ray_order_spread(uint v)
{
    v &= 0x7fu;
    v = (v | (v << 8u)) & 0x0f00fu;
    v = (v | (v << 4u)) & 0x0c30c3u;
    v = (v | (v << 2u)) & 0x249249u;
    return v;
}

// One coordinate of a cell: v is the position in cells along the axis; below the grid and NaN give 0, above
// it (and +infinity) `last`.
RS_FN uint ray_order_axis(float v, float last)
{
    return v >= 0.0f ? uint(min(v, last)) : 0u;
}

// The Morton index of the grid cell holding `origin`; origins outside the grid, and non-finite ones, go to a
// cell on its boundary: the index is always below params.counts.z.
RS_FN uint ray_order_cell(vec3 origin, OrderParams params)
{
    const float last = float((1u << params.counts.y) - 1u);
    const vec3 q = (origin - vec3(params.grid_min)) * vec3(params.grid_scale);
    return (ray_order_spread(ray_order_axis(q.x, last)) << 2u) | (ray_order_spread(ray_order_axis(q.y, last)) << 1u) |
           ray_order_spread(ray_order_axis(q.z, last));
}

#ifdef __cplusplus
static_assert(sizeof(OrderParams) == 48);
} // namespace rs::gpu
#endif
#endif
