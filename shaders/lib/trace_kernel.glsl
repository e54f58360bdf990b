// The body of the trace-only kernels (trace_rays.comp, trace_rays_rq.comp): one invocation per ray of a
// batch uploaded by the host, writing (t, primitive) per ray and nothing else, so that the benchmark times
// the traversal alone: no camera, no shading, no random numbers. The layouts are in shared/trace_layout.h.
// The shader includes a traversal first (lib/traverse.glsl or lib/traverse_ray_query.glsl): this file
// uses only their common interface, Hit, trace_closest and trace_any.
#ifndef RAYSTACK_LIB_TRACE_KERNEL_GLSL
#define RAYSTACK_LIB_TRACE_KERNEL_GLSL

#include "shared/trace_layout.h"

layout(local_size_x = RS_TRACE_WORKGROUP_SIZE) in;

layout(std430, set = 0, binding = RS_BINDING_TRACE_RAYS) readonly buffer TraceRayBlock { TraceRay trace_rays[]; };
layout(std430, set = 0, binding = RS_BINDING_TRACE_HITS) writeonly buffer TraceHitBlock { TraceHit trace_hits[]; };
layout(std430, set = 0, binding = RS_BINDING_TRACE_ORDER) readonly buffer TraceOrderBlock { uint trace_order[]; };
layout(std430, set = 0, binding = RS_BINDING_TRACE_SORTED) readonly buffer TraceSortedBlock { TraceRay trace_sorted[]; };

void main()
{
    load_frame();
    uint local = gl_GlobalInvocationID.x;
    if (local >= dispatch.tile.y)
        return;
    uint slot = dispatch.tile.x + local;
    // Uniform over the dispatch, like the query below. The hit goes to the ray's own index either way.
    uint index = slot;
    TraceRay ray;
    if (dispatch.tile.w == RS_TRACE_REORDERED) {
        index = trace_order[slot];
        ray = trace_sorted[slot];
    } else {
        ray = trace_rays[slot];
    }
    TraceHit result;
    result.t = 1.0 / 0.0;
    result.primitive = RS_TRACE_MISS;
    // The query is the same for the whole dispatch, so this branch never diverges within a subgroup.
    if (dispatch.tile.z == RS_TRACE_ANY) {
        // Any-hit reports only whether something is in the way; t_max stands for "somewhere before it".
        if (trace_any(ray.origin, ray.direction, ray.t_min, ray.t_max)) {
            result.t = ray.t_max;
            result.primitive = 0u;
        }
    } else {
        Hit hit;
        if (trace_closest(ray.origin, ray.direction, ray.t_min, ray.t_max, hit)) {
            result.t = hit.t;
            result.primitive = load_triangle(hit.triangle).source;
        }
    }
    trace_hits[index] = result;
}

#endif
