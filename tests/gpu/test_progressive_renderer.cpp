// Renderer's progressive use by the viewer: passes split tile by tile across calls (add_samples_until)
// give the image of whole passes bit for bit, a pass in progress shows each pixel's own mean, and restart
// takes a new image size, growing the accumulation, with the image a fresh renderer gives.
#include <gtest/gtest.h>

#include "gpu/vulkan_context.h"
#include "packed/packed_scene.h"
#include "render/renderer.h"
#include "support/test_scenes.h"

namespace rs {
namespace {

class ProgressiveRenderer : public ::testing::Test {
protected:
    VulkanContext context{ContextOptions{true, std::nullopt}};
    void TearDown() override { EXPECT_EQ(context.validation_messages(), 0u) << "Vulkan validation messages"; }
    Scene scene = test::showcase_scene();
    PackedScene packed = pack_scene(scene);
    gpu::FrameParams frame(std::uint32_t w, std::uint32_t h) { return make_frame_params(*scene.camera, packed, w, h, 11u, true); }

    Image whole(std::uint32_t w, std::uint32_t h, std::uint32_t spp)
    {
        Renderer r(context, packed, "raycast", frame(w, h));
        r.add_samples(spp);
        return r.mean();
    }
};

void expect_identical(const Image& a, const Image& b)
{
    ASSERT_EQ(a.width, b.width);
    ASSERT_EQ(a.height, b.height);
    std::size_t different = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i)
        different += a.pixels[i] != b.pixels[i];
    EXPECT_EQ(different, 0u);
}

TEST_F(ProgressiveRenderer, PassesSplitAcrossCallsEqualWholePasses)
{
    // 300x40: two tiles of Renderer::tile_size side by side.
    const std::uint32_t w = Renderer::tile_size + 44, h = 40;
    Renderer r(context, packed, "raycast", frame(w, h));
    auto past = std::chrono::steady_clock::time_point::min(); // a deadline already passed: one tile per call
    for (std::uint32_t pass = 0; pass < 3; ++pass) {
        EXPECT_FALSE(r.add_samples_until(1, past)) << "the first tile of two";
        EXPECT_TRUE(r.pass_in_progress());
        EXPECT_EQ(r.samples_done(), pass) << "a pass counts once complete";
        EXPECT_TRUE(r.add_samples_until(1, past));
        EXPECT_FALSE(r.pass_in_progress());
    }
    EXPECT_EQ(r.samples_done(), 3u);
    expect_identical(r.mean(), whole(w, h, 3));

    // Half a pass: the left tile has 4 samples, the right 3, and the mean of each is its own.
    EXPECT_FALSE(r.add_samples_until(1, past));
    Image left4 = whole(w, h, 4), right3 = whole(w, h, 3), mixed = r.mean();
    for (std::uint32_t y = 0; y < h; ++y)
        for (std::uint32_t x = 0; x < w; x += 37)
            ASSERT_EQ(mixed.at(x, y), x < Renderer::tile_size ? left4.at(x, y) : right3.at(x, y)) << x << "," << y;
    // add_samples finishes the pass in progress before it starts its own.
    r.add_samples(2);
    EXPECT_EQ(r.samples_done(), 6u);
    expect_identical(r.mean(), whole(w, h, 6));
}

TEST_F(ProgressiveRenderer, SmallTilesSplitAPassFinerWithTheSameImage)
{
    Renderer r(context, packed, "raycast", frame(40, 24));
    auto past = std::chrono::steady_clock::time_point::min();
    int calls = 1;
    while (!r.add_samples_until(2, past, 16)) // 3 x 2 tiles of 16 pixels a side
        ++calls;
    EXPECT_EQ(calls, 6);
    EXPECT_EQ(r.samples_done(), 2u);
    expect_identical(r.mean(), whole(40, 24, 2));
}

TEST_F(ProgressiveRenderer, RestartTakesANewImageSize)
{
    Renderer r(context, packed, "raycast", frame(24, 16));
    r.add_samples(2);
    r.restart(frame(70, 50)); // larger: the accumulation grows
    EXPECT_EQ(r.samples_done(), 0u);
    r.add_samples(2);
    expect_identical(r.mean(), whole(70, 50, 2));
    r.restart(frame(20, 10)); // smaller: the buffer stays, the image shrinks
    EXPECT_TRUE(r.add_samples_until(1, std::chrono::steady_clock::time_point::max()));
    expect_identical(r.mean(), whole(20, 10, 1));
}

} // namespace
} // namespace rs
