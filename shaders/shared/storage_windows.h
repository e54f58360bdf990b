// Arrays larger than one descriptor can address (maxStorageBufferRange: 128 MiB on lavapipe, 4 GiB on most
// GPUs) are bound as windows: the same VkBuffer through RS_STORAGE_WINDOWS descriptors of one binding,
// descriptor w covering elements [w << shift, (w + 1) << shift). Element i is element i & mask of window
// i >> shift, so the shader picks the window with a shift and a mask and every index into the descriptor
// array is a compile-time constant: core Vulkan 1.2, without descriptor indexing (which Mesa 22.3 lacks)
// or non-uniform indexing of descriptor arrays. The windowed arrays are the per-node and per-primitive
// ones (WideBvhNode[], Triangle[], TriangleShading[], TriangleTexcoords[]); lib/storage_windows.glsl reads
// them and host/render/storage_windows.h binds them. Valid C++ and GLSL like shared/layout.h.
//
// Texel arrays: on a CPU device the nodes and triangles are bound a second time, as uniform texel buffers of
// RGBA32UI texels (RS_NODE_TEXELS per node, RS_TRIANGLE_TEXELS per triangle, the records' own bytes), and
// the traversal reads them with texelFetch; so are the materials and emitters, which the integrators read
// at every hit (lib/bindings.glsl). llvmpipe loads a storage buffer whose address differs between
// lanes lane by lane, each element a bounds check and a branch (Mesa 22.3; 28 such loops for one 112-byte
// node), but fetches texels with vector gathers. One view spans the whole array (maxTexelBufferElements:
// 2^27 on lavapipe), so windowed scenes read texels too. Measured (docs/benchmarks.md, 2026-12-22, second
// session): 2-3x the incoherent rays/s of a 4M-triangle soup on Mesa 22.3 and 1.4x on Mesa 25, and 1.2-1.3x
// the path tracer's samples/s on the Cornell box over the uniform buffers these replaced; the materials and
// emitters as texels, with the frame read once per invocation, 1.3-1.5x the path tracer's samples/s on the
// shared Cornell box again (2026-12-25, second session). GPUs keep storage
// buffers, which their memory paths serve as they are.
#ifndef RAYSTACK_SHADERS_SHARED_STORAGE_WINDOWS_H
#define RAYSTACK_SHADERS_SHARED_STORAGE_WINDOWS_H

#include "shared/lang.h"
#include "shared/layout.h"

#ifdef __cplusplus
namespace rs::gpu {
#endif

// Descriptors per windowed binding (lib/storage_windows.glsl has one branch per window): with lavapipe's
// 128 MiB, 4 windows hold 4M nodes (2^20 112-byte nodes per window) and 8M primitives (2^21 48-byte records per window).
RS_CONST(uint, RS_STORAGE_WINDOWS, 4u);

// Specialization constant IDs after the traversal's (shared/layout.h), so that one added there moves these
// along; traversal_specialization (host/packed/packed_scene.h) gives their values.
RS_CONST(uint, RS_SPEC_WINDOWED, RS_SPEC_COUNT);                   // bool: some array spans several windows
RS_CONST(uint, RS_SPEC_NODE_WINDOW_SHIFT, RS_SPEC_COUNT + 1u);      // log2 of the WideBvhNodes per window
RS_CONST(uint, RS_SPEC_PRIMITIVE_WINDOW_SHIFT, RS_SPEC_COUNT + 2u); // log2 of the primitives per window
RS_CONST(uint, RS_SPEC_TEXEL_ARRAYS, RS_SPEC_COUNT + 3u);           // bool: nodes, triangles, materials and emitters
                                                                    // read as texel buffers
RS_CONST(uint, RS_SPEC_WINDOWS_END, RS_SPEC_COUNT + 4u);            // one past the last of these IDs
// 16-byte texels per record in the texel-buffer reading of the arrays.
RS_CONST(uint, RS_NODE_TEXELS, 7u);
RS_CONST(uint, RS_TRIANGLE_TEXELS, 3u);
RS_CONST(uint, RS_MATERIAL_TEXELS, 15u);
RS_CONST(uint, RS_EMITTER_TEXELS, 1u);

#ifdef __cplusplus
static_assert(RS_STORAGE_WINDOWS == 4, "lib/storage_windows.glsl has one branch per window");
// lib/storage_windows.glsl's node_from_texels and triangle_from_texels take the members texel by texel in
// this order (the other offsets are shared/layout.h's asserts).
static_assert(sizeof(WideBvhNode) == 16 * RS_NODE_TEXELS && sizeof(Triangle) == 16 * RS_TRIANGLE_TEXELS);
static_assert(offsetof(WideBvhNode, lo_x) == 0 && offsetof(WideBvhNode, hi_x) == 16 && offsetof(WideBvhNode, lo_y) == 32 &&
              offsetof(WideBvhNode, hi_y) == 48 && offsetof(WideBvhNode, lo_z) == 64 && offsetof(WideBvhNode, hi_z) == 80 &&
              offsetof(WideBvhNode, child) == 96);
static_assert(offsetof(Triangle, v0) == 0 && offsetof(Triangle, material) == 12 && offsetof(Triangle, v1) == 16 &&
              offsetof(Triangle, source) == 28 && offsetof(Triangle, v2) == 32 && offsetof(Triangle, flags) == 44);
// lib/bindings.glsl's load_material and load_emitter likewise.
static_assert(sizeof(Material) == 16 * RS_MATERIAL_TEXELS && sizeof(Emitter) == 16 * RS_EMITTER_TEXELS);
static_assert(offsetof(Material, ambient) == 0 && offsetof(Material, diffuse) == 16 && offsetof(Material, specular) == 32 &&
              offsetof(Material, emission) == 48 && offsetof(Material, reflection) == 64 &&
              offsetof(Material, transmission) == 80 && offsetof(Material, base_color) == 96 && offsetof(Material, pbr) == 112 &&
              offsetof(Material, specular_color) == 128 && offsetof(Material, checker) == 144 &&
              offsetof(Material, flags) == 160 && offsetof(Material, textures) == 176 && offsetof(Material, volume) == 192 &&
              offsetof(Material, clearcoat) == 208 && offsetof(Material, clearcoat_textures) == 224);
static_assert(offsetof(Emitter, primitive) == 0 && offsetof(Emitter, cdf) == 4 && offsetof(Emitter, pmf) == 8 &&
              offsetof(Emitter, area) == 12);
} // namespace rs::gpu
#endif
#endif
