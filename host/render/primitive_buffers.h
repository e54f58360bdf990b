// The device's copy of a scene's leaf-ordered primitives, in the two arrays of shared/primitive_storage.h:
// the vertices, bound as storage windows with the other per-primitive arrays, and the attribute words, one
// descriptor (4 bytes a primitive: plan_storage_windows checks that they fit it).
#pragma once

#include <cstdint>
#include <span>

#include "gpu/buffer.h"
#include "gpu/compute_pipeline.h"
#include "gpu/vulkan_context.h"
#include "render/storage_windows.h"
#include "shared/layout.h"

namespace rs {

class PrimitiveBuffers {
public:
    // vertex_usage: usage bits the vertex buffer needs beyond storage (the ray-query backend's BLAS build
    // reads it as its vertex buffer, at a stride of 12 bytes).
    PrimitiveBuffers(const VulkanContext& context, std::span<const gpu::Triangle> primitives, VkBufferUsageFlags vertex_usage = 0);

    void bind(ComputePipeline& pipeline, const StorageWindows& windows) const;

    const Buffer& vertices() const { return vertices_; }
    const Buffer& attributes() const { return attributes_; }
    std::uint64_t bytes() const { return vertices_.size() + attributes_.size(); }

private:
    Buffer vertices_;   // PrimitiveVertices[]
    Buffer attributes_; // uint[]
};

} // namespace rs
