// Texture lookups from the packed texel buffer (shared/texture_layout.h, docs/textures.md) and the material
// at a hit with its textures applied (glTF 2.0, 3.9.2 to 3.9.5).
//
// Filtering (lib/texture_sampling.glsl): bilinear within a mip level, trilinear between levels, the level
// of detail from the ray cone at the hit (texture_lod below; docs/textures.md).
#ifndef RAYSTACK_LIB_TEXTURES_GLSL
#define RAYSTACK_LIB_TEXTURES_GLSL

#include "lib/scene_features.glsl"
#include "lib/surface.glsl"
#include "lib/texture_sampling.glsl"
#include "shared/classic_terms.h"

// The level of detail of record r at a hit: log2 of the width of the ray cone's footprint in level-0 texels,
//   lod = 0.5 log2(t_a / p_a) + log2(w / |cos|)
// (Akenine-Moeller et al., "Texture Level of Detail Strategies for Real-Time Ray Tracing", Ray Tracing Gems,
// 2019, ch. 20, section on ray cones), with t_a and p_a twice the triangle's area in texels (through the
// record's KHR_texture_transform) and in world units, w the cone's width at the hit and cos the cosine
// between the ray and the geometric normal, clamped at 1/64 so that grazing hits do not reach the last level
// at once. This is the isotropic cone; the anisotropic variant of the 2021 follow-up (Akenine-Moeller et al.,
// "Improved Shader and Texture Level of Detail Using Ray Cones", JCGT 10(1)) is not implemented. Analytic
// shapes and a zero cone give level 0.
float texture_lod(TextureRecord r, Surface s)
{
    Triangle tri = load_triangle(s.primitive);
    if (!(s.cone_width > 0.0) || (tri.flags & RS_PRIMITIVE_KIND_MASK) != RS_PRIMITIVE_TRIANGLE)
        return 0.0;
    TriangleTexcoords tc = load_texcoords(s.primitive);
    vec2 a = texture_coordinate(r, tc.t0), b = texture_coordinate(r, tc.t1), c = texture_coordinate(r, tc.t2);
    float t_a = float(r.image.y) * float(r.image.z) * abs((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y));
    float p_a = length(cross(instance_vector_to_world(s.instance, tri.v1 - tri.v0),
                             instance_vector_to_world(s.instance, tri.v2 - tri.v0)));
    if (!(t_a > 0.0) || !(p_a > 0.0))
        return 0.0;
    float lod = 0.5 * log2(t_a / p_a) + log2(s.cone_width / max(s.cone_cosine, 1.0 / 64.0));
    return lod == lod ? lod : 0.0;
}

// Record `index` at a hit, at the level its ray cone asks for.
vec4 sample_material_texture(uint index, Surface s)
{
    TextureRecord r = texture_records[index];
    return sample_texture_lod(r, texture_coordinate(r, s.texcoords), texture_lod(r, s));
}

// The Phong and Whitted terms from the textured parameters: the mapping host/scene/material.cpp applies to
// every material, written once in shared/classic_terms.h.
void derive_classic_terms(inout Material m)
{
    ClassicTerms c = classic_terms(m.base_color.rgb, m.pbr.x, m.pbr.y, m.pbr.z, m.specular_color.rgb, m.pbr.w,
                                   m.transmission.w);
    m.ambient.rgb = c.ka;
    m.diffuse = vec4(c.kd, c.q);
    m.specular.rgb = c.ks;
    m.reflection = vec4(c.k_refl, c.lobe);
    m.transmission.rgb = c.k_trans;
    if (c.fresnel > 0.0)
        m.flags.x |= RS_MATERIAL_FRESNEL;
    else
        m.flags.x &= ~RS_MATERIAL_FRESNEL;
}

// The per-triangle tangent frame of triangles without vertex tangents, from the derivatives of the texture
// coordinates the normal texture reads (Lengyel, "Computing Tangent Space Basis Vectors for an Arbitrary
// Mesh", 2001): T = dp/ds, and B = cross(N, T) times the handedness of (dp/ds, -dp/dt), since glTF's t grows
// downwards in the image while the map's green axis points up. False when the triangle has no texture area.
bool triangle_tangent_frame(Surface s, TextureRecord r, vec3 n, out vec3 t, out vec3 b)
{
    Triangle tri = load_triangle(s.primitive);
    TriangleTexcoords tc = load_texcoords(s.primitive);
    vec2 st0 = texture_coordinate(r, tc.t0), st1 = texture_coordinate(r, tc.t1), st2 = texture_coordinate(r, tc.t2);
    vec3 dp1 = instance_vector_to_world(s.instance, tri.v1 - tri.v0);
    vec3 dp2 = instance_vector_to_world(s.instance, tri.v2 - tri.v0);
    vec2 d1 = st1 - st0, d2 = st2 - st0;
    float det = d1.x * d2.y - d1.y * d2.x;
    b = vec3(0.0);
    t = vec3(0.0);
    if (!(abs(det) > 1e-20))
        return false;
    vec3 dpds = (dp1 * d2.y - dp2 * d1.y) / det;
    vec3 dpdt = (dp2 * d1.x - dp1 * d2.x) / det;
    t = dpds - n * dot(n, dpds);
    float len = length(t);
    if (!(len > 0.0))
        return false;
    t /= len;
    b = cross(n, t);
    if (dot(b, -dpdt) < 0.0)
        b = -b;
    return true;
}

// Tangent-space normal mapping (3.9.3). The frame is the interpolated vertex tangent (glTF's TANGENT, or
// generated as MikkTSpace does: host/scene/mesh_tangents.h) made orthogonal to the interpolated normal by
// Gram-Schmidt, with the bitangent B = w * cross(N, T) (3.7.2.1), which is how MikkTSpace's bakers expect it
// to be rebuilt per pixel. Seen from the back face the whole frame is negated with the normal, so the mapped
// normal is the front one reversed. Triangles without vertex tangents fall back to the per-triangle frame.
vec3 normal_mapped(Surface s, uint index)
{
    TextureRecord r = texture_records[index];
    vec3 n = s.shading_normal;
    vec3 t, b;
    vec3 tv = s.tangent.xyz - n * dot(n, s.tangent.xyz);
    float tlen = length(tv);
    if (s.tangent.w != 0.0 && tlen > 1e-12) {
        t = (s.front_face ? 1.0 : -1.0) * tv / tlen;
        b = (s.front_face ? 1.0 : -1.0) * s.tangent.w * cross(n, t);
    } else if (!triangle_tangent_frame(s, r, n, t, b)) {
        return n;
    }
    vec3 m = sample_texture_lod(r, texture_coordinate(r, s.texcoords), texture_lod(r, s)).rgb * 2.0 - 1.0;
    m.xy *= r.transform_u.w; // normalTexture.scale
    vec3 mapped = t * m.x + b * m.y + n * m.z;
    float len = length(mapped);
    // A mapped normal below the geometric surface would shade the hidden side: keep the interpolated one.
    if (!(len > 0.0) || dot(mapped, s.geometric_normal) <= 0.0)
        return n;
    return mapped / len;
}

// The material at a hit with its textures applied: baseColor (sRGB, decoded on the host) multiplies
// base_color and alpha; metallicRoughness's B multiplies metallic and G roughness; emissive multiplies the
// emitted radiance; transmissionTexture's R multiplies the transmission factor; and the classic terms are
// derived again from the result. A normal texture replaces
// s.shading_normal. Occlusion is not applied (a ray tracer computes occlusion). Materials without textures
// come back exactly as stored.
Material material_at(inout Surface s)
{
    Material m = load_material(s.material);
    if (!rs_textures)
        return m;
    uvec4 t = m.textures;
    uint n = uint(texture_records.length());
    if (t.x < n)
        m.base_color *= sample_material_texture(t.x, s);
    if (t.y < n) {
        vec4 mr = sample_material_texture(t.y, s);
        m.pbr.x *= mr.b;
        m.pbr.y *= mr.g;
    }
    if (t.w < n)
        m.emission.rgb *= sample_material_texture(t.w, s).rgb;
    uint transmission = m.clearcoat_textures.w; // KHR_materials_transmission: R multiplies the factor
    if (transmission < n)
        m.pbr.w *= sample_material_texture(transmission, s).r;
    if (t.z < n)
        s.shading_normal = normal_mapped(s, t.z);
    if (t.x < n || t.y < n || transmission < n)
        derive_classic_terms(m);
    return m;
}

#endif
