#include "render/storage_windows.h"

#include <algorithm>
#include <bit>
#include <cstdio>

#include "gpu/vk_check.h"
#include "render/renderer.h"
#include "shared/layout.h"
#include "shared/storage_windows.h"

namespace rs {

namespace {

std::string mib(std::uint64_t bytes)
{
    char text[32];
    if (bytes < 1024 * 1024)
        std::snprintf(text, sizeof(text), "%.1f KiB", double(bytes) / 1024.0);
    else
        std::snprintf(text, sizeof(text), "%.1f MiB", double(bytes) / (1024.0 * 1024.0));
    return text;
}

constexpr VkFormat kTexelFormat = VK_FORMAT_R32G32B32A32_UINT; // lib/storage_windows.glsl's usamplerBuffer

struct Limits {
    std::uint64_t range = 0;          // maxStorageBufferRange
    std::uint64_t alignment = 0;      // minStorageBufferOffsetAlignment
    std::uint64_t allocation = 0;     // maxMemoryAllocationSize (Vulkan 1.1 core, VkPhysicalDeviceMaintenance3Properties)
    std::uint64_t texel_elements = 0;  // maxTexelBufferElements
    bool texel_format = false;         // RGBA32UI uniform texel buffers (mandatory in Vulkan 1.2, checked anyway)
};

Limits limits_of(const VulkanContext& context)
{
    VkPhysicalDeviceMaintenance3Properties m3{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES};
    VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &m3};
    vkGetPhysicalDeviceProperties2(context.physical_device(), &props);
    const VkPhysicalDeviceLimits& l = props.properties.limits;
    VkFormatProperties format;
    vkGetPhysicalDeviceFormatProperties(context.physical_device(), kTexelFormat, &format);
    return {l.maxStorageBufferRange, std::max<VkDeviceSize>(l.minStorageBufferOffsetAlignment, 1), m3.maxMemoryAllocationSize,
            l.maxTexelBufferElements,
            (format.bufferFeatures & VK_FORMAT_FEATURE_UNIFORM_TEXEL_BUFFER_BIT) != 0};
}

// log2 of the most elements of `element_bytes` a window of at most `bytes` holds, a power of two so that the
// shader splits an index with a shift and a mask; each window's offset, a multiple of the window's bytes,
// must be a multiple of minStorageBufferOffsetAlignment (a power of two, at most 256: Vulkan 1.2, table 53).
std::uint32_t window_shift(std::uint64_t bytes, std::size_t element_bytes, std::uint64_t alignment, const char* what)
{
    const std::uint64_t elements = bytes / element_bytes;
    if (elements == 0)
        throw DeviceLimitError(std::string("a storage window of ") + std::to_string(bytes) + " bytes holds no " + what);
    std::uint32_t shift = std::min<std::uint32_t>(std::uint32_t(std::bit_width(elements) - 1), 31u);
    if (((std::uint64_t(element_bytes) << shift) % alignment) != 0)
        throw DeviceLimitError(std::string("a storage window of 2^") + std::to_string(shift) + " " + what + " is not a multiple of " +
                               "the device's minStorageBufferOffsetAlignment of " + std::to_string(alignment) + " bytes");
    return shift;
}

void check_array(const VulkanContext& context, const Limits& limits, std::uint64_t count, std::size_t element_bytes,
                 std::uint32_t shift, const char* what)
{
    const std::uint64_t bytes = count * element_bytes;
    const std::uint64_t window = std::uint64_t(element_bytes) << shift;
    const std::string scene = std::string("the scene's ") + what + " (" + std::to_string(count) + ") need " + mib(bytes);
    if (count > (std::uint64_t(gpu::RS_STORAGE_WINDOWS) << shift))
        throw DeviceLimitError(scene + ", over " + std::to_string(gpu::RS_STORAGE_WINDOWS) + " storage windows of " + mib(window) +
                               " (the device's maxStorageBufferRange is " + mib(limits.range) + ", " + context.info().name + ")");
    if (limits.allocation > 0 && bytes > limits.allocation)
        throw DeviceLimitError(scene + ", over the device's maxMemoryAllocationSize of " + mib(limits.allocation) + " (" +
                               context.info().name + ")");
    if (context.info().device_local_bytes > 0 && bytes > context.info().device_local_bytes)
        throw DeviceLimitError(scene + ", over the device's " + mib(context.info().device_local_bytes) +
                               " of device-local memory (" + context.info().name + ")");
}

} // namespace

std::vector<std::uint32_t> specialization_with(std::vector<std::uint32_t> traversal, const StorageWindows& windows)
{
    if (traversal.size() != gpu::RS_SPEC_WINDOWED)
        throw GpuError("specialization: " + std::to_string(traversal.size()) + " traversal constants, expected " +
                       std::to_string(gpu::RS_SPEC_WINDOWED));
    traversal.resize(gpu::RS_SPEC_WINDOWS_END, 0u);
    traversal[gpu::RS_SPEC_WINDOWED] = windows.windowed ? 1u : 0u;
    traversal[gpu::RS_SPEC_NODE_WINDOW_SHIFT] = windows.node_shift;
    traversal[gpu::RS_SPEC_PRIMITIVE_WINDOW_SHIFT] = windows.primitive_shift;
    traversal[gpu::RS_SPEC_TEXEL_ARRAYS] = windows.texel_arrays ? 1u : 0u;
    // The while-while loop only over texel arrays, where it was measured (CPU devices, docs/benchmarks.md):
    // through storage buffers Mesa 22.3's lavapipe traced wrong hits with it (Mesa 25's did not).
    if (!windows.texel_arrays)
        traversal[gpu::RS_SPEC_WHILE_WHILE] = 0u;
    return traversal;
}

StorageWindows plan_storage_windows(const VulkanContext& context, std::uint64_t nodes, std::uint64_t primitives,
                                    StorageWindowCaps caps, std::uint64_t materials)
{
    const Limits limits = limits_of(context);
    auto capped = [&](std::uint64_t cap) { return cap > 0 ? std::min(cap, limits.range) : limits.range; };
    StorageWindows w;
    w.node_shift = window_shift(capped(caps.node_bytes), sizeof(gpu::WideBvhNode), limits.alignment, "BVH nodes");
    w.primitive_shift = window_shift(capped(caps.primitive_bytes), sizeof(gpu::Triangle), limits.alignment, "triangles");
    static_assert(sizeof(gpu::TriangleShading) == sizeof(gpu::Triangle) && sizeof(gpu::TriangleTexcoords) == sizeof(gpu::Triangle),
                  "the primitive arrays share one window size");
    check_array(context, limits, nodes, sizeof(gpu::WideBvhNode), w.node_shift, "BVH nodes");
    check_array(context, limits, primitives, sizeof(gpu::Triangle), w.primitive_shift, "triangles");
    w.windowed = nodes > (std::uint64_t(1) << w.node_shift) || primitives > (std::uint64_t(1) << w.primitive_shift);
    w.texel_arrays = caps.texel_arrays && context.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU &&
                     limits.texel_format && nodes > 0 && primitives > 0 &&
                     nodes * gpu::RS_NODE_TEXELS <= limits.texel_elements &&
                     primitives * gpu::RS_TRIANGLE_TEXELS <= limits.texel_elements &&
                     materials * gpu::RS_MATERIAL_TEXELS <= limits.texel_elements;
    static_assert(gpu::RS_EMITTER_TEXELS <= gpu::RS_TRIANGLE_TEXELS, "an emitter per primitive fits where the triangles do");
    return w;
}

std::vector<VkDescriptorType> scene_descriptor_types(std::uint32_t binding_count)
{
    std::vector<VkDescriptorType> types(binding_count, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER);
    for (std::uint32_t b : {gpu::RS_BINDING_NODES_TEXELS, gpu::RS_BINDING_TRIANGLES_TEXELS, gpu::RS_BINDING_MATERIALS_TEXELS,
                            gpu::RS_BINDING_EMITTERS_TEXELS})
        types.at(b) = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
    return types;
}

SceneArrayViews bind_scene_arrays(const VulkanContext& context, ComputePipeline& pipeline, const StorageWindows& windows,
                                  const SceneArrays& arrays)
{
    // The whole arrays, or a stand-in of one texel (never read: the kernel is specialised not to).
    auto view = [&](const Buffer& buffer, std::size_t element_bytes) {
        const VkDeviceSize whole = buffer.size() / element_bytes * element_bytes;
        return BufferView(context, buffer, kTexelFormat, 0, windows.texel_arrays && whole > 0 ? whole : 16);
    };
    SceneArrayViews views{view(arrays.nodes, sizeof(gpu::WideBvhNode)), view(arrays.triangles, sizeof(gpu::Triangle)),
                          view(arrays.materials, sizeof(gpu::Material)), view(arrays.emitters, sizeof(gpu::Emitter))};
    pipeline.bind_texel_buffer(gpu::RS_BINDING_NODES_TEXELS, views.nodes.handle());
    pipeline.bind_texel_buffer(gpu::RS_BINDING_TRIANGLES_TEXELS, views.triangles.handle());
    pipeline.bind_texel_buffer(gpu::RS_BINDING_MATERIALS_TEXELS, views.materials.handle());
    pipeline.bind_texel_buffer(gpu::RS_BINDING_EMITTERS_TEXELS, views.emitters.handle());
    bind_storage_windows(pipeline, gpu::RS_BINDING_NODES, arrays.nodes, sizeof(gpu::WideBvhNode), windows.node_shift);
    bind_storage_windows(pipeline, gpu::RS_BINDING_TRIANGLES, arrays.triangles, sizeof(gpu::Triangle), windows.primitive_shift);
    pipeline.bind_buffer(gpu::RS_BINDING_MATERIALS, arrays.materials);
    pipeline.bind_buffer(gpu::RS_BINDING_EMITTERS, arrays.emitters);
    return views;
}

void bind_storage_windows(ComputePipeline& pipeline, std::uint32_t binding, const Buffer& buffer, std::size_t element_bytes,
                          std::uint32_t shift)
{
    const VkDeviceSize window = VkDeviceSize(element_bytes) << shift;
    for (std::uint32_t w = 0; w < gpu::RS_STORAGE_WINDOWS; ++w) {
        VkDeviceSize offset = VkDeviceSize(w) * window;
        if (offset >= buffer.size())
            offset = 0;
        pipeline.bind_buffer_range(binding, w, buffer, offset, std::min(window, buffer.size() - offset));
    }
}

std::vector<std::uint32_t> storage_window_descriptor_counts(std::uint32_t binding_count)
{
    std::vector<std::uint32_t> counts(binding_count, 1u);
    for (std::uint32_t b : {gpu::RS_BINDING_NODES, gpu::RS_BINDING_TRIANGLES, gpu::RS_BINDING_SHADING, gpu::RS_BINDING_TEXCOORDS})
        counts.at(b) = gpu::RS_STORAGE_WINDOWS;
    return counts;
}

} // namespace rs
