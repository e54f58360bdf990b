// `raystack render --textures auto|buffers|bindless` (docs/textures.md): bindless on a device without
// descriptor indexing is one error line and exit 1; auto takes the path the device has, which --stats names.
// On Mesa 22.3 (the system lavapipe) that is buffers; on a device with descriptor indexing (Mesa 25) bindless.
#include <gtest/gtest.h>

#include "support/cli_expectations.h"
#include "support/test_support.h"

namespace rs {
namespace {

namespace fs = std::filesystem;

bool device_has_bindless_textures()
{
    auto r = test::run_raystack({"info"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.out.find("bindless textures: yes") != std::string::npos;
}

// A glTF with a baseColor texture: Debian's assimp-testmodels' BoxTextured.
std::optional<fs::path> textured_box()
{
    auto dir = test::assimp_gltf_dir();
    if (!dir || !fs::exists(*dir / "BoxTextured-glTF-Binary/BoxTextured.glb"))
        return std::nullopt;
    return *dir / "BoxTextured-glTF-Binary/BoxTextured.glb";
}

TEST(TexturesCli, BindlessWithoutDescriptorIndexingIsOneErrorLine)
{
    if (device_has_bindless_textures())
        GTEST_SKIP() << "this device has descriptor indexing: --textures bindless renders (TexturesCli.AutoTakes...)";
    fs::path out = test::scratch_dir() / "out.png";
    auto r = test::run_raystack({"render", test::project_cornell_box(), "-o", out.string(), "--width", "16",
                                 "--textures", "bindless"});
    test::expect_clean_failure(r, 1, "--textures bindless", out);
    EXPECT_NE(r.err.find("descriptor indexing"), std::string::npos) << r.err;
}

TEST(TexturesCli, AutoTakesThePathTheDeviceHasAndStatsNamesIt)
{
    auto box = textured_box();
    if (!box)
        GTEST_SKIP() << "assimp-testmodels (BoxTextured.glb) is not installed";
    const bool bindless = device_has_bindless_textures();
    fs::path dir = test::scratch_dir();
    auto r = test::run_raystack({"render", box->string(), "-o", (dir / "auto.png").string(), "--width", "16", "--stats",
                                 "--validate"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find(bindless ? "textures: bindless (--textures auto)" : "textures: buffers (--textures auto)"),
              std::string::npos)
        << r.err;
    auto b = test::run_raystack({"render", box->string(), "-o", (dir / "buffers.png").string(), "--width", "16",
                                 "--stats", "--textures", "buffers"});
    ASSERT_EQ(b.exit_code, 0) << b.err;
    EXPECT_NE(b.err.find("textures: buffers (--textures buffers)"), std::string::npos) << b.err;
    if (bindless) {
        auto c = test::run_raystack({"render", box->string(), "-o", (dir / "bindless.png").string(), "--width", "16",
                                     "--stats", "--validate", "--textures", "bindless"});
        ASSERT_EQ(c.exit_code, 0) << c.err;
        EXPECT_NE(c.err.find("textures: bindless (--textures bindless): 1 image(s)"), std::string::npos) << c.err;
    }
}

TEST(TexturesCli, UnknownTexturePathIsAUsageError)
{
    fs::path out = test::scratch_dir() / "out.png";
    test::expect_clean_failure(
        test::run_raystack({"render", test::project_cornell_box(), "-o", out.string(), "--textures", "gpu"}), 2, "gpu", out);
}

} // namespace
} // namespace rs
