// glTF extensions as a user meets them through `raystack render` (host/scene/gltf_loader.cpp): an extension
// raystack does not know is one warning line however often the file uses it, and the image is rendered; an
// extension in extensionsRequired that raystack cannot honour is one error line naming it, exit status 1,
// and no output file (glTF 2.0, 3.12: a loader must refuse a file whose required extensions it lacks).
#include <fstream>

#include <gtest/gtest.h>

#include "support/cli_expectations.h"
#include "support/gltf_geometry.h"
#include "support/test_support.h"

namespace rs {
namespace {

namespace fs = std::filesystem;

// One triangle facing +z (positions (0,0,0), (1,0,0), (0,1,0), indices 0 1 2), materials and extension lists
// from the arguments.
std::string triangle_gltf(const std::string& materials, const std::string& extension_lists)
{
    return R"({
  "asset": {"version": "2.0"},)" + extension_lists + R"(
  "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
  "materials": )" + materials + ",\n" + test::gltf_geometry(test::unit_triangle, {0, 1, 2}) + "\n}";
}

std::size_t occurrences(const std::string& s, const std::string& what)
{
    std::size_t n = 0;
    for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1))
        ++n;
    return n;
}

TEST(GltfExtensionsCli, RequiredExtensionItCannotHonourIsOneErrorLine)
{
    fs::path dir = test::scratch_dir();
    std::ofstream(dir / "draco.gltf") << triangle_gltf(
        R"([{"extensions": {"KHR_materials_clearcoat": {"clearcoatFactor": 1}}}])",
        R"(
  "extensionsUsed": ["KHR_materials_clearcoat", "KHR_draco_mesh_compression"],
  "extensionsRequired": ["KHR_materials_clearcoat", "KHR_draco_mesh_compression"],)");
    auto r = test::run_raystack({"render", (dir / "draco.gltf").string(), "-o", (dir / "out.png").string(),
                                 "--width", "16", "--height", "16"});
    test::expect_clean_failure(r, 1, "draco.gltf: extensionsRequired: extension KHR_draco_mesh_compression is not supported",
                               dir / "out.png");
    EXPECT_EQ(r.err.find("KHR_materials_clearcoat"), std::string::npos) << "a supported extension was named:\n" << r.err;
}

TEST(GltfExtensionsCli, UnknownExtensionIsWarnedOnceAndTheFileRenders)
{
    // KHR_materials_sheen on both materials, on the node and in extensionsUsed: one warning line for it.
    fs::path dir = test::scratch_dir();
    std::string text = triangle_gltf(
        R"([{"extensions": {"KHR_materials_sheen": {"sheenColorFactor": [1, 1, 1]}}},
               {"extensions": {"KHR_materials_sheen": {}}}])",
        R"(
  "extensionsUsed": ["KHR_materials_sheen"],)");
    text.replace(text.find(R"({"mesh": 0})"), 11, R"({"mesh": 0, "extensions": {"KHR_materials_sheen": {}}})");
    std::ofstream(dir / "sheen.gltf") << text;
    auto r = test::run_raystack({"render", (dir / "sheen.gltf").string(), "-o", (dir / "out.png").string(),
                                 "--width", "16", "--height", "16"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(dir / "out.png"));
    EXPECT_EQ(occurrences(r.err, "KHR_materials_sheen"), 1u) << r.err;
    EXPECT_EQ(r.err.find("error"), std::string::npos) << r.err;
}

} // namespace
} // namespace rs
