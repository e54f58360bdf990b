// The trace interface of lib/traverse.glsl (Hit, trace_closest, trace_any) on the driver's own acceleration
// structure through VK_KHR_ray_query (GLSL_EXT_ray_query), for devices that offer it: the host builds a
// bottom level over triangles[] in leaf order and a top level with one instance of it
// (host/gpu/acceleration_structure.h), so a hit's primitive index is an index into triangles[] exactly as
// the software traversal reports it. Opaque triangles only: no analytic primitives and no hit filters
// (alpha, back-face culling); the software BVH stays the default and handles every scene.
// Include this file instead of lib/traverse.glsl, never both; the shader enables GL_EXT_ray_query.
#ifndef RAYSTACK_LIB_TRAVERSE_RAY_QUERY_GLSL
#define RAYSTACK_LIB_TRAVERSE_RAY_QUERY_GLSL
#ifdef RAYSTACK_LIB_TRAVERSE_GLSL
#error "lib/traverse_ray_query.glsl replaces lib/traverse.glsl; include one of them"
#endif

#include "lib/bindings.glsl"
#include "shared/ray_query_layout.h"

layout(set = 0, binding = RS_BINDING_TRACE_TLAS) uniform accelerationStructureEXT scene_tlas;

struct Hit {
    float t;
    uint triangle; // index into triangles[] (leaf order)
    vec3 bary;     // weights of v0, v1, v2
};

// A ray query reports hits in the closed interval [t_min, t_max] (Vulkan spec, "Ray Intersection
// Candidate Determination"); raystack's interval is open. The neighbouring floats inside it give the same
// set of representable hit distances; +infinity becomes the largest finite float.
float next_float_up(float t) { return t < 0.0 ? t : uintBitsToFloat(floatBitsToUint(t) + 1u); }
float next_float_down(float t) { return t <= 0.0 ? t : uintBitsToFloat(floatBitsToUint(t) - 1u); }

bool trace_ray_query(vec3 origin, vec3 direction, float t_min, float t_max, uint flags, out Hit hit)
{
    hit.t = t_max;
    hit.triangle = 0u;
    hit.bary = vec3(0.0);
    if (frame.image.w == 0u)
        return false;
    rayQueryEXT query;
    rayQueryInitializeEXT(query, scene_tlas, flags, 0xffu, origin, next_float_up(t_min), direction,
                          next_float_down(t_max));
    // Every triangle is opaque: the implementation commits each hit itself, and Proceed returns false
    // once the traversal is over (no candidate is left for the shader to confirm).
    while (rayQueryProceedEXT(query)) {
    }
    if (rayQueryGetIntersectionTypeEXT(query, true) != gl_RayQueryCommittedIntersectionTriangleEXT)
        return false;
    hit.t = rayQueryGetIntersectionTEXT(query, true);
    hit.triangle = uint(rayQueryGetIntersectionPrimitiveIndexEXT(query, true));
    vec2 b = rayQueryGetIntersectionBarycentricsEXT(query, true); // weights of v1 and v2
    hit.bary = vec3(1.0 - b.x - b.y, b.x, b.y);
    return true;
}

bool trace_closest(vec3 origin, vec3 direction, float t_min, float t_max, out Hit hit)
{
    return trace_ray_query(origin, direction, t_min, t_max, gl_RayFlagsOpaqueEXT, hit);
}

bool trace_any(vec3 origin, vec3 direction, float t_min, float t_max)
{
    Hit ignored;
    return trace_ray_query(origin, direction, t_min, t_max,
                           gl_RayFlagsOpaqueEXT | gl_RayFlagsTerminateOnFirstHitEXT, ignored);
}

#endif
