// Image output: EXR keeps linear floats exactly, PNG is the sRGB encoding, and writes are all-or-nothing.
#include <fstream>

#include <gtest/gtest.h>

#include "image/image_io.h"
#include "image/tonemap.h"
#include "support/test_support.h"

namespace rs {
namespace {

Image gradient(std::uint32_t w, std::uint32_t h)
{
    Image image(w, h);
    for (std::uint32_t y = 0; y < h; ++y)
        for (std::uint32_t x = 0; x < w; ++x)
            image.at(x, y) = glm::vec3(float(x) / float(w), float(y) / float(h), 3.5f * float(x * y) / float(w * h));
    return image;
}

TEST(ImageIo, ExrRoundTripIsExact)
{
    auto dir = test::scratch_dir();
    Image image = gradient(17, 9);
    write_image(dir / "a.exr", image);
    Image back = read_image(dir / "a.exr");
    ASSERT_EQ(back.width, 17u);
    ASSERT_EQ(back.height, 9u);
    for (std::size_t i = 0; i < image.pixels.size(); ++i)
        EXPECT_EQ(back.pixels[i], image.pixels[i]) << i;
}

TEST(ImageIo, PngIsClampedSrgb)
{
    auto dir = test::scratch_dir();
    Image image = gradient(16, 8);
    write_image(dir / "a.png", image);
    Image back = read_image(dir / "a.png");
    for (std::size_t i = 0; i < image.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(srgb_encode(back.pixels[i][c]), srgb_encode(std::min(image.pixels[i][c], 1.0f)), 0.5f / 255.0f + 1e-5f);
}

TEST(ImageIo, SrgbTransferFunction)
{
    // IEC 61966-2-1: linear 0.0031308 sits at the joint of the two pieces; 18% grey encodes to ~0.4613.
    EXPECT_NEAR(srgb_encode(0.0031308f), 0.0031308f * 12.92f, 1e-6f);
    EXPECT_NEAR(srgb_encode(0.18f), 0.46135f, 1e-4f);
    EXPECT_FLOAT_EQ(srgb_encode(1.0f), 1.0f);
    for (float v : {0.0f, 0.001f, 0.04f, 0.2f, 0.7f, 1.0f})
        EXPECT_NEAR(srgb_decode(srgb_encode(v)), v, 1e-5f);
}

TEST(ImageIo, ToneCurves)
{
    EXPECT_EQ(tonemap_pixel(glm::vec3(2.0f), {0.0f, ToneCurve::clamp}), glm::u8vec3(255));
    // Reinhard maps 1 to 1/2; exposure -1 stop halves the radiance first.
    EXPECT_EQ(tonemap_pixel(glm::vec3(1.0f), {0.0f, ToneCurve::reinhard}).r, std::lround(255.0f * srgb_encode(0.5f)));
    EXPECT_EQ(tonemap_pixel(glm::vec3(2.0f), {-1.0f, ToneCurve::clamp}), glm::u8vec3(255));
    EXPECT_EQ(tonemap_pixel(glm::vec3(std::nanf("")), {}), glm::u8vec3(0));
    EXPECT_LT(tonemap_pixel(glm::vec3(0.5f), {0.0f, ToneCurve::aces}).r, 255);
}

TEST(ImageIo, FailedWritesLeaveNothing)
{
    auto dir = test::scratch_dir();
    Image image = gradient(4, 4);
    EXPECT_THROW(write_image(dir / "a.jpg", image), ImageError);
    EXPECT_THROW(write_image(dir / "missing" / "a.png", image), ImageError);
    { std::ofstream(dir / "keep.png") << "keep"; }
    EXPECT_THROW(write_image(dir / "keep.png", Image{}), ImageError);
    std::size_t files = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        (void)entry;
        ++files;
    }
    EXPECT_EQ(files, 1u);
    std::ifstream in(dir / "keep.png");
    std::string s;
    in >> s;
    EXPECT_EQ(s, "keep");
}

} // namespace
} // namespace rs
