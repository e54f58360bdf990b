// Device buffers of imported host memory (gpu/host_allocation.h, VK_EXT_external_memory_host): on a CPU
// device with the extension, buffers of 2 MiB or more live in memory raystack mapped, 2 MiB aligned and
// advised for huge pages. Checked here: that such a buffer is the imported one (its mapping is raystack's
// 2 MiB-aligned allocation), that data survives the device's copies between two of them, that a trace
// through imported node and triangle arrays agrees ray by ray with the CPU traversal, and that the
// validation layers (synchronization validation included) stay silent. Elsewhere (a GPU, or a driver
// without the extension) the tests report themselves SKIPPED with the reason.
#include <cstdint>
#include <cstring>
#include <numeric>
#include <vector>

#include <gtest/gtest.h>

#include "bench/agreement.h"
#include "bench/bench_scenes.h"
#include "bench/gpu_tracer.h"
#include "bench/ray_batches.h"
#include "bench/traced_scene.h"
#include "gpu/buffer.h"
#include "gpu/host_allocation.h"
#include "gpu/vulkan_context.h"
#include "support/trace_agreement.h"

namespace rs {
namespace {

constexpr std::uintptr_t kHugePage = HostAllocation::kAlignment;

class HostMemoryGpu : public ::testing::Test {
protected:
    VulkanContext context{ContextOptions{true, std::nullopt}};
    void SetUp() override
    {
        if (!context.host_pointer_properties())
            GTEST_SKIP() << "imported host memory: only on a CPU device with VK_EXT_external_memory_host ("
                         << context.info().name << ", " << context.info().driver_info << ")";
    }
    void TearDown() override { EXPECT_EQ(context.validation_messages(), 0u) << "Vulkan validation messages"; }
};

TEST_F(HostMemoryGpu, LargeDeviceBuffersAreRaystacksAlignedMemoryAndKeepTheirData)
{
    // 3 MiB + 12 bytes: one whole huge page and a tail that is not a multiple of the import alignment.
    std::vector<std::uint32_t> values((std::size_t{3} << 20) / 4 + 3);
    std::iota(values.begin(), values.end(), 0x9e3779b9u);
    const Buffer source = make_device_buffer(context, std::as_bytes(std::span(values)), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    Buffer copy(context, values.size() * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                Buffer::Memory::device);
    ASSERT_NE(source.mapped(), nullptr);
    ASSERT_NE(copy.mapped(), nullptr);
    // The driver's own allocations are 64-byte aligned (lavapipe); raystack's start on a huge page.
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(source.mapped()) % kHugePage, 0u);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(copy.mapped()) % kHugePage, 0u);
    context.submit_and_wait([&](VkCommandBuffer cmd) {
        const VkBufferCopy region{0, 0, values.size() * 4};
        vkCmdCopyBuffer(cmd, source.handle(), copy.handle(), 1, &region);
    });
    std::vector<std::uint32_t> back(values.size());
    download(context, copy, std::as_writable_bytes(std::span(back)));
    EXPECT_EQ(back, values);
}

TEST_F(HostMemoryGpu, SmallBuffersStayTheDrivers)
{
    const Buffer small(context, 4096, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, Buffer::Memory::device);
    // Not a proof that the driver allocated it (its pointer could be 2 MiB aligned by chance), but one
    // that is not aligned cannot be raystack's.
    if (small.mapped()) {
        EXPECT_NE(reinterpret_cast<std::uintptr_t>(small.mapped()) % kHugePage, 0u);
    }
}

TEST_F(HostMemoryGpu, TraceThroughImportedArraysMatchesTheCpuTraversal)
{
    // About 60k triangles: about 3 MiB of triangles and 1.5-2 MiB of 4-wide nodes, so at least the
    // triangles are imported.
    const bench::BenchScene scene = bench::generate_scene(bench::Generator::random_triangles, 60000, 11);
    const bench::TracedScene traced = bench::prepare_scene(scene.positions, {});
    ASSERT_GE(traced.triangles.size() * sizeof(gpu::Triangle), std::size_t{2} << 20);
    bench::GpuTracer tracer(context, traced, bench::TraceBackend::bvh);
    for (const bool any_hit : {false, true}) {
        const std::vector<gpu::TraceRay> rays = bench::incoherent_rays(scene.bounds(), 3000, 7);
        tracer.set_rays(rays);
        tracer.trace(any_hit);
        const bench::Agreement a = test::agreement_with_cpu(traced, scene.positions, rays, tracer.hits(), any_hit);
        EXPECT_EQ(a.other, 0u) << a.summary();
        EXPECT_EQ(a.ends, 0u) << a.summary();
        EXPECT_LE(a.edges, rays.size() / 1000) << a.summary();
    }
}

} // namespace
} // namespace rs
