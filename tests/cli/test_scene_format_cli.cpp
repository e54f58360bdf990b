// raystack render with native JSON scene files: the file's render settings as defaults that options
// override, whitted's options and its report of dropped branches, the project's scenes, and one clear
// line with the JSON path and a non-zero exit for each kind of bad scene file.
#include <fstream>

#include <gtest/gtest.h>

#include "image/image_io.h"
#include "support/cli_expectations.h"
#include "support/test_support.h"

namespace rs {
namespace {

using test::line_count;

namespace fs = std::filesystem;
using test::run_raystack;


fs::path write(const fs::path& dir, const std::string& name, const std::string& text)
{
    std::ofstream(dir / name) << text;
    return dir / name;
}

const char* small_scene = R"({
  "camera": {"position": [0, 1, 4], "look_at": [0, 0.5, 0]},
  "render": {"integrator": "whitted", "width": 20, "height": 12, "max_depth": 3, "glossy_rays": 20},
  "environment": {"color": 0.5},
  "materials": [{"name": "floor", "kd": 0.5, "k_refl": 0.4, "glossy_exponent": 30}, {"name": "glass", "k_refl": 1, "k_trans": 1, "fresnel": true}],
  "objects": [{"type": "plane", "normal": [0, 1, 0], "size": 20, "material": "floor"},
              {"type": "sphere", "center": [0, 0.5, 0], "radius": 0.5, "material": "glass"}],
  "lights": [{"type": "quad", "corner": [-0.5, 3, -0.5], "edge_u": [1, 0, 0], "edge_v": [0, 0, 1], "radiance": 4}]
})";

TEST(SceneFormatCli, FileSettingsAreDefaultsThatOptionsOverride)
{
    fs::path dir = test::scratch_dir();
    fs::path scene = write(dir, "small.json", small_scene);
    auto r = run_raystack({"render", scene.string(), "-o", (dir / "a.exr").string(), "--validate"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    Image a = read_image(dir / "a.exr");
    EXPECT_EQ(a.width, 20u);
    EXPECT_EQ(a.height, 12u);
    EXPECT_NE(r.err.find("whitted"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("max depth 3"), std::string::npos) << r.err;
    // 20 glossy rays per floor hit overflow the 16-entry ray stack: the drops are reported.
    EXPECT_NE(r.err.find("branch(es) dropped"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find(" 0 branch(es) dropped"), std::string::npos) << r.err;

    auto o = run_raystack({"render", scene.string(), "-o", (dir / "b.exr").string(), "--width", "16", "--height", "8",
                           "--max-depth", "1", "--min-contribution", "0.01", "--glossy-rays", "4", "--shadow-rays", "2"});
    ASSERT_EQ(o.exit_code, 0) << o.err;
    Image b = read_image(dir / "b.exr");
    EXPECT_EQ(b.width, 16u);
    EXPECT_EQ(b.height, 8u);
    EXPECT_NE(o.err.find("max depth 1, min contribution 0.01, 0 branch(es) dropped"), std::string::npos) << o.err;

    auto c = run_raystack({"render", scene.string(), "-o", (dir / "c.exr").string(), "--integrator", "raycast"});
    ASSERT_EQ(c.exit_code, 0) << c.err;
    EXPECT_NE(c.err.find("raycast"), std::string::npos) << c.err;
    EXPECT_EQ(c.err.find("ray tree"), std::string::npos) << c.err;
}

TEST(SceneFormatCli, SamplerComesFromTheFileUnlessTheCommandLineSaysOtherwise)
{
    // The path tracer's two samplers give different images of the same scene, seed and spp; the file's
    // "sampler" picks one and --sampler overrides it.
    fs::path dir = test::scratch_dir();
    std::string text = small_scene;
    const std::string whitted = R"("integrator": "whitted")";
    text.replace(text.find(whitted), whitted.size(), R"("integrator": "path", "spp": 4, "sampler": "independent")");
    fs::path scene = write(dir, "sampled.json", text);
    auto render = [&](const std::string& name, std::vector<std::string> extra) {
        std::vector<std::string> args{"render", scene.string(), "-o", (dir / name).string()};
        args.insert(args.end(), extra.begin(), extra.end());
        auto r = run_raystack(args);
        EXPECT_EQ(r.exit_code, 0) << r.err;
        return read_image(dir / name).pixels;
    };
    const auto file = render("file.exr", {});
    const auto independent = render("independent.exr", {"--sampler", "independent"});
    const auto sobol = render("sobol.exr", {"--sampler", "sobol"});
    EXPECT_EQ(file, independent);
    EXPECT_NE(file, sobol);
    auto bad = run_raystack({"render", scene.string(), "-o", (dir / "x.exr").string(), "--sampler", "halton"});
    EXPECT_EQ(bad.exit_code, 2) << bad.err;
    EXPECT_NE(bad.err.find("--sampler"), std::string::npos) << bad.err;
}

TEST(SceneFormatCli, BadWhittedOptionsAreUsageErrors)
{
    fs::path dir = test::scratch_dir();
    fs::path scene = write(dir, "small.json", small_scene);
    for (auto [option, value] : {std::pair{"--max-depth", "65"}, {"--min-contribution", "-1"}, {"--shadow-rays", "0"},
                                 {"--glossy-rays", "many"}}) {
        auto r = run_raystack({"render", scene.string(), "-o", (dir / "x.png").string(), option, value});
        EXPECT_EQ(r.exit_code, 2) << option << " " << value << ": " << r.err;
        EXPECT_EQ(line_count(r.err), 1) << r.err;
        EXPECT_NE(r.err.find(option), std::string::npos) << r.err;
    }
}

// Each bad file: exit status 1, one line with the file name and the JSON path, no image.
TEST(SceneFormatCli, BadSceneFilesNameTheJsonPath)
{
    fs::path dir = test::scratch_dir();
    const std::pair<const char*, const char*> cases[] = {
        {R"({"materials": [{"kd": 1}, {"ior": 0}]})", "materials[1].ior: expected a number > 0"},
        {R"({"objects": [{"type": "sphere", "center": [0, 0], "radius": 1, "material": 0}]})", "objects[0].center: expected an array of 3 numbers"},
        {R"({"lights": [{"type": "point", "position": [0, 1, 0], "colour": [1, 1, 1]}]})", "lights[0].colour: unknown key"},
        {R"({"render": {"integrator": "magic"}})", "render.integrator: unknown integrator 'magic'"},
        {R"({"render": {"width": -3}})", "render.width: expected an integer in [1, 16384]"},
        {R"({"camera": {"position": [0, 0, 0], "look_at": [0, 0, -1], "aperture": -1}})", "camera.aperture: expected a number >= 0"},
        {"{\n  \"materials\": [\n    {\"kd\": 1,}\n  ]\n}", "line 3, column"},
        {"", "syntax error"},
    };
    int i = 0;
    for (const auto& [text, message] : cases) {
        std::string name = "bad" + std::to_string(i++) + ".json";
        fs::path scene = write(dir, name, text);
        fs::path out = dir / "out.png";
        auto r = run_raystack({"render", scene.string(), "-o", out.string()});
        EXPECT_EQ(r.exit_code, 1) << text << ": " << r.err;
        EXPECT_EQ(line_count(r.err), 1) << r.err;
        EXPECT_EQ(r.err.rfind("raystack: error: ", 0), 0u) << r.err;
        EXPECT_NE(r.err.find(name + ": "), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
        EXPECT_FALSE(fs::exists(out));
    }
}

// The scenes the README shows render with their own settings (at a small size here).
TEST(SceneFormatCli, ProjectScenesRender)
{
    fs::path dir = test::scratch_dir();
    for (const char* name : {"whitted-1980.json", "total-internal-reflection.json", "fresnel.json", "soft-shadows-glossy.json"}) {
        fs::path scene = test::source_dir() / "scenes" / name;
        ASSERT_TRUE(fs::exists(scene)) << scene;
        auto r = run_raystack({"render", scene.string(), "-o", (dir / "s.exr").string(), "--width", "32", "--height",
                               "24", "--spp", "1", "--validate"});
        ASSERT_EQ(r.exit_code, 0) << name << ": " << r.err;
        Image image = read_image(dir / "s.exr");
        double sum = 0.0;
        for (const glm::vec3& p : image.pixels)
            sum += p.x + p.y + p.z;
        EXPECT_GT(sum, 1.0) << name << " renders black";
    }
}

} // namespace
} // namespace rs
