// The display pass on the device against the CPU's tone mapping (host/image/tonemap.cpp), which PNG
// screenshots use: the same 8-bit values to within one step (the GPU's pow and rounding), each pixel
// divided by its own sample count, nearest-neighbour scaling, and the channel order of BGRA swapchains.
#include <random>

#include <gtest/gtest.h>

#include "gpu/buffer.h"
#include "gpu/vulkan_context.h"
#include "view/display_pass.h"

namespace rs {
namespace {

class DisplayPassTest : public ::testing::Test {
protected:
    VulkanContext context{ContextOptions{true, std::nullopt}};
    void TearDown() override { EXPECT_EQ(context.validation_messages(), 0u) << "Vulkan validation messages"; }

    // Sums (rgb radiance x count, count) of a `size` image: radiance spread over [0, 4) with a few
    // negative and non-finite values, counts from 1 to 4, and a pixel with no samples yet.
    std::vector<glm::vec4> sums(glm::uvec2 size)
    {
        std::mt19937 rng(5);
        std::uniform_real_distribution<float> radiance(0.0f, 4.0f);
        std::vector<glm::vec4> s(std::size_t(size.x) * size.y);
        for (std::size_t i = 0; i < s.size(); ++i) {
            float count = float(1 + i % 4);
            glm::vec3 L(radiance(rng), radiance(rng) * 0.25f, radiance(rng) * 0.01f);
            if (i % 17 == 3)
                L.x = -1.0f;
            s[i] = glm::vec4(L * count, count);
        }
        s[1] = glm::vec4(0.0f);
        return s;
    }

    std::vector<std::uint32_t> encode(const std::vector<glm::vec4>& sums, glm::uvec2 source, glm::uvec2 target,
                                      const ToneMapping& mapping, bool bgra)
    {
        Buffer accumulation = make_device_buffer(context, std::as_bytes(std::span(sums)), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
        DisplayPass pass(context);
        pass.prepare(accumulation, target);
        context.submit_and_wait([&](VkCommandBuffer cmd) { pass.record_encode(cmd, source, mapping, bgra); });
        std::vector<std::uint32_t> pixels(std::size_t(target.x) * target.y);
        download(context, pass.pixels(), std::as_writable_bytes(std::span(pixels)));
        return pixels;
    }
};

glm::u8vec4 bytes(std::uint32_t p) { return glm::u8vec4(p & 0xFF, (p >> 8) & 0xFF, (p >> 16) & 0xFF, p >> 24); }

TEST_F(DisplayPassTest, EncodesTheMeanLikeTheCpuToneMapping)
{
    const glm::uvec2 size(37, 23); // not a multiple of the 16x16 workgroup
    std::vector<glm::vec4> s = sums(size);
    for (ToneMapping mapping : {ToneMapping{0.0f, ToneCurve::clamp}, ToneMapping{1.5f, ToneCurve::reinhard},
                                ToneMapping{-0.5f, ToneCurve::aces}}) {
        std::vector<std::uint32_t> pixels = encode(s, size, size, mapping, false);
        int worst = 0;
        for (std::size_t i = 0; i < s.size(); ++i) {
            glm::vec3 mean = s[i].w > 0.0f ? glm::vec3(s[i]) / s[i].w : glm::vec3(0.0f);
            glm::u8vec3 expected = tonemap_pixel(mean, mapping);
            glm::u8vec4 got = bytes(pixels[i]);
            for (int c = 0; c < 3; ++c)
                worst = std::max(worst, std::abs(int(got[c]) - int(expected[c])));
            EXPECT_EQ(got.a, 255);
        }
        EXPECT_LE(worst, 1) << "tone curve " << int(mapping.curve);
    }
    // No samples yet: black, not a division by zero.
    EXPECT_EQ(bytes(encode(s, size, size, {}, false)[1]), glm::u8vec4(0, 0, 0, 255));
}

TEST_F(DisplayPassTest, ScalesByNearestNeighbourAndSwapsChannelsForBgra)
{
    const glm::uvec2 source(10, 6), target(40, 24); // a 1/4 preview in a full window
    std::vector<glm::vec4> s(std::size_t(source.x) * source.y);
    for (std::uint32_t y = 0; y < source.y; ++y)
        for (std::uint32_t x = 0; x < source.x; ++x) // distinct, exactly representable bytes
            s[y * source.x + x] = glm::vec4(float(x) / 9.0f, float(y) / 5.0f, 1.0f, 1.0f);
    std::vector<std::uint32_t> rgba = encode(s, source, target, {}, false);
    std::vector<std::uint32_t> bgra = encode(s, source, target, {}, true);
    for (std::uint32_t y = 0; y < target.y; ++y)
        for (std::uint32_t x = 0; x < target.x; ++x) {
            glm::vec3 mean(s[(y / 4) * source.x + x / 4]);
            glm::u8vec3 expected = tonemap_pixel(mean, {});
            glm::u8vec4 a = bytes(rgba[y * target.x + x]);
            glm::u8vec4 b = bytes(bgra[y * target.x + x]);
            ASSERT_LE(std::abs(int(a.r) - int(expected.r)), 1) << x << "," << y;
            ASSERT_LE(std::abs(int(a.g) - int(expected.g)), 1) << x << "," << y;
            ASSERT_EQ(a.b, 255);
            ASSERT_EQ(glm::u8vec4(b.b, b.g, b.r, b.a), a) << x << "," << y;
        }
}

} // namespace
} // namespace rs
