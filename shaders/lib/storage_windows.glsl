// The per-node and per-primitive arrays (WideBvhNode[], Triangle[], TriangleShading[], TriangleTexcoords[]),
// each bound as RS_STORAGE_WINDOWS windows of one buffer (shared/storage_windows.h), and the one accessor
// per array that every shader reads them through: load_node, load_triangle, load_shading, load_texcoords.
// A scene whose arrays all fit one window (the host sets RS_SPEC_WINDOWED false) gets a kernel whose
// accessors are the single direct load they replace; only larger scenes pay for choosing a window.
#ifndef RAYSTACK_LIB_STORAGE_WINDOWS_GLSL
#define RAYSTACK_LIB_STORAGE_WINDOWS_GLSL

#include "shared/layout.h"
#include "shared/storage_windows.h"
#include "shared/texture_layout.h"

// Off by default: a kernel the host does not specialise reads window 0 only, right for every scene that
// fits one descriptor. The shifts matter only when windowed (the host's values, from the device's limit).
layout(constant_id = RS_SPEC_WINDOWED) const bool rs_windowed = false;
layout(constant_id = RS_SPEC_NODE_WINDOW_SHIFT) const uint rs_node_window_shift = 22u;
layout(constant_id = RS_SPEC_PRIMITIVE_WINDOW_SHIFT) const uint rs_primitive_window_shift = 21u;

layout(std430, set = 0, binding = RS_BINDING_NODES) readonly buffer NodeBlock { WideBvhNode nodes[]; }
node_windows[RS_STORAGE_WINDOWS];
layout(std430, set = 0, binding = RS_BINDING_TRIANGLES) readonly buffer TriangleBlock { Triangle triangles[]; }
triangle_windows[RS_STORAGE_WINDOWS];
layout(std430, set = 0, binding = RS_BINDING_SHADING) readonly buffer ShadingBlock { TriangleShading shading[]; }
shading_windows[RS_STORAGE_WINDOWS];
layout(std430, set = 0, binding = RS_BINDING_TEXCOORDS) readonly buffer TexcoordBlock { TriangleTexcoords texcoords[]; }
texcoord_windows[RS_STORAGE_WINDOWS];

// The nodes and triangles again as uniform texel buffers of RGBA32UI texels, RS_NODE_TEXELS per node and
// RS_TRIANGLE_TEXELS per triangle: read instead of the windows where RS_SPEC_TEXEL_ARRAYS is set
// (shared/storage_windows.h, "Texel arrays").
// Declared as textures without a sampler (GL_EXT_samplerless_texture_functions): a sampled image of buffer
// dimension is invalid SPIR-V from version 1.6 on (the SPIR-V spec, OpTypeSampledImage), and texelFetch
// needs no sampler.
#extension GL_EXT_samplerless_texture_functions : require
layout(constant_id = RS_SPEC_TEXEL_ARRAYS) const bool rs_texel_arrays = false;
layout(set = 0, binding = RS_BINDING_NODES_TEXELS) uniform utextureBuffer node_texels;
layout(set = 0, binding = RS_BINDING_TRIANGLES_TEXELS) uniform utextureBuffer triangle_texels;

// The records' members texel by texel, in the order shared/storage_windows.h asserts on the host.
WideBvhNode node_from_texels(uint i)
{
    const int t = int(i * RS_NODE_TEXELS);
    WideBvhNode n;
    n.lo_x = uintBitsToFloat(texelFetch(node_texels, t));
    n.hi_x = uintBitsToFloat(texelFetch(node_texels, t + 1));
    n.lo_y = uintBitsToFloat(texelFetch(node_texels, t + 2));
    n.hi_y = uintBitsToFloat(texelFetch(node_texels, t + 3));
    n.lo_z = uintBitsToFloat(texelFetch(node_texels, t + 4));
    n.hi_z = uintBitsToFloat(texelFetch(node_texels, t + 5));
    n.child = texelFetch(node_texels, t + 6);
    return n;
}

Triangle triangle_from_texels(uint i)
{
    const int t = int(i * RS_TRIANGLE_TEXELS);
    const uvec4 a = texelFetch(triangle_texels, t), b = texelFetch(triangle_texels, t + 1),
                c = texelFetch(triangle_texels, t + 2);
    Triangle tri;
    tri.v0 = uintBitsToFloat(a.xyz);
    tri.material = a.w;
    tri.v1 = uintBitsToFloat(b.xyz);
    tri.source = b.w;
    tri.v2 = uintBitsToFloat(c.xyz);
    tri.flags = c.w;
    return tri;
}

// The window of element i is not uniform (neighbouring rays visit different nodes), so it selects among
// constant indices rather than indexing the descriptor array, which would need
// shaderStorageBufferArrayNonUniformIndexing (descriptor indexing). One branch per window.
#define RS_WINDOWED_LOAD(windows, member, i, shift)                                                          \
    if (!rs_windowed)                                                                                         \
        return windows[0].member[i];                                                                          \
    uint w = (i) >> (shift);                                                                                  \
    uint j = (i) & ((1u << (shift)) - 1u);                                                                    \
    if (w == 0u)                                                                                              \
        return windows[0].member[j];                                                                          \
    if (w == 1u)                                                                                              \
        return windows[1].member[j];                                                                          \
    if (w == 2u)                                                                                              \
        return windows[2].member[j];                                                                          \
    return windows[3].member[j];

WideBvhNode load_node(uint i)
{
    if (rs_texel_arrays)
        return node_from_texels(i);
    RS_WINDOWED_LOAD(node_windows, nodes, i, rs_node_window_shift)
}
Triangle load_triangle(uint i)
{
    if (rs_texel_arrays)
        return triangle_from_texels(i);
    RS_WINDOWED_LOAD(triangle_windows, triangles, i, rs_primitive_window_shift)
}
TriangleShading load_shading(uint i) { RS_WINDOWED_LOAD(shading_windows, shading, i, rs_primitive_window_shift) }
TriangleTexcoords load_texcoords(uint i) { RS_WINDOWED_LOAD(texcoord_windows, texcoords, i, rs_primitive_window_shift) }

#undef RS_WINDOWED_LOAD

#endif
