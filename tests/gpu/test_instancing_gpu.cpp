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
#include "packed/device_bvh.h"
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

    // The GPU raycast image against the CPU reference traversing the same two levels.
    static void expect_matches_cpu_reference(const Image& gpu_image, const PackedScene& packed, const gpu::FrameParams& frame)
    {
        const Image cpu_image = render_raycast_reference(packed, frame, 1);
        const test::PixelComparison c = test::compare_pixels(gpu_image, cpu_image, 1e-3, 1e-4);
        EXPECT_LE(c.outlier_fraction, 0.01);
        EXPECT_LE(c.mean_abs_difference, 1e-3);
        EXPECT_GT(c.max_value, 0.05);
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
    expect_matches_cpu_reference(renderer.mean(), packed, frame);
}

// Issue 6: a thousand placements of a 100k-triangle mesh render on lavapipe in about the memory of one copy.
// The bound is the scene packed with the mesh placed once (its triangles and BLAS, what a single-level BVH
// stores) plus one Instance record per placement and a top level of at most 2n - 1 nodes, with 25% to spare
// for the fixed buffers (frame, accumulation, counters); flattened, the same scene would take a thousand
// copies. The image is checked against the CPU reference traversing the same two levels.
TEST_F(InstancingGpu, ThousandInstancesOfA100kTriangleMeshRenderInTheMemoryOfOneCopy)
{
    constexpr int columns = 40, rows = 25;
    Scene scene;
    Material floor;
    floor.base_color = glm::vec3(0.5f);
    Material lump;
    lump.base_color = glm::vec3(0.7f, 0.4f, 0.3f);
    scene.materials = {floor, lump};
    test::add_mesh(scene, test::quad_mesh({-25.0f, 0.0f, 15.0f}, {50.0f, 0.0f, 0.0f}, {0.0f, 0.0f, -30.0f}, 0));
    // 2 x 250 x (201 - 1) = 100000 triangles: the poles' rings are single triangles.
    scene.meshes.push_back(test::sphere_mesh({0.0f, 0.0f, 0.0f}, 0.4f, 250, 201, 1));
    ASSERT_EQ(scene.meshes[1].triangles.size(), 100000u);
    Light sun;
    sun.kind = Light::Kind::directional;
    sun.direction = glm::normalize(glm::vec3(-0.4f, -1.0f, -0.3f));
    sun.intensity = 2.0f;
    scene.lights = {sun};
    scene.camera = test::look_at({0.0f, 12.0f, 14.0f}, {0.0f, 0.0f, -6.0f}, {0.0f, 1.0f, 0.0f}, 60.0f);

    Scene single = scene; // the mesh placed once: one copy and its BLAS
    single.instances.push_back({1u, glm::mat4(1.0f)});
    for (int z = 0; z < rows; ++z)
        for (int x = 0; x < columns; ++x) {
            const float s = 0.6f + 0.1f * float((x * 7 + z * 3) % 5); // some variety in size and squash
            glm::mat4 m = glm::translate(glm::mat4(1.0f), glm::vec3(float(x - columns / 2) + 0.5f, 0.4f * s, 5.0f - float(z)));
            m = glm::scale(glm::rotate(m, float(x + z), glm::vec3(0, 1, 0)), glm::vec3(s, s * (x % 2 ? 0.8f : 1.0f), s));
            scene.instances.push_back({1u, m});
        }
    ASSERT_EQ(scene.instances.size(), 1u + columns * rows);

    const PackedScene one = pack_scene(single);
    ASSERT_EQ(one.instancing.instances, 0u);
    const PackedScene packed = pack_scene(scene);
    EXPECT_EQ(packed.instancing.instanced_meshes, 1u);
    EXPECT_EQ(packed.instancing.instances, std::size_t(columns * rows) + 1); // and the world BLAS (the floor)
    EXPECT_EQ(packed.instancing.blas_triangles, 100000u);
    EXPECT_EQ(packed.instancing.instanced_triangles, std::size_t(columns * rows) * 100000u);

    gpu::FrameParams frame = make_frame_params(*scene.camera, packed, 64, 64, 3u, false);
    Renderer renderer(context, packed, "raycast", frame);
    renderer.add_samples(1);
    std::uint64_t device_bytes = 0;
    for (const Renderer::DeviceBuffer& b : renderer.device_buffers())
        device_bytes += b.bytes;
    const std::uint64_t copy_bytes = device_bvh(one).nodes.size() * sizeof(gpu::WideBvhNode) +
                                     one.triangles.size() * sizeof(gpu::Triangle) +
                                     one.shading.size() * sizeof(gpu::TriangleShading) +
                                     one.texcoords.size() * sizeof(gpu::TriangleTexcoords);
    const std::uint64_t placements = columns * rows;
    // A top level over placements + 1 instances needs at least placements / 3 4-wide nodes (one leaf each).
    const std::uint64_t ideal = copy_bytes + (placements + 1) * sizeof(gpu::Instance) + (placements / 3 + 1) * sizeof(gpu::WideBvhNode);
    EXPECT_LE(double(device_bytes), 1.25 * double(ideal)) << device_bytes << " bytes on the device";
    EXPECT_LT(device_bytes, placements * copy_bytes / 100) << "the flattened scene would take " << placements * copy_bytes;

    expect_matches_cpu_reference(renderer.mean(), packed, frame);
    EXPECT_EQ(renderer.counts().truncated_invocations, 0u);
}

} // namespace
} // namespace rs
