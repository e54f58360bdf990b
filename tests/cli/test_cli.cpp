// The raystack binary as a user runs it: options, outputs, and one clear line for each kind of bad input.
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "image/image_io.h"
#include "image/tonemap.h"
#include "support/cli_expectations.h"
#include "support/gltf_geometry.h"
#include "support/test_support.h"

namespace rs {
namespace {

namespace fs = std::filesystem;
using test::expect_clean_failure;
using test::line_count;
using test::run_raystack;
const auto cornell_box = test::project_cornell_box;

TEST(Cli, HelpListsTheCommands)
{
    auto r = run_raystack({"--help"});
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_NE(r.out.find("render"), std::string::npos);
    EXPECT_NE(r.out.find("info"), std::string::npos);
    auto sub = run_raystack({"render", "--help"});
    EXPECT_EQ(sub.exit_code, 0);
    EXPECT_NE(sub.out.find("--spp"), std::string::npos);
    EXPECT_NE(sub.out.find("--integrator"), std::string::npos);
}

TEST(Cli, InfoNamesTheChosenDevice)
{
    auto r = run_raystack({"info", "--validate"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("[chosen]"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("maxStorageBufferRange"), std::string::npos) << r.out;
    EXPECT_EQ(r.err.find("validation"), std::string::npos) << r.err;
}

TEST(Cli, RendersPngAndExrThatAgree)
{
    fs::path dir = test::scratch_dir();
    auto png = run_raystack({"render", cornell_box(), "-o", (dir / "a.png").string(), "--width", "48", "--height", "40",
                             "--validate"});
    ASSERT_EQ(png.exit_code, 0) << png.err;
    EXPECT_NE(png.err.find("Mrays/s"), std::string::npos) << png.err;
    auto exr = run_raystack({"render", cornell_box(), "-o", (dir / "a.exr").string(), "--width", "48", "--height", "40",
                             "--validate"});
    ASSERT_EQ(exr.exit_code, 0) << exr.err;
    Image a = read_image(dir / "a.png");
    Image b = read_image(dir / "a.exr");
    ASSERT_EQ(a.width, 48u);
    ASSERT_EQ(a.height, 40u);
    ASSERT_EQ(b.width, 48u);
    double sum = 0.0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) {
        // The PNG is the EXR's radiance clamped and sRGB-encoded: within one 8-bit step.
        glm::u8vec3 expected = tonemap_pixel(b.pixels[i], {});
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(std::lround(srgb_encode(a.pixels[i][c]) * 255.0f), expected[c], 1) << "pixel " << i;
        sum += b.pixels[i].x + b.pixels[i].y + b.pixels[i].z;
    }
    EXPECT_GT(sum, 0.0) << "black image";
}

TEST(Cli, SharedCornellGetsOneDefaultLightAndShowsItsEmitter)
{
    auto shared = test::shared_dir();
    if (!shared)
        GTEST_SKIP() << "../shared is absent";
    fs::path dir = test::scratch_dir();
    auto r = run_raystack({"render", (*shared / "scenes/cornell/cornell.gltf").string(), "-o", (dir / "c.exr").string(),
                           "--width", "64", "--height", "64", "--validate"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::size_t first = r.err.find("default point light");
    ASSERT_NE(first, std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("default point light", first + 1), std::string::npos) << "said more than once: " << r.err;
    Image image = read_image(dir / "c.exr");
    // The emitter's radiance (18.387, 13.9873, 6.75357) shows where camera rays hit the ceiling quad.
    glm::vec3 brightest(0.0f);
    for (const glm::vec3& p : image.pixels)
        if (p.x > brightest.x)
            brightest = p;
    EXPECT_GE(brightest.x, 18.387f - 1e-3f);
    EXPECT_GT(brightest.x, brightest.y);
    EXPECT_GT(brightest.y, brightest.z);
    // Red wall on the left, green on the right (mid height).
    glm::vec3 left = image.at(6, 32), right = image.at(57, 32);
    EXPECT_GT(left.x, 2.0f * left.y) << "left wall should be red";
    EXPECT_GT(right.y, 2.0f * right.x) << "right wall should be green";
}

TEST(Cli, MissingSceneFile)
{
    fs::path dir = test::scratch_dir();
    auto r = run_raystack({"render", (dir / "nope.gltf").string(), "-o", (dir / "out.png").string()});
    expect_clean_failure(r, 1, "nope.gltf: no such file", dir / "out.png");
}

TEST(Cli, FailedRenderKeepsAnExistingImage)
{
    fs::path dir = test::scratch_dir();
    { std::ofstream(dir / "out.png") << "precious"; }
    auto r = run_raystack({"render", (dir / "nope.gltf").string(), "-o", (dir / "out.png").string()});
    EXPECT_EQ(r.exit_code, 1);
    std::ifstream in(dir / "out.png");
    std::string content;
    in >> content;
    EXPECT_EQ(content, "precious");
}

TEST(Cli, TruncatedGlb)
{
    auto models = test::assimp_gltf_dir();
    if (!models)
        GTEST_SKIP() << "assimp-testmodels is not installed";
    fs::path source = *models / "BoxTextured-glTF-Binary" / "BoxTextured.glb";
    if (!fs::exists(source))
        GTEST_SKIP() << source << " is absent";
    fs::path dir = test::scratch_dir();
    std::ifstream in(source, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(dir / "cut.glb", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    auto r = run_raystack({"render", (dir / "cut.glb").string(), "-o", (dir / "out.png").string()});
    expect_clean_failure(r, 1, "cut.glb", dir / "out.png");
}

TEST(Cli, IndexOutOfRange)
{
    // One triangle whose third index (7) points past the 3 vertices; buffer: 3 float3 positions + 3 u16.
    fs::path dir = test::scratch_dir();
    std::ofstream(dir / "bad.gltf") << R"({
  "asset": {"version": "2.0"},
  "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
)" + test::gltf_geometry(test::unit_triangle, {0, 1, 7}) + "\n}";
    auto r = run_raystack({"render", (dir / "bad.gltf").string(), "-o", (dir / "out.png").string()});
    expect_clean_failure(r, 1, "bad.gltf", dir / "out.png");
    EXPECT_NE(r.err.find("out of range"), std::string::npos) << r.err;
}

TEST(Cli, MalformedJson)
{
    fs::path dir = test::scratch_dir();
    std::ofstream(dir / "broken.gltf") << R"({"asset": {"version": "2.0"}, "meshes": [)";
    auto r = run_raystack({"render", (dir / "broken.gltf").string(), "-o", (dir / "out.png").string()});
    expect_clean_failure(r, 1, "broken.gltf", dir / "out.png");
}

TEST(Cli, BadOptionsAreUsageErrors)
{
    fs::path dir = test::scratch_dir();
    fs::path out = dir / "out.png";
    expect_clean_failure(run_raystack({"render", cornell_box(), "-o", out.string(), "--width", "0"}), 2, "--width", out);
    expect_clean_failure(run_raystack({"render", cornell_box(), "-o", out.string(), "--spp", "lots"}), 2, "--spp", out);
    expect_clean_failure(run_raystack({"render", cornell_box(), "-o", out.string(), "--bogus"}), 2, "--bogus", out);
    expect_clean_failure(run_raystack({"render", cornell_box(), "-o", out.string(), "--integrator", "magic"}), 2, "magic", out);
    expect_clean_failure(run_raystack({"render", cornell_box(), "-o", (dir / "out.jpg").string()}), 2, "out.jpg", dir / "out.jpg");
    expect_clean_failure(run_raystack({"render", cornell_box()}), 2, "--output", out);
}

TEST(Cli, UnknownDevice)
{
    fs::path dir = test::scratch_dir();
    auto r = run_raystack({"render", cornell_box(), "-o", (dir / "out.png").string(), "--device", "99"});
    expect_clean_failure(r, 1, "--device 99", dir / "out.png");
}

} // namespace
} // namespace rs
