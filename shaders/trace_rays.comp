#version 460
#extension GL_GOOGLE_include_directive : require
// Trace only, on raystack's own BVH: the body (lib/trace_kernel.glsl) over lib/traverse.glsl, so that the
// benchmark times that traversal alone. trace_rays_rq.comp is the same body over the driver's
// acceleration structure (ray queries).

#include "lib/traverse.glsl"
#include "lib/trace_kernel.glsl"
