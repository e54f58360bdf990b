// glTF alpha modes and doubleSided in the shaders' traversal (shaders/lib/hit_filter.glsl), rendered with
// raycast and checked against what is computed here on the CPU: the mask a camera ray should see through
// (TEXCOORD_1 under KHR_texture_transform), the mask a shadow ray should pass, the coverage of a BLEND
// surface, and back-face culling. The deterministic images are also compared with the CPU reference
// (host/reference/raycast_reference.cpp), whose traversal runs the same filter (host/packed/hit_filter.h).
// BLEND's images are not compared pixel by pixel: its coin hashes the ray's float bits, which the CPU's and
// the device's camera arithmetic need not reproduce exactly, so only the mean coverage is checked.
#include <cmath>

#include <gtest/gtest.h>

#include "gpu/vulkan_context.h"
#include "packed/packed_scene.h"
#include "reference/raycast_reference.h"
#include "render/renderer.h"
#include "scene/gltf_textures.h"
#include "shared/random.h"
#include "support/quad_render_check.h"
#include "support/test_scenes.h"

namespace rs {
namespace {

constexpr std::uint32_t mask_size = 8;

Material flat(glm::vec3 color)
{
    Material m;
    m.metallic = 0.0f;
    m.specular = 0.0f; // no highlight: raycast's radiance is (ka + kd n.l E), ka = 0.05 kd (material.h)
    m.roughness = 1.0f;
    m.base_color = color;
    return m;
}

// An 8x8 NEAREST texture, white, with hashed alphas that keep 0.9 * alpha away from the cutoff 0.5.
Texture mask_texture()
{
    Texture t;
    t.width = t.height = mask_size;
    t.nearest = true;
    for (std::uint32_t i = 0; i < mask_size * mask_size; ++i) {
        std::uint32_t a = gpu::pcg_hash(i + 17u) % 256u;
        if (std::abs(0.9f * float(a) / 255.0f - 0.5f) < 0.02f)
            a = 0;
        t.rgba.insert(t.rgba.end(), {255, 255, 255, std::uint8_t(a)});
    }
    return t;
}

// Whether texel st of the mask (repeat wrapping) covers: 0.9 (the factor) x its alpha >= 0.5; nullopt near a
// texel edge, where the device's and this arithmetic may round to different texels.
std::optional<bool> mask_covers(const Texture& t, glm::vec2 st)
{
    glm::vec2 x = st * float(mask_size);
    glm::vec2 f = x - glm::floor(x);
    if (f.x < 0.02f || f.x > 0.98f || f.y < 0.02f || f.y > 0.98f)
        return std::nullopt;
    long n = long(mask_size);
    long i = ((long(std::floor(x.x)) % n) + n) % n, j = ((long(std::floor(x.y)) % n) + n) % n;
    float alpha = 0.9f * (float(t.rgba[4 * std::size_t(j * n + i) + 3]) / 255.0f);
    return alpha >= 0.5f;
}

Light directional(glm::vec3 direction)
{
    Light l;
    l.kind = Light::Kind::directional;
    l.direction = glm::normalize(direction);
    l.intensity = 1.0f;
    return l;
}

// A background quad (material 0, at z = background_z) and a MASK material 1: alpha factor 0.9, the mask as
// its base colour texture. The tests add the masked geometry.
Scene masked_scene(glm::vec3 background, glm::vec3 front, float background_z)
{
    Scene scene;
    scene.materials = {flat(background), flat(front)};
    Material& masked = scene.materials[1];
    masked.alpha = 0.9f;
    masked.alpha_mode = Material::AlphaMode::mask;
    scene.textures.push_back(mask_texture());
    masked.base_color_texture.texture = 0;
    test::add_mesh(scene, test::quad_mesh({-3, -3, background_z}, {6, 0, 0}, {0, 6, 0}, 0));
    return scene;
}

struct Rendered {
    Image gpu;
    Image cpu;
};

Rendered render(VulkanContext& context, const Scene& scene, std::uint32_t size, std::uint32_t spp, bool with_reference)
{
    PackedScene packed = pack_scene(scene);
    gpu::FrameParams frame = make_frame_params(*scene.camera, packed, size, size, 1u, spp > 1);
    Rendered r;
    {
        Renderer renderer(context, packed, "raycast", frame);
        renderer.add_samples(spp);
        r.gpu = renderer.mean();
    }
    if (with_reference)
        r.cpu = render_raycast_reference(packed, frame, spp);
    return r;
}

// The number of pixels where the two images differ by more than 1e-3 in a channel.
std::size_t differing_pixels(const Image& a, const Image& b)
{
    std::size_t n = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c)
            if (!(std::abs(a.pixels[i][c] - b.pixels[i][c]) <= 1e-3f)) {
                ++n;
                break;
            }
    return n;
}

TEST(AlphaModesGpu, MaskedQuadShowsTheBackgroundWhereTheMaskIsBelowTheCutoff)
{
    VulkanContext context{ContextOptions{true, std::nullopt}};
    Scene scene = masked_scene({0.1f, 0.2f, 0.9f}, {0.9f, 0.3f, 0.1f}, -0.5f);
    Material& masked = scene.materials[1];
    masked.base_color_texture.texcoord = 1;
    masked.base_color_texture.transform = texture_transform(glm::vec2(0.25f, 0.0f), 0.0f, glm::vec2(2.0f, 2.0f));
    Mesh quad = test::quad_mesh({-1, -1, 0}, {2, 0, 0}, {0, 2, 0}, 1);
    for (glm::vec3 p : quad.positions) {
        quad.texcoords0.push_back(glm::vec2(0.0f)); // a shader reading the wrong set sees one texel everywhere
        quad.texcoords1.push_back(glm::vec2((p.x + 1.0f) / 2.0f, (1.0f - p.y) / 2.0f));
    }
    test::add_mesh(scene, quad);
    scene.lights.push_back(directional({0, 0, -1}));
    scene.camera = test::quad_camera();

    const std::uint32_t size = 64;
    Rendered r = render(context, scene, size, 1, true);
    const glm::mat3 transform = masked.base_color_texture.transform;
    std::size_t checked = 0, covered = 0, failed = 0;
    for (std::uint32_t y = 0; y < size; ++y)
        for (std::uint32_t x = 0; x < size; ++x) {
            glm::vec2 p = test::quad_plane_point(x, y, size);
            if (std::abs(p.x) > 0.97f || std::abs(p.y) > 0.97f)
                continue;
            glm::vec3 st = transform * glm::vec3((p.x + 1.0f) / 2.0f, (1.0f - p.y) / 2.0f, 1.0f);
            std::optional<bool> expected = mask_covers(scene.textures[0], glm::vec2(st));
            if (!expected)
                continue;
            glm::vec3 c = r.gpu.at(x, y);
            bool front = c.r > c.b; // the quad is red, the background blue (lit or in shadow)
            ++checked;
            covered += *expected;
            failed += front != *expected;
            EXPECT_EQ(front, *expected) << "pixel " << x << "," << y << " st " << st.x << "," << st.y;
        }
    EXPECT_GT(checked, 1500u);
    EXPECT_GT(covered, checked / 5) << "the mask should cover a good part of the quad";
    EXPECT_LT(covered, checked - checked / 5) << "and leave a good part open";
    EXPECT_EQ(failed, 0u);
    EXPECT_LE(differing_pixels(r.gpu, r.cpu), size * size / 200) << "the CPU reference traces the same mask";
    EXPECT_EQ(context.validation_messages(), 0u);
}

TEST(AlphaModesGpu, ShadowRaysPassWhereTheMaskIsBelowTheCutoff)
{
    VulkanContext context{ContextOptions{true, std::nullopt}};
    Scene scene = masked_scene({0.8f, 0.8f, 0.8f}, {0.5f, 0.5f, 0.5f}, 0.0f);
    // The occluder at z = 1, x in [1, 3], out of the camera's view (half width 0.8 at z = 1), facing the
    // background; u = (x - 1) / 2, v = (1.5 - y) / 3.
    Mesh occluder = test::quad_mesh({1, -1.5f, 1}, {0, 3, 0}, {2, 0, 0}, 1);
    for (glm::vec3 p : occluder.positions)
        occluder.texcoords0.push_back(glm::vec2((p.x - 1.0f) / 2.0f, (1.5f - p.y) / 3.0f));
    test::add_mesh(scene, occluder);
    // Towards the light: (1, 0, 0.5), so the shadow ray from (x, y, 0) crosses z = 1 at (x + 2, y).
    scene.lights.push_back(directional({-1, 0, -0.5f}));
    scene.camera = test::quad_camera();

    const std::uint32_t size = 48;
    Rendered r = render(context, scene, size, 1, true);
    const float ambient = 0.05f * 0.8f, lit = ambient + 0.8f * 0.5f / std::sqrt(1.25f);
    std::size_t checked = 0, shadowed = 0, failed = 0;
    for (std::uint32_t y = 0; y < size; ++y)
        for (std::uint32_t x = 0; x < size; ++x) {
            glm::vec2 p = test::quad_plane_point(x, y, size);
            glm::vec2 q(p.x + 2.0f, p.y);
            if (q.x < 1.03f || q.x > 2.97f || std::abs(q.y) > 1.47f)
                continue;
            std::optional<bool> blocked = mask_covers(scene.textures[0], glm::vec2((q.x - 1.0f) / 2.0f, (1.5f - q.y) / 3.0f));
            if (!blocked)
                continue;
            float expected = *blocked ? ambient : lit;
            float got = r.gpu.at(x, y).g;
            ++checked;
            shadowed += *blocked;
            bool bad = !(std::abs(got - expected) <= 1e-3f);
            failed += bad;
            EXPECT_FALSE(bad) << "pixel " << x << "," << y << ": " << got << ", expected " << expected;
        }
    EXPECT_GT(checked, 800u);
    EXPECT_GT(shadowed, checked / 5);
    EXPECT_LT(shadowed, checked - checked / 5);
    EXPECT_EQ(failed, 0u);
    EXPECT_LE(differing_pixels(r.gpu, r.cpu), size * size / 200) << "the CPU reference casts the same shadows";
    EXPECT_EQ(context.validation_messages(), 0u);
}

TEST(AlphaModesGpu, BlendCoverageIsAlphaOverSamples)
{
    VulkanContext context{ContextOptions{true, std::nullopt}};
    Scene scene;
    scene.materials = {flat({0.0f, 1.0f, 0.0f}), flat({1.0f, 0.0f, 0.0f})};
    scene.materials[1].alpha = 0.25f;
    scene.materials[1].alpha_mode = Material::AlphaMode::blend;
    test::add_mesh(scene, test::quad_mesh({-3, -3, -0.5f}, {6, 0, 0}, {0, 6, 0}, 0));
    test::add_mesh(scene, test::quad_mesh({-1, -1, 0}, {2, 0, 0}, {0, 2, 0}, 1));
    scene.lights.push_back(directional({0, 0, -1}));
    scene.camera = test::quad_camera();

    const std::uint32_t size = 16, spp = 64;
    Rendered r = render(context, scene, size, spp, false);
    // Red comes only from the quad (1.05 where seen: ka + kd, nothing shadows it); green only from the
    // background, seen with probability 0.75 and lit when its own shadow ray passes the quad, again 0.75.
    double red = 0.0, green = 0.0;
    std::size_t n = 0;
    for (std::uint32_t y = 0; y < size; ++y)
        for (std::uint32_t x = 0; x < size; ++x) {
            glm::vec2 p = test::quad_plane_point(x, y, size);
            if (std::abs(p.x) > 0.85f || std::abs(p.y) > 0.85f) // whole pixels inside the quad
                continue;
            red += r.gpu.at(x, y).r;
            green += r.gpu.at(x, y).g;
            ++n;
        }
    ASSERT_GT(n, 100u);
    // n * spp >= 6400 samples: the coverage's standard deviation is below 0.0055.
    EXPECT_NEAR(red / double(n) / 1.05, 0.25, 0.025);
    EXPECT_NEAR(green / double(n), 0.75 * (0.05 + 0.75), 0.03);
    EXPECT_EQ(context.validation_messages(), 0u);
}

TEST(AlphaModesGpu, SingleSidedBackFacesAreCulledDoubleSidedOnesLit)
{
    VulkanContext context{ContextOptions{true, std::nullopt}};
    for (bool double_sided : {false, true}) {
        Scene scene;
        scene.materials = {flat({0.0f, 0.0f, 1.0f}), flat({1.0f, 0.0f, 0.0f})};
        scene.materials[1].cull_back_faces = true; // what the glTF loader sets for doubleSided false
        scene.materials[1].double_sided = double_sided;
        test::add_mesh(scene, test::quad_mesh({-3, -3, -0.5f}, {6, 0, 0}, {0, 6, 0}, 0));
        test::add_mesh(scene, test::quad_mesh({-1, -1, 0}, {0, 2, 0}, {2, 0, 0}, 1)); // faces -z: away from the camera
        scene.lights.push_back(directional({0, 0, -1}));
        scene.camera = test::quad_camera();
        Rendered r = render(context, scene, 16, 1, true);
        glm::vec3 c = r.gpu.at(8, 8);
        if (double_sided) {
            // The back face shades with its normal reversed (3.9.6): ka + kd.
            EXPECT_NEAR(c.r, 1.05f, 1e-3f);
            EXPECT_NEAR(c.b, 0.0f, 1e-3f);
        } else {
            // Culled for the camera ray; the background's shadow ray meets the quad's front face, which
            // stays: the background is seen, in shadow (ka only).
            EXPECT_NEAR(c.r, 0.0f, 1e-3f) << "the culled back face is not rendered";
            EXPECT_NEAR(c.b, 0.05f, 1e-3f);
        }
        EXPECT_EQ(differing_pixels(r.gpu, r.cpu), 0u) << "double_sided " << double_sided;
    }
    EXPECT_EQ(context.validation_messages(), 0u);
}

} // namespace
} // namespace rs
