// Texture lookups from the packed texel buffer (shared/texture_layout.h, docs/textures.md) and the material
// at a hit with its textures applied (glTF 2.0, 3.9.2 to 3.9.5).
//
// Filtering: bilinear between the four texels around the sample point (texel centres at (i + 1/2) / size,
// as OpenGL's GL_LINEAR), or the texel the point lies in for magFilter NEAREST; wrap modes per axis. There
// are no mip levels yet, so minified textures alias (docs/textures.md).
#ifndef RAYSTACK_LIB_TEXTURES_GLSL
#define RAYSTACK_LIB_TEXTURES_GLSL

#include "lib/surface.glsl"

// A texel index i on an axis of n texels under a wrap mode (3.8.4.2; OpenGL 4.6, 8.14.2).
int wrap_texel(int i, int n, uint mode)
{
    if (mode == RS_TEXTURE_WRAP_CLAMP)
        return clamp(i, 0, n - 1);
    if (mode == RS_TEXTURE_WRAP_MIRROR) {
        int period = 2 * n;
        int m = ((i % period) + period) % period;
        return m < n ? m : period - 1 - m;
    }
    return ((i % n) + n) % n;
}

vec4 texel(TextureRecord r, int x, int y)
{
    int w = int(r.image.y), h = int(r.image.z);
    x = wrap_texel(x, w, (r.image.w >> RS_TEXTURE_WRAP_S_SHIFT) & 3u);
    y = wrap_texel(y, h, (r.image.w >> RS_TEXTURE_WRAP_T_SHIFT) & 3u);
    return unpackUnorm4x8(texels[r.image.x + uint(y) * r.image.y + uint(x)]);
}

// The texture coordinate a record reads: its TEXCOORD set through its KHR_texture_transform.
vec2 texture_coordinate(TextureRecord r, vec4 texcoords)
{
    vec3 uv1 = vec3((r.image.w & RS_TEXTURE_TEXCOORD_1) != 0u ? texcoords.zw : texcoords.xy, 1.0);
    return vec2(dot(r.transform_u.xyz, uv1), dot(r.transform_v.xyz, uv1));
}

// The filtered value of texture record `index` at texture coordinate st (after the transform).
vec4 sample_texture_at(TextureRecord r, vec2 st)
{
    vec2 size = vec2(r.image.yz);
    // Far outside [0, 1] floats no longer resolve texels; the bound also keeps int() defined for inf/NaN.
    vec2 x = clamp(st * size, vec2(-1e7), vec2(1e7));
    if (!(x.x == x.x) || !(x.y == x.y))
        x = vec2(0.0);
    if ((r.image.w & RS_TEXTURE_NEAREST) != 0u)
        return texel(r, int(floor(x.x)), int(floor(x.y)));
    x -= 0.5;
    vec2 base = floor(x);
    vec2 f = x - base;
    int x0 = int(base.x), y0 = int(base.y);
    return mix(mix(texel(r, x0, y0), texel(r, x0 + 1, y0), f.x), mix(texel(r, x0, y0 + 1), texel(r, x0 + 1, y0 + 1), f.x), f.y);
}

vec4 sample_texture(uint index, vec4 texcoords)
{
    TextureRecord r = texture_records[index];
    return sample_texture_at(r, texture_coordinate(r, texcoords));
}

// The Phong and Whitted terms of a glTF material from its (textured) parameters: the same mapping as
// host/scene/material.cpp's to_gpu_material (host/scene/material.h explains it; its constants
// ambient_fraction 0.05, max_phong_exponent 10000, min_glossy_exponent 4), for materials that have
// textures. Keep the two in step.
float phong_exponent_of(float roughness)
{
    float r = clamp(roughness, 0.0, 1.0);
    float alpha2 = r * r * r * r;
    if (alpha2 <= 2.0 / (10000.0 + 2.0))
        return 10000.0;
    return clamp(2.0 / alpha2 - 2.0, 1.0, 10000.0);
}

void derive_classic_terms(inout Material m)
{
    vec3 base = clamp(m.base_color.rgb, 0.0, 1.0);
    float metallic = clamp(m.pbr.x, 0.0, 1.0);
    float specular = m.pbr.z, transmission = m.pbr.w, ior = m.transmission.w;
    float f0 = ((ior - 1.0) / (ior + 1.0)) * ((ior - 1.0) / (ior + 1.0));
    vec3 f0d = min(f0 * m.specular_color.rgb, vec3(1.0));
    float layer = specular * max(f0d.r, max(f0d.g, f0d.b));
    vec3 ks = mix(specular * f0d, base, metallic);
    vec3 kd = base * (1.0 - metallic) * (1.0 - transmission) * (1.0 - layer);
    float q = phong_exponent_of(m.pbr.y);
    m.ambient.rgb = 0.05 * min(kd + ks, vec3(1.0));
    m.diffuse = vec4(kd, q);
    m.specular.rgb = ks;
    float lobe = q >= 10000.0 ? 0.0 : q;
    float reflects = q >= 4.0 ? 1.0 : 0.0;
    if (metallic > 0.0) {
        m.reflection = vec4(reflects * ks, lobe);
        m.transmission.rgb = vec3(0.0);
        m.flags.x &= ~RS_MATERIAL_FRESNEL;
    } else {
        m.reflection = vec4(reflects * specular * m.specular_color.rgb, lobe);
        m.transmission.rgb = transmission * base;
        m.flags.x |= RS_MATERIAL_FRESNEL;
    }
}

// Tangent-space normal mapping (3.9.3) with a per-triangle tangent frame from the derivatives of the
// texture coordinates the normal texture reads (Lengyel, "Computing Tangent Space Basis Vectors for an
// Arbitrary Mesh", 2001): T = dp/ds, and B = cross(N, T) times the handedness of (dp/ds, -dp/dt), since
// glTF's t grows downwards in the image while the map's green axis points up. The vertex TANGENT attribute
// is not used yet and the frame is not MikkTSpace's per-vertex one (docs/textures.md).
vec3 normal_mapped(Surface s, uint index)
{
    TextureRecord r = texture_records[index];
    Triangle tri = triangles[s.primitive];
    TriangleTexcoords tc = texcoords[s.primitive];
    vec2 st0 = texture_coordinate(r, tc.t0), st1 = texture_coordinate(r, tc.t1), st2 = texture_coordinate(r, tc.t2);
    vec3 dp1 = tri.v1 - tri.v0, dp2 = tri.v2 - tri.v0;
    vec2 d1 = st1 - st0, d2 = st2 - st0;
    float det = d1.x * d2.y - d1.y * d2.x;
    vec3 n = s.shading_normal;
    if (!(abs(det) > 1e-20))
        return n;
    vec3 dpds = (dp1 * d2.y - dp2 * d1.y) / det;
    vec3 dpdt = (dp2 * d1.x - dp1 * d2.x) / det;
    vec3 t = dpds - n * dot(n, dpds);
    float len = length(t);
    if (!(len > 0.0))
        return n;
    t /= len;
    vec3 b = cross(n, t);
    if (dot(b, -dpdt) < 0.0)
        b = -b;
    vec3 m = sample_texture_at(r, texture_coordinate(r, s.texcoords)).rgb * 2.0 - 1.0;
    m.xy *= r.transform_u.w; // normalTexture.scale
    vec3 mapped = t * m.x + b * m.y + n * m.z;
    len = length(mapped);
    // A mapped normal below the geometric surface would shade the hidden side: keep the interpolated one.
    if (!(len > 0.0) || dot(mapped, s.geometric_normal) <= 0.0)
        return n;
    return mapped / len;
}

// The material at a hit with its textures applied: baseColor (sRGB, decoded on the host) multiplies
// base_color and alpha; metallicRoughness's B multiplies metallic and G roughness; emissive multiplies the
// emitted radiance; and the classic terms are derived again from the result. A normal texture replaces
// s.shading_normal. Occlusion is not applied (a ray tracer computes occlusion). Materials without textures
// come back exactly as stored.
Material material_at(inout Surface s)
{
    Material m = materials[s.material];
    uvec4 t = m.textures;
    uint n = uint(texture_records.length());
    if (t.x < n)
        m.base_color *= sample_texture(t.x, s.texcoords);
    if (t.y < n) {
        vec4 mr = sample_texture(t.y, s.texcoords);
        m.pbr.x *= mr.b;
        m.pbr.y *= mr.g;
    }
    if (t.w < n)
        m.emission.rgb *= sample_texture(t.w, s.texcoords).rgb;
    if (t.z < n)
        s.shading_normal = normal_mapped(s, t.z);
    if (t.x < n || t.y < n)
        derive_classic_terms(m);
    return m;
}

#endif
