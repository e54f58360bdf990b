// Mip chains (host/packed/mip_chain.h) against area-weighted box averages computed here, and the level count
// the packed record carries (shared/texture_layout.h).
#include <cmath>

#include <gtest/gtest.h>

#include "packed/mip_chain.h"
#include "packed/texture_packing.h"
#include "shared/texture_layout.h"

namespace rs {
namespace {

Texture numbered(std::uint32_t w, std::uint32_t h)
{
    Texture t;
    t.width = w;
    t.height = h;
    for (std::uint32_t i = 0; i < 4 * w * h; ++i)
        t.rgba.push_back(std::uint8_t((i * 37u + 11u) % 256u));
    return t;
}

double channel(std::uint32_t texel, int c) { return double((texel >> (8 * c)) & 255u); }

TEST(MipChain, LevelSizesFollowTheLayoutRule)
{
    EXPECT_EQ(mip_level_count(1, 1), 1u);
    EXPECT_EQ(mip_level_count(2, 2), 2u);
    EXPECT_EQ(mip_level_count(5, 3), 3u);    // 5x3, 2x1, 1x1
    EXPECT_EQ(mip_level_count(64, 1), 7u);   // down to 1x1 along the longer side
    EXPECT_EQ(mip_level_count(1u << 20, 1), gpu::RS_TEXTURE_MAX_LEVELS);
    EXPECT_EQ(build_mip_chain(numbered(5, 3)).size(), 15u + 2u + 1u);
    EXPECT_EQ(build_mip_chain(numbered(64, 1)).size(), 64u + 32u + 16u + 8u + 4u + 2u + 1u);
}

TEST(MipChain, LevelsAreAreaWeightedBoxAverages)
{
    // Power of two: level 1 texel (x, y) averages the 2x2 block of level 0; the last level is the mean.
    Texture t = numbered(8, 4);
    std::vector<std::uint32_t> chain = build_mip_chain(t);
    ASSERT_EQ(chain.size(), 32u + 8u + 2u + 1u);
    for (std::uint32_t y = 0; y < 2; ++y)
        for (std::uint32_t x = 0; x < 4; ++x)
            for (int c = 0; c < 4; ++c) {
                double sum = 0;
                for (std::uint32_t j = 0; j < 2; ++j)
                    for (std::uint32_t i = 0; i < 2; ++i)
                        sum += t.rgba[4 * ((2 * y + j) * 8 + 2 * x + i) + std::size_t(c)];
                EXPECT_NEAR(channel(chain[32 + y * 4 + x], c), sum / 4.0, 0.5) << x << "," << y << " channel " << c;
            }
    for (int c = 0; c < 4; ++c) {
        double mean = 0;
        for (std::size_t i = 0; i < 32; ++i)
            mean += t.rgba[4 * i + std::size_t(c)] / 32.0;
        EXPECT_NEAR(channel(chain.back(), c), mean, 0.5) << "channel " << c;
    }

    // Odd size: 3 -> 1 texel averages all three (each weighs a third), not the first two.
    Texture odd = numbered(3, 1);
    chain = build_mip_chain(odd);
    ASSERT_EQ(chain.size(), 4u);
    for (int c = 0; c < 4; ++c) {
        double mean = (odd.rgba[std::size_t(c)] + odd.rgba[4 + std::size_t(c)] + odd.rgba[8 + std::size_t(c)]) / 3.0;
        EXPECT_NEAR(channel(chain[3], c), mean, 0.5) << "channel " << c;
    }
}

TEST(MipChain, RecordNamesItsLevels)
{
    Texture t = numbered(16, 4);
    TextureRef ref;
    ref.texture = 0;
    gpu::TextureRecord r = to_texture_record(ref, t, 7u);
    EXPECT_EQ(r.image.x, 7u);
    EXPECT_EQ((r.image.w >> gpu::RS_TEXTURE_LEVELS_SHIFT) & gpu::RS_TEXTURE_LEVELS_MASK, 5u); // 16, 8, 4, 2, 1 wide
}

} // namespace
} // namespace rs
