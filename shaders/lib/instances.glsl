// The placements of a two-level BVH (shared/layout.h, Instance; docs/instancing.md): affine 3x4 matrices
// stored as three rows. A primitive of instance i > 0 is in that instance's object space; instance 0, the
// world BLAS, has the identity, and the *_to_world helpers return their argument unchanged for it, so that
// scenes without instanced meshes shade bit for bit as a single-level BVH does.
#ifndef RAYSTACK_LIB_INSTANCES_GLSL
#define RAYSTACK_LIB_INSTANCES_GLSL

#include "lib/bindings.glsl"

vec3 affine_point(vec4 rows[3], vec3 p)
{
    return vec3(dot(rows[0].xyz, p) + rows[0].w, dot(rows[1].xyz, p) + rows[1].w, dot(rows[2].xyz, p) + rows[2].w);
}

vec3 affine_vector(vec4 rows[3], vec3 v) { return vec3(dot(rows[0].xyz, v), dot(rows[1].xyz, v), dot(rows[2].xyz, v)); }

// A position on instance `instance`'s primitives, in world space.
vec3 instance_point_to_world(uint instance, vec3 p)
{
    return instance == 0u ? p : affine_point(instances[instance].object_to_world, p);
}

// A direction tangent to the surface (an edge, a vertex tangent), in world space: transformed by the
// placement's linear part, not renormalised.
vec3 instance_vector_to_world(uint instance, vec3 v)
{
    return instance == 0u ? v : affine_vector(instances[instance].object_to_world, v);
}

// A normal in world space: by the inverse transpose of the linear part, i.e. the world-to-object rows used as
// columns, n.x r0 + n.y r1 + n.z r2. Not renormalised. A mirroring placement needs nothing more: the
// object-space front face (counter-clockwise winding) maps to the side this normal faces, as flatten()'s
// swapped winding keeps it for flattened meshes.
vec3 instance_normal_to_world(uint instance, vec3 n)
{
    if (instance == 0u)
        return n;
    Instance inst = instances[instance];
    return n.x * inst.world_to_object[0].xyz + n.y * inst.world_to_object[1].xyz + n.z * inst.world_to_object[2].xyz;
}

// Whether the placement mirrors (negative determinant): a vertex tangent's handedness flips with it, as
// flatten() flips it for flattened meshes.
bool instance_mirrors(uint instance)
{
    if (instance == 0u)
        return false;
    Instance inst = instances[instance];
    return dot(inst.object_to_world[0].xyz, cross(inst.object_to_world[1].xyz, inst.object_to_world[2].xyz)) < 0.0;
}

#endif
