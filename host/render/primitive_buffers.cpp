#include "render/primitive_buffers.h"

#include <vector>

#include "shared/primitive_storage.h"

namespace rs {

namespace {

template <class T, class F>
Buffer stored(const VulkanContext& context, std::span<const gpu::Triangle> primitives, F convert, VkBufferUsageFlags usage)
{
    std::vector<T> values;
    values.reserve(primitives.size());
    for (const gpu::Triangle& t : primitives)
        values.push_back(convert(t));
    return make_device_buffer(context, std::as_bytes(std::span<const T>(values)), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | usage);
}

} // namespace

PrimitiveBuffers::PrimitiveBuffers(const VulkanContext& context, std::span<const gpu::Triangle> primitives,
                                   VkBufferUsageFlags vertex_usage)
    : vertices_(stored<gpu::PrimitiveVertices>(context, primitives, gpu::primitive_vertices, vertex_usage)),
      attributes_(stored<gpu::uint>(context, primitives, gpu::primitive_attributes, 0))
{
}

void PrimitiveBuffers::bind(ComputePipeline& pipeline, const StorageWindows& windows) const
{
    bind_storage_windows(pipeline, gpu::RS_BINDING_TRIANGLES, vertices_, sizeof(gpu::PrimitiveVertices), windows.primitive_shift);
    pipeline.bind_buffer(gpu::RS_BINDING_PRIMITIVE_ATTRIBUTES, attributes_);
}

} // namespace rs
