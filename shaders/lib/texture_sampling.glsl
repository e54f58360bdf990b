// Filtered lookups in the packed texel buffer (shared/texture_layout.h, docs/textures.md), for the material
// at a hit (lib/textures.glsl) and the alpha test during traversal (lib/hit_filter.glsl).
//
// Filtering within a level: bilinear between the four texels around the sample point (texel centres at
// (i + 1/2) / size, as OpenGL's GL_LINEAR), or the texel the point lies in for magFilter NEAREST; wrap modes
// per axis. Between levels: linear in the level of detail (trilinear, OpenGL 4.6, 8.14.2's
// LINEAR_MIPMAP_LINEAR). A level of detail <= 0 is magnification: level 0 with the sampler's magFilter.
//
// Built with RS_BINDLESS_TEXTURES (the *_bindless shaders, cmake/EmbedShaders.cmake), the same functions read
// an array of combined image samplers instead (render/bindless_textures.h): TextureRecord::image.x is then
// the element, the image holds the same levels, and its sampler the same wrap modes and magFilter with
// LINEAR_MIPMAP_LINEAR minification, so textureLod at the same level of detail filters as the code below
// (Vulkan 1.3, 16.5.7 "Scale Factor Operation, LOD Operation and Image Level(s) Selection": lambda <= 0 is
// magnification with magFilter, above it trilinear between levels floor(lambda) and floor(lambda) + 1, clamped
// to the last level), up to the hardware's filter weight precision (docs/textures.md).
#ifndef RAYSTACK_LIB_TEXTURE_SAMPLING_GLSL
#define RAYSTACK_LIB_TEXTURE_SAMPLING_GLSL

#include "lib/bindings.glsl"

#ifdef RS_BINDLESS_TEXTURES
#extension GL_EXT_nonuniform_qualifier : require
layout(set = 1, binding = 0) uniform sampler2D texture_images[];
#endif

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

uint texture_level_count(TextureRecord r)
{
    return clamp((r.image.w >> RS_TEXTURE_LEVELS_SHIFT) & RS_TEXTURE_LEVELS_MASK, 1u, RS_TEXTURE_MAX_LEVELS);
}

// One mip level: its first texel and its size (the rule of shared/texture_layout.h).
struct TextureLevel {
    uint first;
    uint width;
    uint height;
};

TextureLevel texture_level(TextureRecord r, uint level)
{
    TextureLevel l = TextureLevel(r.image.x, r.image.y, r.image.z);
    for (uint k = 0u; k < level; ++k) {
        l.first += l.width * l.height;
        l.width = max(l.width >> 1u, 1u);
        l.height = max(l.height >> 1u, 1u);
    }
    return l;
}

vec4 texel(TextureLevel l, uint bits, int x, int y)
{
    x = wrap_texel(x, int(l.width), (bits >> RS_TEXTURE_WRAP_S_SHIFT) & 3u);
    y = wrap_texel(y, int(l.height), (bits >> RS_TEXTURE_WRAP_T_SHIFT) & 3u);
    return unpackUnorm4x8(texels[l.first + uint(y) * l.width + uint(x)]);
}

// The texture coordinate a record reads: its TEXCOORD set through its KHR_texture_transform.
vec2 texture_coordinate(TextureRecord r, vec4 texcoords)
{
    vec3 uv1 = vec3((r.image.w & RS_TEXTURE_TEXCOORD_1) != 0u ? texcoords.zw : texcoords.xy, 1.0);
    return vec2(dot(r.transform_u.xyz, uv1), dot(r.transform_v.xyz, uv1));
}

// The value of one level at texture coordinate st: bilinear, or the containing texel when `nearest`.
vec4 sample_level(TextureRecord r, uint level, vec2 st, bool nearest)
{
    TextureLevel l = texture_level(r, level);
    // Far outside [0, 1] floats no longer resolve texels; the bound also keeps int() defined for inf/NaN.
    vec2 x = clamp(st * vec2(l.width, l.height), vec2(-1e7), vec2(1e7));
    if (!(x.x == x.x) || !(x.y == x.y))
        x = vec2(0.0);
    uint bits = r.image.w;
    if (nearest)
        return texel(l, bits, int(floor(x.x)), int(floor(x.y)));
    x -= 0.5;
    vec2 base = floor(x);
    vec2 f = x - base;
    int x0 = int(base.x), y0 = int(base.y);
    return mix(mix(texel(l, bits, x0, y0), texel(l, bits, x0 + 1, y0), f.x),
               mix(texel(l, bits, x0, y0 + 1), texel(l, bits, x0 + 1, y0 + 1), f.x), f.y);
}

#ifdef RS_BINDLESS_TEXTURES

// The element may differ between invocations of a subgroup: nonuniformEXT (GL_EXT_nonuniform_qualifier).
vec4 bindless_lookup(TextureRecord r, vec2 st, float lod)
{
    if (!(st.x == st.x) || !(st.y == st.y))
        st = vec2(0.0); // as the buffer path: a NaN coordinate reads texel (0, 0)'s neighbourhood, not garbage
    return textureLod(texture_images[nonuniformEXT(r.image.x)], st, lod > 0.0 ? lod : 0.0);
}

vec4 sample_texture_at(TextureRecord r, vec2 st) { return bindless_lookup(r, st, 0.0); }

vec4 sample_texture_lod(TextureRecord r, vec2 st, float lod) { return bindless_lookup(r, st, lod); }

#else

// Level 0 with the sampler's magFilter: what a texture shows close up.
vec4 sample_texture_at(TextureRecord r, vec2 st)
{
    return sample_level(r, 0u, st, (r.image.w & RS_TEXTURE_NEAREST) != 0u);
}

// At level of detail `lod` (log2 of the footprint in level-0 texels): level 0 as magnified up to 0, then
// trilinear between the two nearest levels, clamped to the last one.
vec4 sample_texture_lod(TextureRecord r, vec2 st, float lod)
{
    if (!(lod > 0.0))
        return sample_texture_at(r, st);
    float last = float(texture_level_count(r) - 1u);
    float level = min(lod, last);
    uint l0 = uint(floor(level));
    float f = level - float(l0);
    vec4 a = sample_level(r, l0, st, false);
    if (!(f > 0.0))
        return a;
    return mix(a, sample_level(r, l0 + 1u, st, false), f);
}

#endif // RS_BINDLESS_TEXTURES

// Record `index` at level 0, at the interpolated texture coordinates of a hit.
vec4 sample_texture(uint index, vec4 texcoords)
{
    TextureRecord r = texture_records[index];
    return sample_texture_at(r, texture_coordinate(r, texcoords));
}

#endif
