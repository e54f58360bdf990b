// Instancing on the GPU (docs/instancing.md): a mesh placed five times (rotation, non-uniform scale,
// mirrors) renders as the same scene flattened into world space, and as the CPU reference traversing the
// same two levels.
//
// Tolerance: instanced primitives are intersected in object space, flattened ones in world space, so a ray
// that grazes an edge may be decided differently and hit points differ in the last bits. So: at most 1% of
// the pixels may differ by more than 1e-3 relative (plus 1e-4 absolute), and the mean absolute difference
// must stay under 1e-3.
#include <gtest/gtest.h>

#include "gpu/vulkan_context.h"
#include "packed/packed_scene.h"
#include "reference/raycast_reference.h"
#include "render/renderer.h"
#include "support/image_compare.h"
#include "support/instanced_scene.h"

namespace rs {
namespace {

class InstancingGpu : public ::testing::Test {
protected:
    VulkanContext context{ContextOptions{true, std::nullopt}};
    void TearDown() override { EXPECT_EQ(context.validation_messages(), 0u) << "Vulkan validation messages"; }

    Image render(const Scene& scene, const PackedScene& packed, const std::string& integrator, std::uint32_t spp)
    {
        gpu::FrameParams frame = make_frame_params(*scene.camera, packed, 64, 48, 3u, spp > 1);
        Renderer renderer(context, packed, integrator, frame);
        renderer.add_samples(spp);
        EXPECT_EQ(renderer.counts().nonfinite_samples, 0u);
        EXPECT_EQ(renderer.counts().truncated_invocations, 0u);
        return renderer.mean();
    }

    void expect_instanced_matches_flattened(const std::string& integrator, std::uint32_t spp, double outliers)
    {
        const Scene scene = test::instanced_scene();
        const PackedScene instanced = pack_scene(scene);
        const PackedScene flat = pack_scene(scene, {}, Instancing::never);
        ASSERT_EQ(instanced.instancing.instances, test::instanced_scene_placements().size() + 1);
        const Image a = render(scene, instanced, integrator, spp);
        const Image b = render(scene, flat, integrator, spp);
        const test::PixelComparison c = test::compare_pixels(a, b, 1e-3, 1e-4);
        EXPECT_LE(c.outlier_fraction, outliers) << integrator;
        EXPECT_LE(c.mean_abs_difference, 1e-3) << integrator;
        EXPECT_GT(c.max_value, 0.05) << "the flattened image is black: the test would prove nothing";
    }
};

TEST_F(InstancingGpu, RaycastInstancedMatchesFlattened) { expect_instanced_matches_flattened("raycast", 1, 0.01); }

TEST_F(InstancingGpu, WhittedInstancedMatchesFlattened) { expect_instanced_matches_flattened("whitted", 1, 0.01); }

// Paths branch on every bounce's hit point, so the same random numbers can lead a few paths elsewhere.
TEST_F(InstancingGpu, PathInstancedMatchesFlattened) { expect_instanced_matches_flattened("path", 2, 0.03); }

TEST_F(InstancingGpu, RaycastInstancedMatchesCpuReference)
{
    const Scene scene = test::instanced_scene();
    const PackedScene packed = pack_scene(scene);
    ASSERT_GT(packed.instancing.instances, 0u);
    gpu::FrameParams frame = make_frame_params(*scene.camera, packed, 64, 48, 3u, false);
    Renderer renderer(context, packed, "raycast", frame);
    renderer.add_samples(1);
    const Image gpu_image = renderer.mean();
    const Image cpu_image = render_raycast_reference(packed, frame, 1);
    const test::PixelComparison c = test::compare_pixels(gpu_image, cpu_image, 1e-3, 1e-4);
    EXPECT_LE(c.outlier_fraction, 0.01);
    EXPECT_LE(c.mean_abs_difference, 1e-3);
    EXPECT_GT(c.max_value, 0.05);
}

} // namespace
} // namespace rs
