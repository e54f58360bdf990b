// `raystack render --scene N` picks which of a glTF file's scenes is rendered (glTF 2.0, 3.5.1: without
// `scene` the file has no default and raystack takes scene 0). The file here has two scenes of different
// sizes, so `--stats`' triangle count tells which one was loaded.
#include <fstream>

#include <gtest/gtest.h>

#include "support/cli_expectations.h"
#include "support/gltf_geometry.h"
#include "support/test_support.h"

namespace rs {
namespace {

namespace fs = std::filesystem;

// Scene 0: one triangle; scene 1 (the file's default): a quad of two triangles. Buffer: 4 float3 positions
// then the u16 indices 0 1 2 0 2 3.
fs::path two_scene_file()
{
    fs::path file = test::scratch_dir() / "two_scenes.gltf";
    std::ofstream(file) << R"({
  "asset": {"version": "2.0"},
  "scene": 1,
  "scenes": [{"nodes": [0]}, {"nodes": [1]}],
  "nodes": [{"mesh": 0}, {"mesh": 1}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]},
             {"primitives": [{"attributes": {"POSITION": 0}, "indices": 2}]}],
)" + test::gltf_geometry({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {0, 1, 2, 0, 2, 3}, {3, 6}) + "\n}";
    return file;
}

std::string render_stats(const fs::path& file, const std::vector<std::string>& extra, int& exit_code)
{
    std::vector<std::string> args = {"render", file.string(), "-o", (file.parent_path() / "out.png").string(),
                                     "--width", "8", "--height", "8", "--spp", "1", "--integrator", "raycast", "--stats"};
    args.insert(args.end(), extra.begin(), extra.end());
    test::CommandResult r = test::run_raystack(args);
    exit_code = r.exit_code;
    return r.err;
}

TEST(SceneIndexCli, DefaultSceneAndSceneOptionChooseTheScene)
{
    fs::path file = two_scene_file();
    int code = -1;
    std::string err = render_stats(file, {}, code);
    EXPECT_EQ(code, 0) << err;
    EXPECT_NE(err.find("BVH over 2 triangles"), std::string::npos) << "the file's default scene, 1:\n" << err;
    err = render_stats(file, {"--scene", "0"}, code);
    EXPECT_EQ(code, 0) << err;
    EXPECT_NE(err.find("BVH over 1 triangles"), std::string::npos) << "--scene 0:\n" << err;
    err = render_stats(file, {"--scene", "1"}, code);
    EXPECT_EQ(code, 0) << err;
    EXPECT_NE(err.find("BVH over 2 triangles"), std::string::npos) << "--scene 1:\n" << err;
}

TEST(SceneIndexCli, SceneOutOfRangeIsOneErrorLine)
{
    fs::path file = two_scene_file();
    fs::path out = file.parent_path() / "missing.png";
    test::CommandResult r = test::run_raystack({"render", file.string(), "-o", out.string(), "--scene", "2"});
    test::expect_clean_failure(r, 1, "--scene 2", out);
    EXPECT_NE(r.err.find("0 to 1"), std::string::npos) << r.err;
}

} // namespace
} // namespace rs
