// Capacities of the whitted integrator's per-invocation stacks, shared with its CPU reference so that both
// drop the same branches.
#ifndef RAYSTACK_SHADERS_SHARED_RAY_TREE_H
#define RAYSTACK_SHADERS_SHARED_RAY_TREE_H

#include "shared/lang.h"

#ifdef __cplusplus
namespace rs::gpu {
#endif

// Pending rays of the ray tree. A hit pushes at most its refracted ray and its reflected rays; when the
// stack is full, the branch of lowest weight (luminance) is dropped, and counted (RenderCounters::dropped).
// 16 holds every branch of a tree of glass and mirrors to depth 5 or more once branches below the minimum
// contribution are cut, while keeping the per-invocation state small.
RS_CONST(uint, RS_RAY_STACK_SIZE, 16u);

// Media a ray is inside (material indices, innermost last): glass in water in air needs 2. A ray entering
// one more medium than this forgets the outermost.
RS_CONST(uint, RS_MEDIA_STACK_SIZE, 4u);

#ifdef __cplusplus
} // namespace rs::gpu
#endif
#endif
