// Textured shading on the GPU (shaders/lib/textures.glsl through raycast) against a CPU computation: a quad
// facing the camera with a base-colour texture under KHR_texture_transform and repeat wrapping. The
// material has no specular layer and no metal, so raycast's radiance is linear in the base colour per
// channel (host/scene/material.h: kd = base, ka = 0.05 kd, ks = 0): the expected pixel is the CPU
// reference render of the untextured white quad times the base factor times a bilinear lookup computed
// here, independently of the shader, at the point the pixel's centre ray hits.
#include <cmath>

#include <gtest/gtest.h>

#include "gpu/vulkan_context.h"
#include "packed/packed_scene.h"
#include "reference/raycast_reference.h"
#include "render/renderer.h"
#include "scene/gltf_textures.h"

namespace rs {
namespace {

constexpr std::uint32_t tex_size = 4;

// A quad (-1, -1, 0) to (1, 1, 0) with u = x + 1, v = 1 - y (so uv spans [0, 2]: the texture repeats twice),
// seen from (0, 0, 3) with half the image height covering 1.2 m at the quad, lit head-on.
Scene quad_scene(bool textured)
{
    Scene scene;
    Mesh mesh;
    mesh.positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
    mesh.normals.assign(4, glm::vec3(0, 0, 1));
    for (glm::vec3 p : mesh.positions)
        mesh.texcoords0.push_back(glm::vec2(p.x + 1.0f, 1.0f - p.y));
    mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
    mesh.triangle_materials = {0, 0};
    scene.meshes.push_back(mesh);
    scene.instances.push_back({0, glm::mat4(1.0f)});
    Material m;
    m.metallic = 0.0f;
    m.specular = 0.0f;
    m.roughness = 0.5f;
    if (textured) {
        m.base_color = glm::vec3(0.8f, 1.0f, 0.5f);
        Texture t;
        t.width = t.height = tex_size;
        for (std::uint32_t i = 0; i < 4 * tex_size * tex_size; ++i)
            t.rgba.push_back(std::uint8_t((i * 67u + 13u) % 256u));
        scene.textures.push_back(t);
        m.base_color_texture.texture = 0;
        m.base_color_texture.transform = texture_transform(glm::vec2(0.25f, -0.1f), 0.3f, glm::vec2(1.0f, 1.5f));
    }
    scene.materials.push_back(m);
    Light light;
    light.kind = Light::Kind::directional;
    light.direction = glm::vec3(0, 0, -1);
    light.intensity = 1.0f;
    scene.lights.push_back(light);
    Camera camera;
    camera.camera_to_world[3] = glm::vec4(0, 0, 3, 1);
    camera.yfov = 2.0f * std::atan(1.2f / 3.0f);
    scene.camera = camera;
    return scene;
}

// Bilinear filtering with repeat wrapping, texel centres at (i + 1/2) / size (OpenGL's GL_LINEAR).
glm::vec3 bilinear(const Texture& t, glm::vec2 st)
{
    auto texel = [&](long x, long y) {
        long n = long(tex_size);
        x = ((x % n) + n) % n;
        y = ((y % n) + n) % n;
        const std::uint8_t* p = &t.rgba[4 * std::size_t(y * n + x)];
        return glm::dvec3(p[0], p[1], p[2]) / 255.0;
    };
    double x = double(st.x) * tex_size - 0.5, y = double(st.y) * tex_size - 0.5;
    double x0 = std::floor(x), y0 = std::floor(y), fx = x - x0, fy = y - y0;
    long i = long(x0), j = long(y0);
    glm::dvec3 top = texel(i, j) * (1 - fx) + texel(i + 1, j) * fx;
    glm::dvec3 bottom = texel(i, j + 1) * (1 - fx) + texel(i + 1, j + 1) * fx;
    return glm::vec3(top * (1 - fy) + bottom * fy);
}

TEST(TexturesGpu, RaycastBaseColourTextureMatchesCpuBilinearLookups)
{
    VulkanContext context{ContextOptions{true, std::nullopt}};
    const std::uint32_t size = 64;
    Scene textured = quad_scene(true);
    PackedScene packed = pack_scene(textured);
    gpu::FrameParams frame = make_frame_params(*textured.camera, packed, size, size, 1u, false);
    Image gpu_image;
    {
        Renderer renderer(context, packed, "raycast", frame);
        renderer.add_samples(1);
        gpu_image = renderer.mean();
    }
    Scene white = quad_scene(false);
    PackedScene packed_white = pack_scene(white);
    Image white_image = render_raycast_reference(packed_white, make_frame_params(*white.camera, packed_white, size, size, 1u, false), 1);

    const Texture& t = textured.textures[0];
    const glm::mat3 transform = textured.materials[0].base_color_texture.transform;
    std::size_t checked = 0, failed = 0;
    double spread = 0.0;
    for (std::uint32_t y = 2; y < size; y += 3)
        for (std::uint32_t x = 1; x < size; x += 3) {
            // The pixel centre's ray meets z = 0 at 1.2 ndc (the camera's half height there, aspect 1).
            glm::vec2 ndc(2.0f * (float(x) + 0.5f) / float(size) - 1.0f, 1.0f - 2.0f * (float(y) + 0.5f) / float(size));
            glm::vec2 p = 1.2f * ndc;
            if (std::abs(p.x) > 0.97f || std::abs(p.y) > 0.97f)
                continue;
            glm::vec3 st = transform * glm::vec3(p.x + 1.0f, 1.0f - p.y, 1.0f);
            glm::vec3 expected = white_image.at(x, y) * glm::vec3(0.8f, 1.0f, 0.5f) * bilinear(t, glm::vec2(st));
            glm::vec3 got = gpu_image.at(x, y);
            ++checked;
            bool bad = false;
            for (int k = 0; k < 3; ++k)
                bad = bad || !(std::abs(got[k] - expected[k]) <= 2e-3f * expected[k] + 2e-4f);
            failed += bad;
            EXPECT_FALSE(bad) << "pixel " << x << "," << y << ": GPU " << got.r << " " << got.g << " " << got.b << ", expected "
                              << expected.r << " " << expected.g << " " << expected.b;
            spread += std::abs(expected.r - expected.g);
        }
    EXPECT_GT(checked, 250u);
    EXPECT_EQ(failed, 0u);
    EXPECT_GT(spread / double(checked), 0.05) << "the expected colours hardly vary: the test would prove little";
    EXPECT_EQ(context.validation_messages(), 0u);
}

} // namespace
} // namespace rs
