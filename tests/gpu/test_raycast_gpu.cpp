// The GPU `raycast` integrator against the independent CPU implementation (host/reference), pixel by pixel.
//
// Tolerance: the two run the same ray-triangle arithmetic, but the shader compiler may contract a*b+c into
// fused multiply-adds and evaluates pow, normalize and division with GPU precision, so results differ in
// the last bits; rarely that flips a decision at a triangle edge or a shadow boundary. So: every pixel but
// 0.5% must agree within 1e-3 relative (plus 1e-4 absolute), and the mean absolute difference over the
// image must stay under 2e-4.
#include <cmath>
#include <sstream>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "gpu/vulkan_context.h"
#include "packed/packed_scene.h"
#include "reference/raycast_reference.h"
#include "render/renderer.h"
#include "scene/scene_defaults.h"
#include "scene/gltf_loader.h"
#include "support/test_scenes.h"
#include "support/image_compare.h"
#include "support/test_support.h"

namespace rs {
namespace {


class RaycastGpu : public ::testing::Test {
protected:
    VulkanContext context{ContextOptions{true, std::nullopt}};
    void TearDown() override { EXPECT_EQ(context.validation_messages(), 0u) << "Vulkan validation messages"; }

    Image render(const PackedScene& packed, const gpu::FrameParams& frame, std::uint32_t spp, std::uint32_t batch)
    {
        Renderer renderer(context, packed, "raycast", frame);
        for (std::uint32_t done = 0; done < spp; done += batch)
            renderer.add_samples(std::min(batch, spp - done));
        EXPECT_EQ(renderer.counts().nonfinite_samples, 0u);
        return renderer.mean();
    }

    void expect_matches_cpu(const Scene& scene, std::uint32_t w, std::uint32_t h, std::uint32_t spp)
    {
        PackedScene packed = pack_scene(scene);
        gpu::FrameParams frame = make_frame_params(*scene.camera, packed, w, h, 7u, spp > 1);
        Image gpu_image = render(packed, frame, spp, spp);
        Image cpu_image = render_raycast_reference(packed, frame, spp);
        test::PixelComparison c = test::compare_pixels(gpu_image, cpu_image, 1e-3, 1e-4);
        EXPECT_LE(c.outlier_fraction, 0.005);
        EXPECT_LE(c.mean_abs_difference, 2e-4);
        EXPECT_GT(c.max_value, 0.05) << "the reference image is black: the test would prove nothing";
    }
};

TEST_F(RaycastGpu, ShowcaseMatchesCpuAtOneSamplePerPixel)
{
    expect_matches_cpu(test::showcase_scene(), 96, 64, 1);
}

TEST_F(RaycastGpu, ShowcaseMatchesCpuWithJitteredSamples)
{
    expect_matches_cpu(test::showcase_scene(), 64, 64, 4);
}

TEST_F(RaycastGpu, ProjectCornellBoxMatchesCpu)
{
    std::ostringstream notes;
    Scene scene = load_gltf(test::source_dir() / "scenes" / "cornell-box.gltf", notes);
    complete_scene(scene, notes);
    expect_matches_cpu(scene, 64, 64, 1);
}

TEST_F(RaycastGpu, ImageDoesNotDependOnBatching)
{
    Scene scene = test::showcase_scene();
    PackedScene packed = pack_scene(scene);
    gpu::FrameParams frame = make_frame_params(*scene.camera, packed, 40, 24, 3u, true);
    Image once = render(packed, frame, 6, 6);
    Image split = render(packed, frame, 6, 1);
    ASSERT_EQ(once.pixels.size(), split.pixels.size());
    for (std::size_t i = 0; i < once.pixels.size(); ++i)
        ASSERT_EQ(once.pixels[i], split.pixels[i]) << "pixel " << i;
}

TEST_F(RaycastGpu, ImageLargerThanOneTileIsComplete)
{
    // Tiles of Renderer::tile_size: a 300x20 image needs two, and both halves must match the CPU.
    Scene scene = test::showcase_scene();
    expect_matches_cpu(scene, Renderer::tile_size + 44, 20, 1);
}

// A white quad at y = 0 under a point light at height 2, the foot point at the image centre; optionally a
// small blocker at height `blocker_y` over the foot point, out of the camera's line of sight.
Scene foot_point_scene(std::optional<float> blocker_y)
{
    Scene scene;
    Material white;
    white.base_color = glm::vec3(1.0f);
    white.metallic = 0.0f;
    white.specular = 0.0f;
    scene.materials = {white};
    test::add_mesh(scene, test::quad_mesh({-10, 0, 10}, {20, 0, 0}, {0, 0, -20}, 0));
    if (blocker_y)
        test::add_mesh(scene, test::quad_mesh({-0.05f, *blocker_y, -0.05f}, {0.1f, 0, 0}, {0, 0, 0.1f}, 0));
    Light light;
    light.position = {0.0f, 2.0f, 0.0f};
    light.intensity = 8.0f;
    scene.lights = {light};
    scene.camera = test::look_at({0.0f, 5.0f, 3.0f}, {0.0f, 0.0f, 0.0f}, {0, 1, 0}, 10.0f);
    return scene;
}

TEST_F(RaycastGpu, ShadowRaysStopAtTheLight)
{
    // A blocker just below the light shadows the foot point; one just above it does not.
    for (float y : {1.95f, 2.05f}) {
        Scene scene = foot_point_scene(y);
        PackedScene packed = pack_scene(scene);
        gpu::FrameParams frame = make_frame_params(*scene.camera, packed, 33, 33, 0u, false);
        Image image = render(packed, frame, 1, 1);
        float ka = packed.materials[0].ambient.x, kd = packed.materials[0].diffuse.x;
        // The centre pixel sees the floor at the origin: n.l = 1, distance 2.
        float expected = y < 2.0f ? ka : ka + kd * 8.0f / 4.0f;
        EXPECT_NEAR(image.at(16, 16).x, expected, 1e-3f) << "blocker at height " << y;
    }
}

TEST_F(RaycastGpu, PointLightIrradianceIsAnalytic)
{
    // Without blocker: the centre pixel shows ka Ia + kd I / h^2 with I = 8 W/sr, h = 2 m, n.l = 1.
    Scene scene = foot_point_scene(std::nullopt);
    PackedScene packed = pack_scene(scene);
    gpu::FrameParams frame = make_frame_params(*scene.camera, packed, 33, 33, 0u, false);
    Image image = render(packed, frame, 1, 1);
    glm::vec3 ka = glm::vec3(packed.materials[0].ambient);
    glm::vec3 kd = glm::vec3(packed.materials[0].diffuse);
    glm::vec3 centre = image.at(16, 16);
    for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(centre[c], ka[c] + kd[c] * 8.0f / 4.0f, 1e-3f * (1.0f + centre[c]));
}

} // namespace
} // namespace rs
