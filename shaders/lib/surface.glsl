// What the integrators need to know about a hit point.
#ifndef RAYSTACK_LIB_SURFACE_GLSL
#define RAYSTACK_LIB_SURFACE_GLSL

#include "lib/scene_features.glsl"
#include "lib/traverse.glsl"
#include "shared/tangent_encoding.h"

struct Surface {
    vec3 position;
    vec3 geometric_normal; // unit, on the side the ray came from
    vec3 shading_normal;   // unit, interpolated vertex normal, on the same side as geometric_normal
    bool front_face;       // the ray hit the side the counter-clockwise winding faces
    uint material;
    uint primitive;        // index into Triangle[] (and TriangleTexcoords[])
    uint instance;         // Hit::instance: 0, or the placement whose object space Triangle[primitive] is in
                           // (lib/instances.glsl: edges of the primitive go to world space through it)
    vec4 texcoords;        // interpolated xy: TEXCOORD_0, zw: TEXCOORD_1 (0 for analytic shapes)
    float cone_width;      // width of the ray cone at the hit, metres (lib/textures.glsl picks mip levels from it):
                           // the camera pixel's spread angle times hit.t; integrators add what earlier path
                           // segments spread (docs/textures.md)
    float cone_cosine;     // |cos| between the ray and the geometric normal
    vec4 tangent;          // xyz: interpolated vertex tangent of the front face (not orthogonalised), w: the
                           // handedness, +1 or -1; vec4(0) when a vertex has none (lib/textures.glsl)
};

// The angle a camera pixel subtends (the ray cone's spread at the camera; Akenine-Moeller et al., Ray Tracing
// Gems ch. 20): atan(2 tan(yfov / 2) / height), radians, computed once per frame on the host (FrameParams::lens.z).
// Multiplied by a distance travelled from a pinhole, it is the width of the pixel's footprint there.
float pixel_spread_angle() { return frame.lens.z; }

// direction: the ray's direction (towards the surface).
Surface surface_at(Hit hit, vec3 direction)
{
    Triangle tri = load_triangle(hit.triangle);
    Surface s;
    // Interpolated or reprojected onto the primitive (shared/intersect_shapes.h): more accurate than
    // origin + t * direction for the offset that follows (Wächter and Binder, Ray Tracing Gems, ch. 6).
    vec3 ng;
    surface_point(tri, hit.bary, s.position, ng);
    vec3 ns = ng;
    s.tangent = vec4(0.0);
    if (rs_two_level && hit.instance != 0u) {
        // An instanced mesh's primitive is in its object space (docs/instancing.md): positions by the
        // placement, normals by its inverse transpose.
        s.position = instance_point_to_world(hit.instance, s.position);
        ng = normalize(instance_normal_to_world(hit.instance, ng));
        ns = ng;
    }
    if ((tri.flags & RS_TRIANGLE_HAS_NORMALS) != 0u) {
        TriangleShading sh = load_shading(hit.triangle);
        vec3 n0 = sh.n0.xyz, n1 = sh.n1.xyz, n2 = sh.n2.xyz;
        // Tangents serve normal textures only.
        vec4 t0 = vec4(0.0), t1 = vec4(0.0), t2 = vec4(0.0);
        if (rs_textures) {
            t0 = decode_tangent(sh.n0.w);
            t1 = decode_tangent(sh.n1.w);
            t2 = decode_tangent(sh.n2.w);
        }
        if (rs_two_level && hit.instance != 0u) {
            // Vertex by vertex, each renormalised, before interpolating: the placed mesh's vertex normals and
            // tangents are the unit transformed ones (flatten(), host/scene/scene.cpp). Interpolating in
            // object space and transforming the result weights the vertices differently under a non-uniform
            // scale. Tangents go by the linear part, their handedness flips with a mirroring placement.
            n0 = instance_normal_to_world(hit.instance, n0);
            n1 = instance_normal_to_world(hit.instance, n1);
            n2 = instance_normal_to_world(hit.instance, n2);
            n0 = length(n0) > 0.0 ? normalize(n0) : n0;
            n1 = length(n1) > 0.0 ? normalize(n1) : n1;
            n2 = length(n2) > 0.0 ? normalize(n2) : n2;
            float handedness = instance_mirrors(hit.instance) ? -1.0 : 1.0;
            t0 = vec4(instance_vector_to_world(hit.instance, t0.xyz), t0.w * handedness);
            t1 = vec4(instance_vector_to_world(hit.instance, t1.xyz), t1.w * handedness);
            t2 = vec4(instance_vector_to_world(hit.instance, t2.xyz), t2.w * handedness);
            t0.xyz = length(t0.xyz) > 0.0 ? normalize(t0.xyz) : t0.xyz;
            t1.xyz = length(t1.xyz) > 0.0 ? normalize(t1.xyz) : t1.xyz;
            t2.xyz = length(t2.xyz) > 0.0 ? normalize(t2.xyz) : t2.xyz;
        }
        vec3 n = n0 * hit.bary.x + n1 * hit.bary.y + n2 * hit.bary.z;
        float len = length(n);
        if (len > 0.0)
            ns = n / len;
        if (t0.w != 0.0 && t1.w != 0.0 && t2.w != 0.0) {
            vec4 t = t0 * hit.bary.x + t1 * hit.bary.y + t2 * hit.bary.z;
            s.tangent = vec4(t.xyz, t.w < 0.0 ? -1.0 : 1.0);
        }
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
    s.instance = hit.instance;
    s.cone_width = rs_textures ? pixel_spread_angle() * hit.t : 0.0; // for mip levels only
    s.cone_cosine = abs(dot(ng, direction));
    s.texcoords = vec4(0.0);
    if (rs_textures && (tri.flags & RS_PRIMITIVE_KIND_MASK) == RS_PRIMITIVE_TRIANGLE) {
        TriangleTexcoords tc = load_texcoords(hit.triangle);
        s.texcoords = tc.t0 * hit.bary.x + tc.t1 * hit.bary.y + tc.t2 * hit.bary.z;
    }
    return s;
}

#endif
