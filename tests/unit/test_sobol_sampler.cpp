// The path tracer's low-discrepancy sampler (shaders/shared/sobol_sampler.h), run here on the CPU: the net
// property that makes it worth having, the uniformity that keeps the estimator unbiased, and the
// independence of its dimensions and pixels (the padding).
#include <cmath>
#include <cstdint>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "shared/sobol_sampler.h"

namespace rs {
namespace {

using gpu::SobolSampler;

std::vector<glm::vec2> points(std::uint32_t pixel, std::uint32_t first, std::uint32_t count, std::uint32_t dimension,
                              std::uint32_t seed = 0)
{
    std::vector<glm::vec2> out;
    for (std::uint32_t i = 0; i < count; ++i)
        out.push_back(gpu::sobol_2d(gpu::sobol_start(pixel, first + i, seed), dimension));
    return out;
}

// True when the 2^k points hold one point in each elementary interval of area 2^-k: every split of the
// 2^k cells into 2^a columns and 2^(k-a) rows.
bool is_02_net(const std::vector<glm::vec2>& p, int k)
{
    for (int a = 0; a <= k; ++a) {
        const std::uint32_t columns = 1u << a, rows = 1u << (k - a);
        std::set<std::uint32_t> cells;
        for (glm::vec2 q : p) {
            if (!(q.x >= 0.0f && q.x < 1.0f && q.y >= 0.0f && q.y < 1.0f))
                return false;
            cells.insert(std::uint32_t(q.x * float(columns)) * rows + std::uint32_t(q.y * float(rows)));
        }
        if (cells.size() != p.size())
            return false;
    }
    return true;
}

TEST(SobolSampler, SecondDimensionIsSobolsSequence)
{
    // Sobol's second dimension (generator matrix: Pascal's triangle mod 2, columns 1, 11, 101, ... in binary),
    // its first eight points in index order (not the Gray-code order some tables list).
    const float expected[8] = {0.0f, 0.5f, 0.75f, 0.25f, 0.625f, 0.125f, 0.375f, 0.875f};
    for (std::uint32_t i = 0; i < 8; ++i)
        EXPECT_EQ(float(gpu::bitfieldReverse(gpu::sobol_second_dimension_reversed(i))) / 4294967296.0f, expected[i]) << i;
}

TEST(SobolSampler, EveryPowerOfTwoPrefixIsANet)
{
    for (std::uint32_t pixel : {0u, 1u, 777u, 65535u})
        for (std::uint32_t dimension : {0u, 1u, 2u, 9u, 40u})
            for (int k = 0; k <= 10; ++k)
                EXPECT_TRUE(is_02_net(points(pixel, 0, 1u << k, dimension), k))
                    << "pixel " << pixel << ", dimension " << dimension << ", first 2^" << k << " samples";
}

TEST(SobolSampler, EveryAlignedBlockIsANetSoProgressiveRendersKeepIt)
{
    // Samples 2^k j to 2^k (j + 1) - 1: what a progressive render adds between two powers of two.
    for (std::uint32_t first : {64u, 192u, 1024u + 512u})
        EXPECT_TRUE(is_02_net(points(5, first, 64, 3), 6)) << "samples from " << first;
    // A block that is not aligned is not a net in general: the property comes from the alignment.
    int unaligned_nets = 0;
    for (std::uint32_t first = 1; first < 33; ++first)
        unaligned_nets += is_02_net(points(5, first, 64, 3), 6);
    EXPECT_LT(unaligned_nets, 32);
}

TEST(SobolSampler, OneSampleIsUniformOverPixels)
{
    // Each pixel's scramble is random, so sample 0 over many pixels is uniform: chi-square over 8 x 8 cells.
    constexpr int cells = 64, pixels = 64 * 400;
    for (std::uint32_t dimension : {0u, 7u}) {
        std::vector<int> count(cells, 0);
        double sum_x = 0.0;
        for (std::uint32_t p = 0; p < std::uint32_t(pixels); ++p) {
            glm::vec2 q = gpu::sobol_2d(gpu::sobol_start(p, 0, 3), dimension);
            ++count[int(q.x * 8.0f) * 8 + int(q.y * 8.0f)];
            sum_x += q.x;
        }
        double chi2 = 0.0, expected = double(pixels) / cells;
        for (int c : count)
            chi2 += (c - expected) * (c - expected) / expected;
        // 63 degrees of freedom: the 99.9th percentile is 103.4.
        EXPECT_LT(chi2, 103.4) << "dimension " << dimension;
        EXPECT_NEAR(sum_x / pixels, 0.5, 0.01);
    }
}

TEST(SobolSampler, DimensionsPixelsAndSeedsAreIndependent)
{
    // The correlation of x between two dimensions of the same samples, over 4096 samples of one pixel, and
    // between the same dimension of neighbouring pixels: about 0 (standard error 1/64).
    auto correlation = [](const std::vector<glm::vec2>& a, const std::vector<glm::vec2>& b) {
        double sab = 0.0;
        for (std::size_t i = 0; i < a.size(); ++i)
            sab += (a[i].x - 0.5) * (b[i].x - 0.5);
        return sab / double(a.size()) * 12.0; // the variance of U(0,1) is 1/12
    };
    const auto d2 = points(9, 0, 4096, 2), d3 = points(9, 0, 4096, 3);
    EXPECT_LT(std::abs(correlation(d2, d3)), 4.0 / 64.0);
    EXPECT_LT(std::abs(correlation(d2, points(10, 0, 4096, 2))), 4.0 / 64.0);
    EXPECT_LT(std::abs(correlation(d2, points(9, 0, 4096, 2, 1))), 4.0 / 64.0);
    // And the same (pixel, sample, dimension, seed) gives the same point.
    EXPECT_EQ(points(9, 17, 1, 2)[0], d2[17]);
}

} // namespace
} // namespace rs
