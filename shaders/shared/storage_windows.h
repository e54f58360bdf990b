// Arrays larger than one descriptor can address (maxStorageBufferRange: 128 MiB on lavapipe, 4 GiB on most
// GPUs) are bound as windows: the same VkBuffer through RS_STORAGE_WINDOWS descriptors of one binding,
// descriptor w covering elements [w << shift, (w + 1) << shift). Element i is element i & mask of window
// i >> shift, so the shader picks the window with a shift and a mask and every index into the descriptor
// array is a compile-time constant: core Vulkan 1.2, without descriptor indexing (which Mesa 22.3 lacks)
// or non-uniform indexing of descriptor arrays. The windowed arrays are the per-node and per-primitive
// ones (WideBvhNode[], Triangle[], TriangleShading[], TriangleTexcoords[]); lib/storage_windows.glsl reads
// them and host/render/storage_windows.h binds them. Valid C++ and GLSL like shared/layout.h.
//
// Uniform arrays: where the nodes and triangles fit one window and a uniform buffer
// (maxUniformBufferRange: 64 KiB on lavapipe, a few hundred nodes and a thousand triangles) on a CPU
// device, they are bound a second time as uniform buffers and the traversal reads them there. llvmpipe
// loads a storage buffer whose address differs between lanes lane by lane, each element a bounds check and
// a branch (Mesa 22.3; 28 such loops for one 112-byte node), but gathers from a uniform buffer with vector
// gathers: the path tracer's samples/s on the shared Cornell box rose 1.35x on Mesa 22.3 and 1.38x on Mesa 25,
// on the project's Cornell box 1.27x and 1.22x (docs/benchmarks.md, 2026-12-22). GPUs keep storage buffers: their uniform buffers are made for addresses
// the same across a subgroup and serialise divergent ones.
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
RS_CONST(uint, RS_SPEC_UNIFORM_ARRAYS, RS_SPEC_COUNT + 3u);         // bool: nodes and triangles read as uniform buffers
RS_CONST(uint, RS_SPEC_UNIFORM_NODE_COUNT, RS_SPEC_COUNT + 4u);     // WideBvhNodes in that uniform block (>= 1)
RS_CONST(uint, RS_SPEC_UNIFORM_TRIANGLE_COUNT, RS_SPEC_COUNT + 5u); // Triangles in that uniform block (>= 1)
RS_CONST(uint, RS_SPEC_TEXEL_ARRAYS, RS_SPEC_COUNT + 6u);           // bool: nodes and triangles read as texel buffers
RS_CONST(uint, RS_SPEC_WINDOWS_END, RS_SPEC_COUNT + 7u);            // one past the last of these IDs
// 16-byte texels per record in the texel-buffer reading of the arrays.
RS_CONST(uint, RS_NODE_TEXELS, 7u);
RS_CONST(uint, RS_TRIANGLE_TEXELS, 3u);

#ifdef __cplusplus
static_assert(RS_STORAGE_WINDOWS == 4, "lib/storage_windows.glsl has one branch per window");
static_assert(sizeof(WideBvhNode) == 16 * RS_NODE_TEXELS && sizeof(Triangle) == 16 * RS_TRIANGLE_TEXELS);
} // namespace rs::gpu
#endif
#endif
