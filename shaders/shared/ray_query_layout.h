// The one binding the ray-query variant of the trace kernel (shaders/trace_rays_rq.comp,
// lib/traverse_ray_query.glsl) adds to shared/trace_layout.h's: the top-level acceleration structure the
// driver built over the same triangles (host/gpu/acceleration_structure.h). Valid C++ and GLSL.
#ifndef RAYSTACK_SHADERS_SHARED_RAY_QUERY_LAYOUT_H
#define RAYSTACK_SHADERS_SHARED_RAY_QUERY_LAYOUT_H

#include "shared/lang.h"
#include "shared/trace_layout.h"

#ifdef __cplusplus
namespace rs::gpu {
#endif

RS_CONST(uint, RS_BINDING_TRACE_TLAS, RS_TRACE_BINDING_COUNT);           // accelerationStructureEXT
RS_CONST(uint, RS_RAY_QUERY_TRACE_BINDING_COUNT, RS_TRACE_BINDING_COUNT + 1u);

#ifdef __cplusplus
} // namespace rs::gpu
#endif
#endif
