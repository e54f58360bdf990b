// Data layouts of the trace-only kernels the benchmark runs (shaders/trace_rays.comp, shaders/bench_loop.comp):
// a batch of rays in, one (t, primitive) record per ray out. Valid C++ and GLSL like shared/layout.h, whose
// bindings 0 .. RS_BINDING_COUNT - 1 the trace kernel shares (it reads the frame, nodes and triangles).
#ifndef RAYSTACK_SHADERS_SHARED_TRACE_LAYOUT_H
#define RAYSTACK_SHADERS_SHARED_TRACE_LAYOUT_H

#include "shared/lang.h"
#include "shared/layout.h"

#ifdef __cplusplus
#include <cstddef>
namespace rs::gpu {
#endif

// After the integrators' bindings, so that a binding added there moves these along.
RS_CONST(uint, RS_BINDING_TRACE_RAYS, RS_BINDING_COUNT);       // TraceRay[]
RS_CONST(uint, RS_BINDING_TRACE_HITS, RS_BINDING_COUNT + 1u);  // TraceHit[], one per ray
RS_CONST(uint, RS_BINDING_TRACE_ORDER, RS_BINDING_COUNT + 2u); // uint[] per slot: a ray index (shared/ray_order.h)
RS_CONST(uint, RS_BINDING_TRACE_SORTED, RS_BINDING_COUNT + 3u); // TraceRay[] per slot: that ray
RS_CONST(uint, RS_TRACE_BINDING_COUNT, RS_BINDING_COUNT + 4u);

// One invocation per ray; 64 is a multiple of lavapipe's 8-wide and NVIDIA's 32-wide subgroups.
RS_CONST(uint, RS_TRACE_WORKGROUP_SIZE, 64u);

// The trace kernel's push constants are the integrators' DispatchParams, read as:
//   tile.x: index of the first slot of this dispatch, tile.y: slots in this dispatch, tile.z: RS_TRACE_*,
//   tile.w: RS_TRACE_AS_GIVEN (slot i traces ray i) or RS_TRACE_REORDERED (slot i traces sorted[i], which is
//   ray order[i]).
RS_CONST(uint, RS_TRACE_CLOSEST, 0u); // nearest hit in (t_min, t_max)
RS_CONST(uint, RS_TRACE_ANY, 1u);     // any hit in (t_min, t_max): shadow rays
RS_CONST(uint, RS_TRACE_AS_GIVEN, 0u);
RS_CONST(uint, RS_TRACE_REORDERED, 1u);

// A ray, 32 bytes: the External ray batch format's per-ray record (origin, direction, tnear, tfar) in
// std430-friendly order. The direction need not be unit length; t is in units of its length.
struct TraceRay {
    vec3 origin;
    float t_min; // >= 0
    vec3 direction;
    float t_max; // may be infinite
};

// The result for one ray, 8 bytes. A miss is t = +infinity and primitive = RS_TRACE_MISS. For a hit,
// primitive is the triangle's index in the input order (Triangle::source), not its leaf slot, so results
// compare directly with another tracer given the same triangles.
struct TraceHit {
    float t;
    uint primitive;
};
RS_CONST(uint, RS_TRACE_MISS, 0xffffffffu);

// The inner-loop kernel (bench_loop.comp), run to compare lavapipe with the same loop compiled natively.
RS_CONST(uint, RS_LOOP_BINDING_RAYS, 0u);      // TraceRay[], one per invocation
RS_CONST(uint, RS_LOOP_BINDING_BOXES, 1u);     // BvhNode[] boxes, or Triangle[] triangles
RS_CONST(uint, RS_LOOP_BINDING_RESULTS, 2u);   // uint[] per invocation: hits counted
RS_CONST(uint, RS_LOOP_BOXES, 0u);             // DispatchParams.tile.z: slab tests against every box
RS_CONST(uint, RS_LOOP_TRIANGLES, 1u);         //                        watertight tests against every triangle
//   tile.x: invocations, tile.y: primitives in the buffer, tile.w: passes over them.

#ifdef __cplusplus
static_assert(sizeof(TraceRay) == 32 && offsetof(TraceRay, direction) == 16 && offsetof(TraceRay, t_max) == 28);
static_assert(sizeof(TraceHit) == 8 && offsetof(TraceHit, primitive) == 4);
} // namespace rs::gpu
#endif
#endif
