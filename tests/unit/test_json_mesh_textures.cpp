// A native scene's glTF meshes keep their textures: every texture reference of a placed file's materials
// points at the same image as when the file is loaded alone, with several textured files in one scene
// (so the second file's textures follow the first's). Uses Debian's assimp-testmodels (skipped when absent).
#include <gtest/gtest.h>

#include <sstream>

#include "scene/gltf_loader.h"
#include "scene/json_scene_loader.h"
#include "support/test_support.h"

namespace rs {
namespace {

namespace fs = std::filesystem;

const Texture* base_color(const Scene& scene, const Material& m)
{
    if (!m.base_color_texture.present() || std::size_t(m.base_color_texture.texture) >= scene.textures.size())
        return nullptr;
    return &scene.textures[std::size_t(m.base_color_texture.texture)];
}

TEST(JsonMeshTextures, PlacedGltfFilesKeepTheirTextures)
{
    auto dir = test::assimp_gltf_dir();
    if (!dir)
        GTEST_SKIP() << "assimp-testmodels is not installed";
    const fs::path first = *dir / "BoxTexcoords-glTF/boxTexcoords.gltf";
    const fs::path second = *dir / "BoxTextured-glTF-Binary/BoxTextured.glb";
    std::ostringstream warnings;
    const Scene alone_first = load_gltf(first, warnings);
    const Scene alone_second = load_gltf(second, warnings);
    ASSERT_FALSE(alone_first.textures.empty());
    ASSERT_FALSE(alone_second.textures.empty());

    const std::string text = R"({"objects": [
        {"type": "mesh", "file": ")" + first.string() + R"("},
        {"type": "mesh", "file": ")" + second.string() + R"(", "transform": {"translate": [2, 0, 0]}}]})";
    const Scene scene = parse_json_scene(text, "gallery.json", fs::temp_directory_path(), warnings);
    ASSERT_EQ(scene.textures.size(), alone_first.textures.size() + alone_second.textures.size());

    // The scene's materials are the first file's, then the second's, in their order.
    ASSERT_EQ(scene.materials.size(), alone_first.materials.size() + alone_second.materials.size());
    int textured = 0;
    for (std::size_t i = 0; i < scene.materials.size(); ++i) {
        const bool from_first = i < alone_first.materials.size();
        const Scene& alone = from_first ? alone_first : alone_second;
        const Material& original = alone.materials[from_first ? i : i - alone_first.materials.size()];
        const Texture* expected = base_color(alone, original);
        const Texture* placed = base_color(scene, scene.materials[i]);
        ASSERT_EQ(expected == nullptr, placed == nullptr) << "material " << i;
        if (!expected)
            continue;
        ++textured;
        EXPECT_EQ(placed->width, expected->width) << "material " << i;
        EXPECT_EQ(placed->height, expected->height) << "material " << i;
        EXPECT_TRUE(placed->rgba == expected->rgba) << "material " << i << " samples another image";
    }
    EXPECT_GE(textured, 2);
}

} // namespace
} // namespace rs
