// Tangent-space normal mapping on the GPU (shaders/lib/textures.glsl through raycast) against an analytic
// normal. A flat quad facing +Z carries a normal texture of one constant texel m (in [-1, 1] after
// decoding). glTF 2.0 (3.9.3 normalTexture, 3.7.2.1 TANGENT) defines the shaded normal as
// normalize(m.x T + m.y B + m.z N), B = w cross(N, T); for a generated frame T points along increasing u and
// B up the image (along decreasing v, the map's green axis). The test computes that normal here from the
// tangent it gave or from the quad's texture coordinates, builds the same quad without a texture whose vertex
// normals are that normal, and expects raycast's textured image to equal the CPU reference render of the
// untextured one. The light is oblique so that flipping either tangent axis changes the image. Cases: given
// tangents of either handedness, generated ones (mesh_tangents.h), the per-triangle fallback, mirrored UVs,
// a mirroring placement, and a mesh placed twice (instanced: its tangents go to world space in the shader).
#include <cmath>
#include <sstream>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "gpu/vulkan_context.h"
#include "packed/packed_scene.h"
#include "reference/raycast_reference.h"
#include "render/renderer.h"
#include "scene/mesh_tangents.h"
#include "support/quad_render_check.h"

namespace rs {
namespace {

// The normal-map texel: a normal tilted towards +red and -green.
constexpr std::uint8_t texel_rgb[3] = {180, 90, 230};

glm::vec3 texel_vector()
{
    return glm::vec3(texel_rgb[0], texel_rgb[1], texel_rgb[2]) / 255.0f * 2.0f - 1.0f;
}

enum class Frame {
    given_right,  // TANGENT (1, 0, 0, +1)
    given_left,   // TANGENT (1, 0, 0, -1): B = -cross(N, T)
    generated,    // mesh_tangents.h from the texture coordinates
    per_triangle, // no vertex tangents: the shader's per-triangle frame
};

struct Case {
    Frame frame;
    bool mirrored_u;      // u = 1 - x instead of u = x + 1
    bool mirrored_placement; // the instance scales x by -1
    bool placed_twice = false; // a second placement, out of view, makes the mesh instanced (two-level BVH)
};

// The quad (-1, -1, 0) to (1, 1, 0), v = 1 - y, u = x + 1 or 1 - x, seen from (0, 0, 3).
// normal_mapped: with the constant normal texture and the case's tangents; otherwise without texture and
// with every vertex normal `normal` in world space.
Scene quad_scene(const Case& c, bool normal_mapped, glm::vec3 normal)
{
    Scene scene;
    Mesh mesh;
    mesh.positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
    mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
    mesh.triangle_materials = {0, 0};
    Material m;
    m.metallic = 0.0f;
    m.specular = 0.0f;
    m.roughness = 0.5f;
    m.base_color = glm::vec3(0.9f);
    if (normal_mapped) {
        mesh.normals.assign(4, glm::vec3(0, 0, 1));
        for (glm::vec3 p : mesh.positions)
            mesh.texcoords0.push_back(glm::vec2(c.mirrored_u ? 1.0f - p.x : p.x + 1.0f, 1.0f - p.y));
        if (c.frame == Frame::given_right || c.frame == Frame::given_left)
            mesh.tangents.assign(4, glm::vec4(1, 0, 0, c.frame == Frame::given_right ? 1.0f : -1.0f));
        else if (c.frame == Frame::generated)
            generate_tangents(mesh, 0, 0, 0);
        Texture t;
        t.width = t.height = 2;
        for (int i = 0; i < 16; ++i)
            t.rgba.push_back(i % 4 == 3 ? std::uint8_t(255) : texel_rgb[i % 4]);
        scene.textures.push_back(t);
        m.normal_texture.texture = 0;
    } else {
        // Object-space normals reach world space through the placement's inverse transpose, which for the
        // mirror negates x again.
        mesh.normals.assign(4, c.mirrored_placement ? glm::vec3(-normal.x, normal.y, normal.z) : normal);
    }
    scene.meshes.push_back(mesh);
    glm::mat4 placement(1.0f);
    if (c.mirrored_placement)
        placement[0][0] = -1.0f;
    scene.instances.push_back({0, placement});
    if (c.placed_twice)
        scene.instances.push_back({0, glm::translate(glm::mat4(1.0f), glm::vec3(100, 0, 0))});
    scene.materials.push_back(m);
    test::add_quad_light_and_camera(scene, glm::normalize(glm::vec3(0.6f, 0.45f, -1.0f)));
    return scene;
}

// The world-space shading normal glTF asks for, from the case's definition alone.
glm::vec3 analytic_normal(const Case& c)
{
    const glm::vec3 n(0, 0, 1), m = texel_vector();
    glm::vec3 t, b;
    if (c.frame == Frame::given_right || c.frame == Frame::given_left) {
        float w = c.frame == Frame::given_right ? 1.0f : -1.0f;
        t = glm::vec3(1, 0, 0);
        b = w * glm::cross(n, t);
    } else {
        t = glm::vec3(c.mirrored_u ? -1.0f : 1.0f, 0, 0); // along increasing u
        b = glm::vec3(0, 1, 0);                           // along decreasing v: image up
    }
    if (c.mirrored_placement) {
        // The placement mirrors x: object-space vectors map through it (the normal stays +Z).
        t.x = -t.x;
        b.x = -b.x;
    }
    return glm::normalize(m.x * t + m.y * b + m.z * n);
}

// Renders the normal-mapped quad on the GPU and the analytic-normal quad on the CPU; returns the number of
// pixels that disagree, and sets `contrast` to how far the expected image is from the unmapped one.
std::size_t compare(const Case& c, double& contrast)
{
    VulkanContext context{ContextOptions{true, std::nullopt}};
    const std::uint32_t size = 48;
    const glm::vec3 expected_normal = analytic_normal(c);
    Scene mapped = quad_scene(c, true, {});
    PackedScene packed = pack_scene(mapped);
    EXPECT_EQ(packed.instancing.instances > 0, c.placed_twice) << "the case's BVH is not the one it means to test";
    gpu::FrameParams frame = make_frame_params(*mapped.camera, packed, size, size, 1u, false);
    const Image gpu_image = test::render_once(context, packed, "raycast", frame);
    auto reference = [&](glm::vec3 normal) {
        Scene s = quad_scene(c, false, normal);
        PackedScene p = pack_scene(s);
        return render_raycast_reference(p, make_frame_params(*s.camera, p, size, size, 1u, false), 1);
    };
    Image expected = reference(expected_normal);
    Image flat = reference(glm::vec3(0, 0, 1));

    // 8-bit texel decoding is exact on both sides; the tangent's 14-bit encoding tilts the frame by at most
    // about 2e-4 rad.
    const test::QuadPixelCheck check = test::check_quad_pixels(
        gpu_image, expected, size, 5e-4f,
        [&](std::uint32_t x, std::uint32_t y, glm::vec3 got, glm::vec3 want) {
            std::ostringstream s;
            s << "GPU " << got.r << ", expected " << want.r << " (flat " << flat.at(x, y).r << ")";
            return s.str();
        },
        [&](std::uint32_t x, std::uint32_t y, glm::vec3 want) {
            return double(std::abs(want.r - flat.at(x, y).r)) / std::max(1e-6, double(want.r));
        });
    contrast = check.contrast;
    EXPECT_GT(check.checked, 350u);
    EXPECT_EQ(context.validation_messages(), 0u);
    return check.failed;
}

void expect_matches(const Case& c)
{
    double contrast = 0.0;
    EXPECT_EQ(compare(c, contrast), 0u);
    EXPECT_GT(contrast, 0.1) << "the mapped normal hardly changes the image: the test would prove little";
}

TEST(NormalMapsGpu, GivenTangentShadesAsTheAnalyticNormal) { expect_matches({Frame::given_right, false, false}); }

TEST(NormalMapsGpu, GivenLeftHandedTangentFlipsTheBitangent) { expect_matches({Frame::given_left, false, false}); }

TEST(NormalMapsGpu, GeneratedTangentsShadeAsTheAnalyticNormal) { expect_matches({Frame::generated, false, false}); }

TEST(NormalMapsGpu, GeneratedTangentsOfMirroredUvs) { expect_matches({Frame::generated, true, false}); }

TEST(NormalMapsGpu, PerTriangleFrameOfMirroredUvs) { expect_matches({Frame::per_triangle, true, false}); }

TEST(NormalMapsGpu, MirroredPlacementFlipsTheGivenHandedness) { expect_matches({Frame::given_right, false, true}); }

TEST(NormalMapsGpu, InstancedMeshWithGeneratedTangents) { expect_matches({Frame::generated, true, false, true}); }

TEST(NormalMapsGpu, MirroredInstanceFlipsTheGivenHandedness) { expect_matches({Frame::given_right, false, true, true}); }

// The handedness cases differ: the analytic normals of w = +1 and w = -1, and of u and mirrored u, are not
// the same vector, so each test above pins its own sign.
TEST(NormalMapsGpu, CasesPredictDifferentNormals)
{
    glm::vec3 right = analytic_normal({Frame::given_right, false, false});
    EXPECT_LT(glm::dot(right, analytic_normal({Frame::given_left, false, false})), 0.9f);
    EXPECT_LT(glm::dot(right, analytic_normal({Frame::generated, true, false})), 0.9f);
    EXPECT_LT(glm::dot(right, analytic_normal({Frame::given_right, false, true})), 0.9f);
}

} // namespace
} // namespace rs
