// Textures without descriptor indexing (Mesa 22.3's lavapipe has none): every texture's texels live in one
// storage buffer, and a table of records says where each one starts and how it is sampled (docs/textures.md).
// Built by host/packed/texture_packing.cpp, read by shaders/lib/textures.glsl.
//
// Buffers:
//   RS_BINDING_TEXTURES  TextureRecord[]: one per texture reference of a material (a glTF textureInfo: an
//                        image with its sampler, texCoord set and KHR_texture_transform), indexed by
//                        Material::textures.
//   RS_BINDING_TEXELS    uint[]: RGBA8 texels, 4 bytes each, R in the low byte, rows top to bottom (glTF's
//                        (0, 0) is the image's top-left corner, 3.8.4.1). Colours are linear: sRGB images
//                        (baseColor, emissive) were decoded to linear on the host before being quantised.
//   RS_BINDING_TEXCOORDS TriangleTexcoords[], in the leaf order of Triangle[].
#ifndef RAYSTACK_SHADERS_SHARED_TEXTURE_LAYOUT_H
#define RAYSTACK_SHADERS_SHARED_TEXTURE_LAYOUT_H

#include "shared/lang.h"

#ifdef __cplusplus
#include <cstddef>
namespace rs::gpu {
#endif

RS_CONST(uint, RS_TEXTURE_NONE, 0xFFFFFFFFu); // a Material::textures entry without a texture

// TextureRecord::image.w bits.
RS_CONST(uint, RS_TEXTURE_WRAP_REPEAT, 0u); // wrap modes (glTF sampler wrapS / wrapT, 3.8.4.2)
RS_CONST(uint, RS_TEXTURE_WRAP_CLAMP, 1u);
RS_CONST(uint, RS_TEXTURE_WRAP_MIRROR, 2u);
RS_CONST(uint, RS_TEXTURE_WRAP_S_SHIFT, 0u); // 2 bits each
RS_CONST(uint, RS_TEXTURE_WRAP_T_SHIFT, 2u);
RS_CONST(uint, RS_TEXTURE_NEAREST, 16u);     // magFilter NEAREST: no bilinear interpolation
RS_CONST(uint, RS_TEXTURE_TEXCOORD_1, 32u);  // read TEXCOORD_1 instead of TEXCOORD_0
RS_CONST(uint, RS_TEXTURE_LEVELS_SHIFT, 8u);  // bits 8..12: the number of mip levels (0 reads as 1)
RS_CONST(uint, RS_TEXTURE_LEVELS_MASK, 31u);
RS_CONST(uint, RS_TEXTURE_MAX_LEVELS, 16u);  // enough for 32768 texels a side

// Mip levels (docs/textures.md): level k of a w x h texture has max(1, w >> k) x max(1, h >> k) texels (as
// OpenGL 4.6, 8.14.3) and follows levels 0 .. k-1 directly in the texel buffer, so that a record needs only
// the first texel of level 0, the size of level 0 and the number of levels. The chain goes down to 1 x 1, or
// to RS_TEXTURE_MAX_LEVELS levels.

// One texture reference, 48 bytes. The texture coordinate looked up is
//   (s, t) = (dot(transform_u.xyz, vec3(uv, 1)), dot(transform_v.xyz, vec3(uv, 1)))
// with uv the interpolated TEXCOORD_n: KHR_texture_transform's T * R * S as the two rows of a 2x3 matrix
// (identity without the extension).
struct TextureRecord {
    uvec4 image;           // x: index of level 0's first texel in the texel buffer (on the bindless path,
                           // render/bindless_textures.h: the element of the image array); y: width; z: height (of level 0);
                           // w: RS_TEXTURE_* bits and the level count
    vec4 transform_u; // xyz: first row of the transform; w: normalTexture.scale
    vec4 transform_v; // xyz: second row; w unused
};

// Texture coordinates of a triangle's three vertices, 48 bytes: xy TEXCOORD_0, zw TEXCOORD_1 (0 when the
// mesh has none).
struct TriangleTexcoords {
    vec4 t0;
    vec4 t1;
    vec4 t2;
};

#ifdef __cplusplus
static_assert(sizeof(TextureRecord) == 48 && offsetof(TextureRecord, transform_u) == 16 &&
              offsetof(TextureRecord, transform_v) == 32);
static_assert(sizeof(TriangleTexcoords) == 48 && offsetof(TriangleTexcoords, t2) == 32);
} // namespace rs::gpu
#endif
#endif
