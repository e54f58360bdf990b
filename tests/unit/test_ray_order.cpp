// The ray reordering's cell index (shaders/shared/ray_order.h), run here on the CPU as the GPU passes run
// it: a 3D Morton code of the grid cell that holds a ray's origin, against a bit-by-bit interleave written
// out independently; every origin, outside the grid or not finite, lands in a cell that exists; and the
// grid's resolution for a batch (RayOrder::bits_for), and which scenes the bench sorts rays over. The passes themselves are tested on the GPU
// (tests/gpu/test_bench_trace_gpu.cpp).
#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "bench/ray_order.h"
#include "shared/ray_order.h"

namespace rs {
namespace {

gpu::OrderParams unit_grid(std::uint32_t bits)
{
    gpu::OrderParams p{};
    p.grid_min = glm::vec4(-1.0f, -1.0f, -1.0f, 0.0f);
    p.grid_scale = glm::vec4(glm::vec3(float(1u << bits) / 2.0f), 0.0f); // the cube [-1, 1]^3
    p.counts = glm::uvec4(0u, bits, 1u << (3u * bits), 0u);
    return p;
}

// Bit i of x, y, z at bits 3i + 2, 3i + 1, 3i of the code (x most significant within each triple).
std::uint32_t interleave(std::uint32_t x, std::uint32_t y, std::uint32_t z, std::uint32_t bits)
{
    std::uint32_t code = 0;
    for (std::uint32_t i = 0; i < bits; ++i)
        code |= (((x >> i) & 1u) << (3 * i + 2)) | (((y >> i) & 1u) << (3 * i + 1)) | (((z >> i) & 1u) << (3 * i));
    return code;
}

TEST(RayOrderCell, IsTheMortonCodeOfTheCellAndCoversEveryCellOnce)
{
    for (std::uint32_t bits = gpu::RS_ORDER_MIN_BITS; bits <= gpu::RS_ORDER_MAX_BITS; ++bits) {
        const gpu::OrderParams p = unit_grid(bits);
        const std::uint32_t n = 1u << bits;
        // Every coordinate on the smaller grids; on the larger, every third and the last (whose bits are all 1).
        std::vector<std::uint32_t> coordinates;
        const std::uint32_t step = bits > 5 ? 3 : 1;
        for (std::uint32_t c = 0; c < n; c += step)
            coordinates.push_back(c);
        if (coordinates.back() != n - 1)
            coordinates.push_back(n - 1);
        std::set<std::uint32_t> seen;
        for (std::uint32_t x : coordinates)
            for (std::uint32_t y : coordinates)
                for (std::uint32_t z : coordinates)
                    // The cell's centre, and a point just inside its lower corner.
                    for (float f : {0.5f, 0.01f}) {
                        const glm::vec3 origin = glm::vec3(-1.0f) + (glm::vec3(x, y, z) + f) * 2.0f / float(n);
                        const std::uint32_t cell = gpu::ray_order_cell(origin, p);
                        ASSERT_EQ(cell, interleave(x, y, z, bits)) << "bits " << bits << ", cell " << x << " " << y << " " << z;
                        seen.insert(cell);
                    }
        if (step == 1)
            EXPECT_EQ(seen.size(), std::size_t(p.counts.z)) << "bits " << bits;
    }
}

TEST(RayOrderCell, OriginsOutsideTheGridOrNotFiniteLandOnItsBoundary)
{
    const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
    for (std::uint32_t bits : {gpu::RS_ORDER_MIN_BITS, gpu::RS_ORDER_MAX_BITS}) {
        const gpu::OrderParams p = unit_grid(bits);
        const std::uint32_t last = (1u << bits) - 1u;
        EXPECT_EQ(gpu::ray_order_cell(glm::vec3(-5.0f), p), 0u);
        EXPECT_EQ(gpu::ray_order_cell(glm::vec3(5.0f), p), p.counts.z - 1u);
        EXPECT_EQ(gpu::ray_order_cell(glm::vec3(1.0f), p), p.counts.z - 1u); // the upper faces belong to the last cells
        EXPECT_EQ(gpu::ray_order_cell(glm::vec3(-inf, inf, 0.99999f), p), interleave(0, last, last, bits));
        EXPECT_EQ(gpu::ray_order_cell(glm::vec3(nan, nan, nan), p), 0u);
        EXPECT_EQ(gpu::ray_order_cell(glm::vec3(nan, 3.0f, -3.0f), p), interleave(0, last, 0, bits));
    }
    // A flat grid (scale 0 along an axis): every position along it is layer 0.
    gpu::OrderParams flat = unit_grid(4);
    flat.grid_scale.y = 0.0f;
    EXPECT_EQ(gpu::ray_order_cell(glm::vec3(0.9f, 123.0f, -0.9f), flat), interleave(15, 0, 0, 4));
}

TEST(RayOrderCell, TheGridHasAboutOneCellPerRay)
{
    using bench::RayOrder;
    EXPECT_EQ(RayOrder::bits_for(0), gpu::RS_ORDER_MIN_BITS);
    EXPECT_EQ(RayOrder::bits_for(100), gpu::RS_ORDER_MIN_BITS);
    EXPECT_EQ(RayOrder::bits_for(1u << 15), 5u);           // 57600 quick-suite rays: 2^15 cells
    EXPECT_EQ(RayOrder::bits_for(1u << 17), 6u);           // rounded: 2^17 rays, 2^18 cells
    EXPECT_EQ(RayOrder::bits_for(1280 * 720), 6u);         // 921600 rays: 2^18 cells
    EXPECT_EQ(RayOrder::bits_for(std::size_t(1) << 30), gpu::RS_ORDER_MAX_BITS);
    for (std::size_t rays = 1; rays < (std::size_t(1) << 26); rays = rays * 3 + 1) {
        const std::uint32_t bits = RayOrder::bits_for(rays);
        EXPECT_GE(bits, gpu::RS_ORDER_MIN_BITS);
        EXPECT_LE(bits, gpu::RS_ORDER_MAX_BITS);
        if (bits > gpu::RS_ORDER_MIN_BITS && bits < gpu::RS_ORDER_MAX_BITS) { // within 4x of one cell per ray
            EXPECT_LE(double(std::size_t(1) << (3 * bits)), 4.0 * double(rays)) << rays;
            EXPECT_GE(4.0 * double(std::size_t(1) << (3 * bits)), double(rays)) << rays;
        }
    }
}

// The bench sorts incoherent rays only over scenes larger than the caches, where the sort pays.
TEST(RayOrderCell, IncoherentRaysAreSortedOverScenesFromSixteenMebibytes)
{
    using bench::RayOrdering;
    EXPECT_EQ(bench::incoherent_ordering_for(0), RayOrdering::as_given);
    EXPECT_EQ(bench::incoherent_ordering_for(bench::reorder_from_scene_bytes - 1), RayOrdering::as_given);
    EXPECT_EQ(bench::incoherent_ordering_for(bench::reorder_from_scene_bytes), RayOrdering::by_origin);
    EXPECT_EQ(bench::reorder_from_scene_bytes, std::uint64_t(16) << 20);
}

} // namespace
} // namespace rs
