// Mip levels chosen by ray cones (shaders/lib/textures.glsl, docs/textures.md), rendered with raycast and
// checked against numbers computed here: a one-texel checkerboard minified (far away, head-on; and a floor at
// grazing angles) must show the checker's mean colour, which every level from 1 on holds exactly, where
// level 0 would alias to one of the two colours; magnified close up it must still be the bilinear lookup of
// level 0. Expected pixels are the render of the same scene untextured (white) times the texture value, as
// raycast's radiance is linear in the base colour here (no specular layer, no metal: material.h).
#include <cmath>

#include <gtest/gtest.h>

#include "gpu/vulkan_context.h"
#include "packed/packed_scene.h"
#include "render/renderer.h"
#include "support/quad_render_check.h"
#include "support/test_scenes.h"
#include "support/texture_lookup.h"

namespace rs {
namespace {

constexpr std::uint32_t checker_size = 64;
const glm::vec3 colour_a(200, 40, 90), colour_b(20, 180, 60); // 8-bit linear

Texture checker()
{
    Texture t;
    t.width = t.height = checker_size;
    for (std::uint32_t y = 0; y < checker_size; ++y)
        for (std::uint32_t x = 0; x < checker_size; ++x) {
            glm::vec3 c = (x + y) % 2 == 0 ? colour_a : colour_b;
            t.rgba.insert(t.rgba.end(), {std::uint8_t(c.r), std::uint8_t(c.g), std::uint8_t(c.b), 255});
        }
    return t;
}

// The checker's mean as the CPU computes it: the average of its texels.
glm::vec3 checker_mean()
{
    Texture t = checker();
    glm::dvec3 sum(0.0);
    for (std::size_t i = 0; i < t.rgba.size(); i += 4)
        sum += glm::dvec3(t.rgba[i], t.rgba[i + 1], t.rgba[i + 2]);
    return glm::vec3(sum / double(checker_size * checker_size) / 255.0);
}

// One quad with texture coordinates uv(p) at its corners, lit by a directional light along `light`.
Scene textured_quad(bool textured, glm::vec3 corner, glm::vec3 u, glm::vec3 v, glm::vec2 (*uv)(glm::vec3), glm::vec3 light,
                    Camera camera)
{
    Scene scene;
    Material m = test::matte_material();
    if (textured) {
        scene.textures.push_back(checker());
        m.base_color_texture.texture = 0;
    }
    scene.materials.push_back(m);
    Mesh quad = test::quad_mesh(corner, u, v, 0);
    for (glm::vec3 p : quad.positions)
        quad.texcoords0.push_back(uv(p));
    test::add_mesh(scene, quad);
    Light l;
    l.kind = Light::Kind::directional;
    l.direction = glm::normalize(light);
    scene.lights.push_back(l);
    scene.camera = camera;
    return scene;
}

Image render(VulkanContext& context, const Scene& scene, std::uint32_t size)
{
    PackedScene packed = pack_scene(scene);
    // The buffer path, whose float filtering these tolerances are for (BindlessTexturesGpu.* checks the
    // hardware's, which `auto` would pick on a device with descriptor indexing).
    Renderer renderer(context, packed, "raycast", make_frame_params(*scene.camera, packed, size, size, 1u, false),
                      TexturePath::buffers);
    renderer.add_samples(1);
    return renderer.mean();
}

// The quad rendered textured and untextured (white), the two images every expected pixel comes from.
struct Renders {
    Image textured;
    Image white;
};

Renders render_both(VulkanContext& context, glm::vec3 corner, glm::vec3 u, glm::vec3 v, glm::vec2 (*uv)(glm::vec3),
                    glm::vec3 light, const Camera& camera, std::uint32_t size)
{
    return {render(context, textured_quad(true, corner, u, v, uv, light, camera), size),
            render(context, textured_quad(false, corner, u, v, uv, light, camera), size)};
}

bool close(glm::vec3 got, glm::vec3 expected, float tolerance)
{
    for (int k = 0; k < 3; ++k)
        if (!(std::abs(got[k] - expected[k]) <= tolerance))
            return false;
    return true;
}

TEST(TextureMipsGpu, DistantCheckerAveragesToItsMean)
{
    VulkanContext context{ContextOptions{true, std::nullopt}};
    // 16 repeats over the quad: 1024 texels across about 27 pixels, about 38 texels a pixel.
    auto uv = [](glm::vec3 p) { return glm::vec2(p.x + 1.0f, 1.0f - p.y) * 8.0f; };
    const std::uint32_t size = 32;
    auto [textured, white] = render_both(context, {-1, -1, 0}, {2, 0, 0}, {0, 2, 0}, uv, {0, 0, -1}, test::quad_camera(), size);
    const glm::vec3 mean = checker_mean();
    std::size_t checked = 0, failed = 0;
    for (std::uint32_t y = 0; y < size; ++y)
        for (std::uint32_t x = 0; x < size; ++x) {
            glm::vec2 p = test::quad_plane_point(x, y, size);
            if (std::abs(p.x) > 0.93f || std::abs(p.y) > 0.93f)
                continue;
            glm::vec3 expected = white.at(x, y) * mean;
            bool bad = !close(textured.at(x, y), expected, 4e-3f * white.at(x, y).r);
            ++checked;
            failed += bad;
            EXPECT_FALSE(bad) << "pixel " << x << "," << y << ": " << textured.at(x, y).r << " " << textured.at(x, y).g << " "
                              << textured.at(x, y).b << ", expected the mean " << expected.r << " " << expected.g << " " << expected.b;
        }
    EXPECT_GT(checked, 500u);
    EXPECT_EQ(failed, 0u);
    EXPECT_EQ(context.validation_messages(), 0u);
}

TEST(TextureMipsGpu, CheckerFloorAtGrazingAnglesAveragesWhereTheConeCoversTexels)
{
    VulkanContext context{ContextOptions{true, std::nullopt}};
    // A floor at y = -1 from z = 2 to z = -60, 32 texels a metre, seen from (0, 0, 3) looking along -z.
    auto uv = [](glm::vec3 p) { return glm::vec2(p.x, p.z) * 0.5f; };
    const glm::vec3 corner(-30, -1, 2), u(0, 0, -62), v(60, 0, 0); // u x v faces +y
    const std::uint32_t size = 48;
    Camera camera = test::quad_camera();
    auto [textured, white] = render_both(context, corner, u, v, uv, {0, -1, 0}, camera, size);
    const glm::vec3 mean = checker_mean();
    const float tan_half = 1.2f / 3.0f;
    const float spread = std::atan(2.0f * tan_half / float(size));
    std::size_t checked = 0, failed = 0;
    for (std::uint32_t y = size / 2 + 1; y < size; ++y)
        for (std::uint32_t x = 0; x < size; ++x) {
            glm::vec3 d = glm::normalize(glm::vec3(tan_half * (2.0f * (x + 0.5f) / size - 1.0f),
                                                   tan_half * (1.0f - 2.0f * (y + 0.5f) / size), -1.0f));
            float t = -1.0f / d.y; // distance to y = -1
            glm::vec3 hit = glm::vec3(0, 0, 3) + t * d;
            if (!(hit.z < 1.8f && hit.z > -59.0f && std::abs(hit.x) < 29.0f))
                continue;
            // The level the ray cone asks for (textures.glsl): 32 texels a metre, cosine clamped at 1/64.
            float lod = std::log2(32.0f * spread * t / std::max(std::abs(d.y), 1.0f / 64.0f));
            if (lod < 1.1f)
                continue; // level 0 takes part: not the mean
            glm::vec3 expected = white.at(x, y) * mean;
            bool bad = !close(textured.at(x, y), expected, 4e-3f * white.at(x, y).r + 1e-5f);
            ++checked;
            failed += bad;
            EXPECT_FALSE(bad) << "pixel " << x << "," << y << " (lod " << lod << "): " << textured.at(x, y).r << " "
                              << textured.at(x, y).g << ", expected the mean " << expected.r << " " << expected.g;
        }
    EXPECT_GT(checked, 300u);
    EXPECT_EQ(failed, 0u);
    EXPECT_EQ(context.validation_messages(), 0u);
}

TEST(TextureMipsGpu, MagnifiedCheckerIsLevelZeroBilinear)
{
    VulkanContext context{ContextOptions{true, std::nullopt}};
    // 16 texels across about 27 pixels: magnified, level 0.
    auto uv = [](glm::vec3 p) { return glm::vec2(p.x + 1.0f, 1.0f - p.y) * 0.125f; };
    const std::uint32_t size = 32;
    auto [textured, white] = render_both(context, {-1, -1, 0}, {2, 0, 0}, {0, 2, 0}, uv, {0, 0, -1}, test::quad_camera(), size);
    const Texture t = checker();
    std::size_t checked = 0, failed = 0;
    double away_from_mean = 0.0;
    for (std::uint32_t y = 0; y < size; ++y)
        for (std::uint32_t x = 0; x < size; ++x) {
            glm::vec2 p = test::quad_plane_point(x, y, size);
            if (std::abs(p.x) > 0.93f || std::abs(p.y) > 0.93f)
                continue;
            glm::vec3 lookup = test::texture_lookup(t, glm::vec2(p.x + 1.0f, 1.0f - p.y) * 0.125f);
            glm::vec3 expected = white.at(x, y) * lookup;
            bool bad = !close(textured.at(x, y), expected, 2e-3f * white.at(x, y).r);
            ++checked;
            failed += bad;
            away_from_mean += std::abs(lookup.g - checker_mean().g);
            EXPECT_FALSE(bad) << "pixel " << x << "," << y << ": " << textured.at(x, y).g << ", expected " << expected.g;
        }
    EXPECT_GT(checked, 500u);
    EXPECT_EQ(failed, 0u);
    EXPECT_GT(away_from_mean / double(checked), 0.05) << "the lookups should differ from the mean, or the test proves little";
    EXPECT_EQ(context.validation_messages(), 0u);
}

} // namespace
} // namespace rs
