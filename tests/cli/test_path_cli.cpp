// `raystack render --integrator path` as a user runs it: the time limit, the environment and lens
// options, one clear line for each kind of bad input, and `raystack compare`.
#include <chrono>
#include <fstream>

#include <gtest/gtest.h>

#include "image/image_io.h"
#include "support/cli_expectations.h"
#include "support/test_support.h"

namespace rs {
namespace {

namespace fs = std::filesystem;
using test::expect_one_error_line;
using test::line_count;
using test::run_raystack;
const auto cornell_box = test::project_cornell_box;

TEST(PathCli, TimeLimitStopsBeforeTheSamples)
{
    fs::path out = test::scratch_dir() / "timed.exr";
    auto start = std::chrono::steady_clock::now();
    auto r = run_raystack({"render", cornell_box(), "-o", out.string(), "--integrator", "path", "--width", "24",
                           "--spp", "1000000", "--time", "1"});
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("--time 1 s reached after"), std::string::npos) << r.err;
    // The limit counts from the start; a chunk in flight may finish past it.
    EXPECT_LT(seconds, 20.0);
    Image image = read_image(out);
    EXPECT_EQ(image.width, 24u);
}

TEST(PathCli, EnvironmentOptions)
{
    fs::path dir = test::scratch_dir();
    // A 4 x 2 map; the Cornell box is closed except towards the camera, which sees the map around it.
    Image map(4, 2);
    for (glm::vec3& p : map.pixels)
        p = glm::vec3(0.5f, 0.25f, 1.0f);
    write_image(dir / "sky.exr", map);
    fs::path out = dir / "lit.exr";
    auto r = run_raystack({"render", cornell_box(), "-o", out.string(), "--integrator", "path", "--width", "16",
                           "--spp", "2", "--environment", (dir / "sky.exr").string(), "--environment-rotation", "90"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(out));

    expect_one_error_line(run_raystack({"render", cornell_box(), "-o", out.string(), "--integrator", "path",
                                        "--environment", (dir / "missing.hdr").string()}),
                          2, "missing.hdr");
    expect_one_error_line(run_raystack({"render", cornell_box(), "-o", out.string(), "--integrator", "path",
                                        "--environment-color", "1,2"}),
                          2, "--environment-color");
    std::ofstream(dir / "broken.hdr") << "not a Radiance file";
    expect_one_error_line(run_raystack({"render", cornell_box(), "-o", (dir / "never.exr").string(), "--integrator",
                                        "path", "--environment", (dir / "broken.hdr").string()}),
                          1, "broken.hdr");
    EXPECT_FALSE(fs::exists(dir / "never.exr"));
}

TEST(PathCli, ConstantEnvironmentIsSeenAroundTheBox)
{
    // Camera rays that miss the box see the constant radiance exactly: the corner pixel of the image.
    fs::path out = test::scratch_dir() / "grey.exr";
    auto r = run_raystack({"render", cornell_box(), "-o", out.string(), "--integrator", "path", "--width", "64",
                           "--spp", "1", "--environment-color", "0.25,0.5,0.75"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    Image image = read_image(out);
    EXPECT_EQ(image.at(0, 0), glm::vec3(0.25f, 0.5f, 0.75f));
}

TEST(PathCli, CompareReportsTheMetrics)
{
    fs::path dir = test::scratch_dir();
    Image a(4, 4), b(2, 2);
    for (glm::vec3& p : a.pixels)
        p = glm::vec3(1.1f);
    for (glm::vec3& p : b.pixels)
        p = glm::vec3(1.0f);
    write_image(dir / "a.exr", a);
    write_image(dir / "b.exr", b);
    // a is box-averaged to b's size first; relMSE = 0.1^2 / (1 + 0.01).
    auto r = run_raystack({"compare", (dir / "a.exr").string(), (dir / "b.exr").string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("rmse 0.1"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("relmse 0.0099"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("lum_ratio 1.1"), std::string::npos) << r.out;
    expect_one_error_line(run_raystack({"compare", (dir / "a.exr").string(), (dir / "none.exr").string()}), 1,
                          "none.exr");
}

} // namespace
} // namespace rs
