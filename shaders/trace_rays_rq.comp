#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_ray_query : require
// The trace-only kernel of trace_rays.comp on the driver's acceleration structure (VK_KHR_ray_query)
// instead of raystack's BVH: the same body (lib/trace_kernel.glsl) over lib/traverse_ray_query.glsl. Only
// created on devices that offer ray queries (host/bench/gpu_tracer.h, TraceBackend::ray_query).

#include "lib/traverse_ray_query.glsl"
#include "lib/trace_kernel.glsl"
