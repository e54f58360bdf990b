// What the integrators need to know about a hit point.
#ifndef RAYSTACK_LIB_SURFACE_GLSL
#define RAYSTACK_LIB_SURFACE_GLSL

#include "lib/traverse.glsl"

struct Surface {
    vec3 position;
    vec3 geometric_normal; // unit, on the side the ray came from
    vec3 shading_normal;   // unit, interpolated vertex normal, on the same side as geometric_normal
    bool front_face;       // the ray hit the side the counter-clockwise winding faces
    uint material;
    uint primitive;        // index into Triangle[] (and TriangleTexcoords[])
    vec4 texcoords;        // interpolated xy: TEXCOORD_0, zw: TEXCOORD_1 (0 for analytic shapes)
};

// direction: the ray's direction (towards the surface).
Surface surface_at(Hit hit, vec3 direction)
{
    Triangle tri = triangles[hit.triangle];
    Surface s;
    // Interpolated or reprojected onto the primitive (shared/intersect_shapes.h): more accurate than
    // origin + t * direction for the offset that follows (Wächter and Binder, Ray Tracing Gems, ch. 6).
    vec3 ng;
    surface_point(tri, hit.bary, s.position, ng);
    vec3 ns = ng;
    if ((tri.flags & RS_TRIANGLE_HAS_NORMALS) != 0u) {
        TriangleShading sh = shading[hit.triangle];
        vec3 n = sh.n0.xyz * hit.bary.x + sh.n1.xyz * hit.bary.y + sh.n2.xyz * hit.bary.z;
        float len = length(n);
        if (len > 0.0)
            ns = n / len;
    }
    s.front_face = dot(ng, direction) < 0.0;
    if (!s.front_face) {
        ng = -ng;
        ns = -ns;
    }
    // A shading normal that faces away from the viewer would shade the hidden side: use the face's.
    if (dot(ns, direction) >= 0.0)
        ns = ng;
    s.geometric_normal = ng;
    s.shading_normal = ns;
    s.material = tri.material;
    s.primitive = hit.triangle;
    s.texcoords = vec4(0.0);
    if ((tri.flags & RS_PRIMITIVE_KIND_MASK) == RS_PRIMITIVE_TRIANGLE) {
        TriangleTexcoords tc = texcoords[hit.triangle];
        s.texcoords = tc.t0 * hit.bary.x + tc.t1 * hit.bary.y + tc.t2 * hit.bary.z;
    }
    return s;
}

#endif
