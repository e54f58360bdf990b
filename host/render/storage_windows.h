// Binding arrays larger than one storage-buffer descriptor can address (maxStorageBufferRange: 128 MiB on
// lavapipe) as RS_STORAGE_WINDOWS windows of the same buffer (shared/storage_windows.h explains the
// scheme, lib/storage_windows.glsl reads them): BVH nodes, triangles, shading normals and texture
// coordinates, which grow with the scene (a 4M-triangle soup needs ~190 MB of triangles and ~50 MB of
// 4-wide nodes). Every other array stays below one window or is refused with a DeviceLimitError.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "gpu/buffer.h"
#include "gpu/buffer_view.h"
#include "gpu/compute_pipeline.h"
#include "gpu/vulkan_context.h"

namespace rs {

// Caps on the windows below the device's maxStorageBufferRange, in bytes per window (0: no cap), so that tests
// see a small scene span several windows of each array; and whether the texel arrays may be used.
struct StorageWindowCaps {
    std::uint64_t node_bytes = 0;
    std::uint64_t primitive_bytes = 0;
    bool texel_arrays = true; // false: never (tests)
};

struct StorageWindows {
    std::uint32_t node_shift = 0;      // log2 of the WideBvhNodes per window
    std::uint32_t primitive_shift = 0; // log2 of the primitives per window (Triangle, TriangleShading, TriangleTexcoords)
    bool windowed = false;             // some array spans more than one window
    // The nodes, triangles, materials and emitters are read as uniform texel buffers (shared/storage_windows.h,
    // "Texel arrays"): a CPU device, and every one of those arrays within maxTexelBufferElements.
    bool texel_arrays = false;
};

// The kernel's specialization constants: traversal_specialization's values (IDs 0 .. RS_SPEC_COUNT - 1,
// host/packed/packed_scene.h) followed by the windows' (RS_SPEC_WINDOWED .. RS_SPEC_WINDOWS_END - 1).
std::vector<std::uint32_t> specialization_with(std::vector<std::uint32_t> traversal, const StorageWindows& windows);

// The windows for `nodes` WideBvhNodes and `primitives` primitives on this device: each window the largest
// power-of-two count of elements within the device's maxStorageBufferRange, or within the array's cap when
// that is not 0 (tests force small windows so that a small scene spans several). Throws DeviceLimitError
// (render/renderer.h) naming the array, the scene's size and the limit when an array needs more than
// RS_STORAGE_WINDOWS windows or is over the device's maxMemoryAllocationSize or device-local memory.
// `materials` counts only towards the texel arrays' limit (the materials are never windowed); the emitters, at
// most one per primitive and one texel each, always fit where the triangles do.
StorageWindows plan_storage_windows(const VulkanContext& context, std::uint64_t nodes, std::uint64_t primitives,
                                    StorageWindowCaps caps = {}, std::uint64_t materials = 0);

// Binds a buffer of elements of `element_bytes` (WideBvhNode: windows.node_shift; the primitive arrays:
// windows.primitive_shift) to the RS_STORAGE_WINDOWS descriptors of `binding`. Windows past the end of
// the buffer repeat the first (valid, never read).
void bind_storage_windows(ComputePipeline& pipeline, std::uint32_t binding, const Buffer& buffer,
                          std::size_t element_bytes, std::uint32_t shift);

// Descriptor counts per binding for ComputePipeline: RS_STORAGE_WINDOWS at the four windowed bindings of
// shared/layout.h, 1 elsewhere, for a set of `binding_count` bindings.
std::vector<std::uint32_t> storage_window_descriptor_counts(std::uint32_t binding_count);

// Descriptor types for a set of `binding_count` bindings that includes shared/layout.h's: storage buffers
// (the frame's constants included: lib/bindings.glsl says why), but for the texel arrays' uniform texel buffers.
std::vector<VkDescriptorType> scene_descriptor_types(std::uint32_t binding_count);

// The arrays that may be read as texels (shared/storage_windows.h, "Texel arrays").
struct SceneArrays {
    const Buffer& nodes;
    const Buffer& triangles;
    const Buffer& materials;
    const Buffer& emitters;
};
// Their texel-buffer views; they must outlive the pipeline's use of its descriptors.
struct SceneArrayViews {
    BufferView nodes;
    BufferView triangles;
    BufferView materials;
    BufferView emitters;
};
// Binds the arrays: the storage bindings (the nodes' and triangles' windows) and the texel-array bindings
// (views of the whole arrays where windows.texel_arrays is set, else a stand-in texel of the same buffers
// that is never read). The buffers need the uniform-texel usage besides the storage bit (scene_array_usage).
[[nodiscard]] SceneArrayViews bind_scene_arrays(const VulkanContext& context, ComputePipeline& pipeline,
                                                const StorageWindows& windows, const SceneArrays& arrays);
inline constexpr VkBufferUsageFlags scene_array_usage =
    VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT;
// The texel-array bindings count against the device's sampled images per shader (Vulkan spec,
// maxPerStageDescriptorSampledImages), which bindless textures share.
inline constexpr std::uint32_t scene_texel_descriptors = 4;

} // namespace rs
