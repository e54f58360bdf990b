// The frame of the GPU tests of the bindless texture path (render/bindless_textures.h, docs/textures.md): a
// fixture whose Vulkan context has the validation layers on, which skips a test, with the reason, where the
// device has no descriptor indexing for sampled images (Mesa 22.3's lavapipe, the system driver CI runs),
// and checks after every test that ran that the layers stayed silent; and renders of one scene on either
// texture path. Header-only so that every test binary can use it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "gpu/vulkan_context.h"
#include "image/image.h"
#include "packed/packed_scene.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace rs::test {

class BindlessTextureTest : public ::testing::Test {
protected:
    void SetUp() override
    {
        if (!context.bindless_textures_enabled())
            GTEST_SKIP() << context.info().name << " (" << context.info().driver_info
                         << ") has no descriptor indexing for sampled images, so no bindless textures (Mesa 22.3's "
                            "lavapipe); run on Mesa 25: tools/mesa_side_by_side.sh run <rs_gpu_tests> "
                            "--gtest_filter='BindlessTexturesGpu.*'";
    }

    // Also after a test that stopped at a fatal failure: what it submitted was still validated.
    void TearDown() override
    {
        if (!IsSkipped()) {
            EXPECT_EQ(context.validation_messages(), 0u);
        }
    }

    VulkanContext context{ContextOptions{true, std::nullopt}};
};

// One sample per pixel of `integrator` on texture path `path`, which the renderer must have taken.
inline Image render_on_texture_path(const VulkanContext& context, const Scene& scene, const std::string& integrator,
                                    std::uint32_t size, TexturePath path)
{
    PackedScene packed = pack_scene(scene);
    Renderer renderer(context, packed, integrator, make_frame_params(*scene.camera, packed, size, size, 1u, false), path);
    EXPECT_EQ(renderer.texture_path(), path);
    renderer.add_samples(1);
    return renderer.mean();
}

// scene_with(true) through raycast on the bindless path and on the buffer path, and scene_with(false), the
// scene without the texture under test, on the buffer path: what the texel values are read from and what
// shows that the texture matters.
struct TexturePathRenders {
    Image bindless;
    Image buffers;
    Image without;
};

template <typename SceneWith>
TexturePathRenders render_texture_paths(const VulkanContext& context, const SceneWith& scene_with, std::uint32_t size)
{
    return {render_on_texture_path(context, scene_with(true), "raycast", size, TexturePath::bindless),
            render_on_texture_path(context, scene_with(true), "raycast", size, TexturePath::buffers),
            render_on_texture_path(context, scene_with(false), "raycast", size, TexturePath::buffers)};
}

} // namespace rs::test
