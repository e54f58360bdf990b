#version 460
#extension GL_GOOGLE_include_directive : require
// A bare inner loop, the same one host/bench/inner_loop.cpp runs as native C++: every invocation tests its
// ray against every box (slab test) or every triangle (watertight test) of a small buffer, several passes,
// and counts the hits. The primitives are the same for all lanes, so their loads are uniform: the time is
// the arithmetic of shared/intersect.h and the loop, which is what lavapipe's code generation decides.

#include "shared/intersect.h"
#include "shared/trace_layout.h"

layout(local_size_x = RS_TRACE_WORKGROUP_SIZE) in;

layout(std430, set = 0, binding = RS_LOOP_BINDING_RAYS) readonly buffer RayBlock { TraceRay rays[]; };
layout(std430, set = 0, binding = RS_LOOP_BINDING_BOXES) readonly buffer BoxBlock { BvhNode boxes[]; };
// The same binding read as triangles in the triangle mode (a buffer may be declared with either type).
layout(std430, set = 0, binding = RS_LOOP_BINDING_BOXES) readonly buffer TriangleBlock { Triangle triangles[]; };
layout(std430, set = 0, binding = RS_LOOP_BINDING_RESULTS) writeonly buffer ResultBlock { uint results[]; };
layout(push_constant) uniform LoopBlock { DispatchParams loop; };

void main()
{
    uint index = gl_GlobalInvocationID.x;
    if (index >= loop.tile.x)
        return;
    TraceRay ray = rays[index];
    uint hits = 0u;
    if (loop.tile.z == RS_LOOP_BOXES) {
        vec3 inv_dir = vec3(1.0) / ray.direction;
        for (uint pass = 0u; pass < loop.tile.w; ++pass)
            for (uint i = 0u; i < loop.tile.y; ++i)
                hits += intersect_box(ray.origin, inv_dir, boxes[i].bounds_min, boxes[i].bounds_max, ray.t_min,
                                      ray.t_max) >= 0.0 ? 1u : 0u;
    } else {
        WatertightRay wr = watertight_ray(ray.origin, ray.direction);
        for (uint pass = 0u; pass < loop.tile.w; ++pass)
            for (uint i = 0u; i < loop.tile.y; ++i) {
                float t;
                vec3 bary;
                hits += intersect_triangle(wr, triangles[i].v0, triangles[i].v1, triangles[i].v2, ray.t_min,
                                           ray.t_max, t, bary) ? 1u : 0u;
            }
    }
    results[index] = hits;
}
