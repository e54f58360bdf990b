#include "gpu/acceleration_structure.h"

#include <string>

#include "gpu/vk_check.h"

namespace rs {
namespace {

// Extension commands are not exported by the loader library; they come from the device.
struct Functions {
    PFN_vkCreateAccelerationStructureKHR create = nullptr;
    PFN_vkDestroyAccelerationStructureKHR destroy = nullptr;
    PFN_vkGetAccelerationStructureBuildSizesKHR build_sizes = nullptr;
    PFN_vkCmdBuildAccelerationStructuresKHR build = nullptr;
    PFN_vkGetAccelerationStructureDeviceAddressKHR address = nullptr;
};

template <class F>
F device_function(const VulkanContext& context, const char* name)
{
    auto f = reinterpret_cast<F>(vkGetDeviceProcAddr(context.device(), name));
    if (!f)
        throw GpuError(std::string(name) + " is not available on " + context.info().name);
    return f;
}

Functions load(const VulkanContext& context)
{
    if (!context.ray_query_enabled())
        throw GpuError("acceleration structures need a device with VK_KHR_acceleration_structure and VK_KHR_ray_query "
                       "enabled (" + context.info().name + " " + context.info().driver_info + ")");
    Functions f;
    f.create = device_function<PFN_vkCreateAccelerationStructureKHR>(context, "vkCreateAccelerationStructureKHR");
    f.destroy = device_function<PFN_vkDestroyAccelerationStructureKHR>(context, "vkDestroyAccelerationStructureKHR");
    f.build_sizes = device_function<PFN_vkGetAccelerationStructureBuildSizesKHR>(context, "vkGetAccelerationStructureBuildSizesKHR");
    f.build = device_function<PFN_vkCmdBuildAccelerationStructuresKHR>(context, "vkCmdBuildAccelerationStructuresKHR");
    f.address = device_function<PFN_vkGetAccelerationStructureDeviceAddressKHR>(context, "vkGetAccelerationStructureDeviceAddressKHR");
    return f;
}

VkDeviceAddress align_up(VkDeviceAddress address, VkDeviceAddress alignment)
{
    return alignment > 1 ? (address + alignment - 1) / alignment * alignment : address;
}

} // namespace

VkDeviceAddress buffer_device_address(const VulkanContext& context, const Buffer& buffer)
{
    VkBufferDeviceAddressInfo info{VK_STRUCTURE_TYPE_BUFFER_DEVICE_ADDRESS_INFO};
    info.buffer = buffer.handle();
    return vkGetBufferDeviceAddress(context.device(), &info);
}

AccelerationStructure::AccelerationStructure(const VulkanContext& context, VkAccelerationStructureTypeKHR type,
                                             const VkAccelerationStructureGeometryKHR& geometry, std::uint32_t primitive_count)
    : device_(context.device())
{
    const Functions f = load(context);
    destroy_ = f.destroy;

    VkAccelerationStructureBuildGeometryInfoKHR build{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_GEOMETRY_INFO_KHR};
    build.type = type;
    build.flags = VK_BUILD_ACCELERATION_STRUCTURE_PREFER_FAST_TRACE_BIT_KHR;
    build.mode = VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR;
    build.geometryCount = 1;
    build.pGeometries = &geometry;
    VkAccelerationStructureBuildSizesInfoKHR sizes{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_SIZES_INFO_KHR};
    f.build_sizes(device_, VK_ACCELERATION_STRUCTURE_BUILD_TYPE_DEVICE_KHR, &build, &primitive_count, &sizes);

    storage_ = std::make_unique<Buffer>(context, sizes.accelerationStructureSize,
                                        VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_STORAGE_BIT_KHR |
                                            VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT,
                                        Buffer::Memory::device);
    VkAccelerationStructureCreateInfoKHR create{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_CREATE_INFO_KHR};
    create.buffer = storage_->handle();
    create.size = sizes.accelerationStructureSize;
    create.type = type;
    vk_check(f.create(device_, &create, nullptr, &handle_), "vkCreateAccelerationStructureKHR");
    try {
        // The scratch address must be a multiple of minAccelerationStructureScratchOffsetAlignment: the buffer
        // is made that much larger and the address rounded up inside it.
        const VkDeviceSize alignment = context.info().acceleration_structure_scratch_alignment;
        Buffer scratch(context, sizes.buildScratchSize + alignment,
                       VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT, Buffer::Memory::device);
        build.dstAccelerationStructure = handle_;
        build.scratchData.deviceAddress = align_up(buffer_device_address(context, scratch), alignment);
        VkAccelerationStructureBuildRangeInfoKHR range{};
        range.primitiveCount = primitive_count;
        const VkAccelerationStructureBuildRangeInfoKHR* ranges = &range;
        context.submit_and_wait([&](VkCommandBuffer cmd) {
            // The build reads its inputs (vertices, instances) as VK_ACCESS_SHADER_READ_BIT; they may have been
            // copied in by an earlier submission (a staging upload) or written by an earlier build.
            VkMemoryBarrier inputs{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
            inputs.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_ACCELERATION_STRUCTURE_WRITE_BIT_KHR;
            inputs.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_ACCELERATION_STRUCTURE_READ_BIT_KHR;
            vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR,
                                 VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR, 0, 1, &inputs, 0, nullptr, 0, nullptr);
            f.build(cmd, 1, &build, &ranges);
            // Later submissions read it: a top-level build, or compute shaders tracing ray queries.
            VkMemoryBarrier built{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
            built.srcAccessMask = VK_ACCESS_ACCELERATION_STRUCTURE_WRITE_BIT_KHR;
            built.dstAccessMask = VK_ACCESS_ACCELERATION_STRUCTURE_READ_BIT_KHR;
            vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR,
                                 VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                                 0, 1, &built, 0, nullptr, 0, nullptr);
        });
        VkAccelerationStructureDeviceAddressInfoKHR address{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_DEVICE_ADDRESS_INFO_KHR};
        address.accelerationStructure = handle_;
        address_ = f.address(device_, &address);
    } catch (...) {
        destroy_(device_, handle_, nullptr);
        throw;
    }
}

AccelerationStructure AccelerationStructure::bottom_level(const VulkanContext& context, const Buffer& vertices,
                                                          std::uint32_t triangle_count, VkDeviceSize vertex_stride)
{
    if (triangle_count == 0)
        throw GpuError("a bottom-level acceleration structure needs at least one triangle");
    if (VkDeviceSize(triangle_count) * 3 * vertex_stride > vertices.size())
        throw GpuError("bottom-level acceleration structure: " + std::to_string(triangle_count) + " triangles of stride " +
                       std::to_string(vertex_stride) + " do not fit a buffer of " + std::to_string(vertices.size()) + " bytes");
    VkAccelerationStructureGeometryKHR geometry{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_KHR};
    geometry.geometryType = VK_GEOMETRY_TYPE_TRIANGLES_KHR;
    geometry.flags = VK_GEOMETRY_OPAQUE_BIT_KHR;
    VkAccelerationStructureGeometryTrianglesDataKHR& t = geometry.geometry.triangles;
    t.sType = VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_TRIANGLES_DATA_KHR;
    t.vertexFormat = VK_FORMAT_R32G32B32_SFLOAT;
    t.vertexData.deviceAddress = buffer_device_address(context, vertices);
    t.vertexStride = vertex_stride;
    t.maxVertex = triangle_count * 3 - 1;
    t.indexType = VK_INDEX_TYPE_NONE_KHR;
    return AccelerationStructure(context, VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR, geometry, triangle_count);
}

AccelerationStructure AccelerationStructure::top_level(const VulkanContext& context, const AccelerationStructure& blas)
{
    VkAccelerationStructureInstanceKHR instance{};
    instance.transform.matrix[0][0] = instance.transform.matrix[1][1] = instance.transform.matrix[2][2] = 1.0f;
    instance.mask = 0xff;
    instance.flags = VK_GEOMETRY_INSTANCE_TRIANGLE_FACING_CULL_DISABLE_BIT_KHR | VK_GEOMETRY_INSTANCE_FORCE_OPAQUE_BIT_KHR;
    instance.accelerationStructureReference = blas.address();
    const Buffer instances = make_device_buffer(context, std::as_bytes(std::span(&instance, 1)),
                                                VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_BIT_KHR |
                                                    VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT);
    VkAccelerationStructureGeometryKHR geometry{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_KHR};
    geometry.geometryType = VK_GEOMETRY_TYPE_INSTANCES_KHR;
    geometry.flags = VK_GEOMETRY_OPAQUE_BIT_KHR;
    geometry.geometry.instances.sType = VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_INSTANCES_DATA_KHR;
    geometry.geometry.instances.arrayOfPointers = VK_FALSE;
    geometry.geometry.instances.data.deviceAddress = buffer_device_address(context, instances);
    return AccelerationStructure(context, VK_ACCELERATION_STRUCTURE_TYPE_TOP_LEVEL_KHR, geometry, 1);
}

AccelerationStructure::AccelerationStructure(AccelerationStructure&& other) noexcept
    : device_(other.device_), destroy_(other.destroy_), storage_(std::move(other.storage_)), handle_(other.handle_),
      address_(other.address_)
{
    other.handle_ = VK_NULL_HANDLE;
    other.address_ = 0;
}

AccelerationStructure::~AccelerationStructure()
{
    if (handle_)
        destroy_(device_, handle_, nullptr);
}

} // namespace rs
