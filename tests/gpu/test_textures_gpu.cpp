// Textured shading on the GPU (shaders/lib/textures.glsl through raycast) against a CPU computation: a quad
// facing the camera with a base-colour texture under KHR_texture_transform, each wrap mode, bilinear and
// NEAREST filtering, read through TEXCOORD_0 or TEXCOORD_1. The
// material has no specular layer and no metal, so raycast's radiance is linear in the base colour per
// channel (host/scene/material.h: kd = base, ka = 0.05 kd, ks = 0): the expected pixel is the CPU
// reference render of the untextured white quad times the base factor times a bilinear lookup computed
// here, independently of the shader, at the point the pixel's centre ray hits (plus the emission, for the
// emissive slot). The metallicRoughness test compares with the CPU reference of the multiplied factors.
#include <algorithm>
#include <cmath>
#include <sstream>

#include <gtest/gtest.h>

#include "gpu/vulkan_context.h"
#include "packed/packed_scene.h"
#include "reference/raycast_reference.h"
#include "reference/whitted_reference.h"
#include "render/renderer.h"
#include "support/quad_render_check.h"
#include "support/texture_lookup.h"
#include "support/texture_sampling.h"

namespace rs {
namespace {

constexpr std::uint32_t tex_size = 4;

// The sampler and texture coordinate set of a test's texture, and which slot it fills.
struct Sampling : test::TextureSampling {
    bool emissive = false; // the texture is the emissive one (the base colour stays white)
};

// A quad (-1, -1, 0) to (1, 1, 0) with u = x + 1, v = 1 - y (so uv spans [0, 2]: the texture repeats twice)
// in the sampling's TEXCOORD set (the other set holds a constant that would show as one flat colour), seen
// from (0, 0, 3) with half the image height covering 1.2 m at the quad, lit head-on.
Scene quad_scene(bool textured, const Sampling& sampling = {})
{
    Scene scene;
    scene.meshes.push_back(test::textured_quad_mesh(sampling.texcoord));
    scene.instances.push_back({0, glm::mat4(1.0f)});
    Material m;
    m.metallic = 0.0f;
    m.specular = 0.0f;
    m.roughness = 0.5f;
    if (textured) {
        (sampling.emissive ? m.emission : m.base_color) = glm::vec3(0.8f, 1.0f, 0.5f);
        Texture t;
        t.width = t.height = tex_size;
        for (std::uint32_t i = 0; i < 4 * tex_size * tex_size; ++i)
            t.rgba.push_back(std::uint8_t((i * 67u + 13u) % 256u));
        t.wrap_s = sampling.wrap_s;
        t.wrap_t = sampling.wrap_t;
        t.nearest = sampling.nearest;
        scene.textures.push_back(t);
        TextureRef& ref = sampling.emissive ? m.emissive_texture : m.base_color_texture;
        ref.texture = 0;
        ref.texcoord = sampling.texcoord;
        ref.transform = sampling.transform;
    }
    scene.materials.push_back(m);
    test::add_quad_light_and_camera(scene, glm::vec3(0, 0, -1));
    return scene;
}

// Renders the textured quad with raycast and checks every third pixel against the CPU lookup.
void expect_lookups(const Sampling& sampling)
{
    VulkanContext context{ContextOptions{true, std::nullopt}};
    const std::uint32_t size = 64;
    Scene textured = quad_scene(true, sampling);
    PackedScene packed = pack_scene(textured);
    Image gpu_image = test::render_once(context, packed, "raycast", make_frame_params(*textured.camera, packed, size, size, 1u, false));
    Scene white = quad_scene(false);
    PackedScene packed_white = pack_scene(white);
    Image white_image = render_raycast_reference(packed_white, make_frame_params(*white.camera, packed_white, size, size, 1u, false), 1);

    const Texture& t = textured.textures[0];
    std::size_t checked = 0, failed = 0;
    double spread = 0.0;
    test::for_each_quad_texture_sample(size, sampling.transform, [&](std::uint32_t x, std::uint32_t y, glm::vec2 st) {
        // Within float rounding of a texel edge the GPU may pick either neighbour.
        if (t.nearest && test::near_texel_edge(t, st, 1e-3f))
            return;
        // raycast's radiance is Le + (ka + kd n.l) E: linear in kd = base colour, plus the emission.
        glm::vec3 factor_times_texel = glm::vec3(0.8f, 1.0f, 0.5f) * test::texture_lookup(t, st);
        glm::vec3 expected = sampling.emissive ? white_image.at(x, y) + factor_times_texel : white_image.at(x, y) * factor_times_texel;
        glm::vec3 got = gpu_image.at(x, y);
        ++checked;
        bool bad = false;
        for (int k = 0; k < 3; ++k)
            bad = bad || !(std::abs(got[k] - expected[k]) <= 2e-3f * expected[k] + 2e-4f);
        failed += bad;
        EXPECT_FALSE(bad) << "pixel " << x << "," << y << ": GPU " << got.r << " " << got.g << " " << got.b << ", expected "
                          << expected.r << " " << expected.g << " " << expected.b;
        spread += std::abs(expected.r - expected.g);
    });
    EXPECT_GT(checked, 250u);
    EXPECT_EQ(failed, 0u);
    EXPECT_GT(spread / double(checked), 0.05) << "the expected colours hardly vary: the test would prove little";
    EXPECT_EQ(context.validation_messages(), 0u);
}

// The GPU image against the expected one on the quad's interior (test::check_quad_pixels, `absolute` its
// absolute tolerance); `untextured`, the expected image without the texture, shows that the texture matters.
void expect_matches_on_quad(const Image& gpu_image, const Image& expected, const Image& untextured, std::uint32_t size,
                            float absolute)
{
    const test::QuadPixelCheck c = test::check_quad_pixels(
        gpu_image, expected, size, absolute,
        [](std::uint32_t, std::uint32_t, glm::vec3 got, glm::vec3 want) {
            std::ostringstream s;
            s << "GPU " << got.r << " " << got.g << " " << got.b << ", expected " << want.r << " " << want.g << " " << want.b;
            return s.str();
        },
        [&](std::uint32_t x, std::uint32_t y, glm::vec3 want) { return glm::length(want - untextured.at(x, y)); });
    EXPECT_GT(c.checked, 350u);
    EXPECT_EQ(c.failed, 0u);
    EXPECT_GT(c.contrast, 0.05) << "the texture hardly changes the image: the test would prove little";
}

TEST(TexturesGpu, RaycastBaseColourTextureMatchesCpuBilinearLookups) { expect_lookups({}); }

// The transform reaches outside [0, 1] on both sides of both axes (s in [-0.6, 1.4], t in [-0.5, 2.5]), so
// every wrap mode decides texels.
TEST(TexturesGpu, ClampAndMirrorWrapNearestFilterAndTexcoordOne)
{
    expect_lookups({test::clamp_mirror_nearest_texcoord_one()});
}

TEST(TexturesGpu, EmissiveTextureMultipliesTheEmission)
{
    Sampling sampling;
    sampling.emissive = true;
    expect_lookups(sampling);
}

// metallicRoughness (3.9.2: B multiplies metallicFactor, G roughnessFactor) with a constant texel: the
// textured quad must render as the CPU reference of an untextured quad whose factors are the products,
// through the classic terms the shader derives again from the textured parameters.
TEST(TexturesGpu, MetallicRoughnessTextureScalesTheFactors)
{
    VulkanContext context{ContextOptions{true, std::nullopt}};
    const std::uint32_t size = 48;
    const float metallic = 0.9f, roughness = 0.8f;
    const std::uint8_t green = 100, blue = 150;
    auto scene_with = [&](bool textured) {
        Scene scene = quad_scene(false);
        Material& m = scene.materials[0];
        m.base_color = glm::vec3(0.9f, 0.6f, 0.3f);
        m.specular = 1.0f;
        if (textured) {
            m.metallic = metallic;
            m.roughness = roughness;
            Texture t;
            t.width = t.height = 2;
            for (int i = 0; i < 4; ++i)
                for (std::uint8_t c : {std::uint8_t(30), green, blue, std::uint8_t(255)})
                    t.rgba.push_back(c);
            scene.textures.push_back(t);
            m.metallic_roughness_texture.texture = 0;
        } else {
            m.metallic = metallic * float(blue) / 255.0f;
            m.roughness = roughness * float(green) / 255.0f;
        }
        scene.lights[0].direction = glm::normalize(glm::vec3(0.3f, 0.2f, -1.0f));
        return scene;
    };
    Scene textured = scene_with(true);
    PackedScene packed = pack_scene(textured);
    Image gpu_image = test::render_once(context, packed, "raycast", make_frame_params(*textured.camera, packed, size, size, 1u, false));
    auto reference = [&](Scene s) {
        PackedScene p = pack_scene(s);
        return render_raycast_reference(p, make_frame_params(*s.camera, p, size, size, 1u, false), 1);
    };
    Image expected = reference(scene_with(false));
    Image untextured = reference(quad_scene(false)); // to show the texture matters
    expect_matches_on_quad(gpu_image, expected, untextured, size, 2e-4f);
    EXPECT_EQ(context.validation_messages(), 0u);
}

// KHR_materials_transmission's transmissionTexture (R multiplies transmissionFactor) with a constant texel,
// through whitted: a thin-walled transmissive quad in front of a green wall must render as the CPU whitted
// reference of the untextured quad whose factor is the product.
TEST(TexturesGpu, TransmissionTextureScalesTheFactor)
{
    VulkanContext context{ContextOptions{true, std::nullopt}};
    const std::uint32_t size = 48;
    const float factor = 0.9f;
    const std::uint8_t red = 100;
    auto scene_with = [&](bool textured, float transmission) {
        Scene scene = quad_scene(false);
        Material& m = scene.materials[0];
        m.transmission = transmission;
        if (textured) {
            Texture t;
            t.width = t.height = 2;
            for (int i = 0; i < 4; ++i)
                for (std::uint8_t c : {red, std::uint8_t(7), std::uint8_t(230), std::uint8_t(255)})
                    t.rgba.push_back(c);
            scene.textures.push_back(t);
            m.transmission_texture.texture = 0;
        }
        // A green wall behind, lit by a point light between it and the quad (which does not shadow it).
        Mesh wall;
        wall.positions = {{-3, -3, -1}, {3, -3, -1}, {3, 3, -1}, {-3, 3, -1}};
        wall.normals.assign(4, glm::vec3(0, 0, 1));
        wall.triangles = {{0, 1, 2}, {0, 2, 3}};
        wall.triangle_materials = {1, 1};
        scene.meshes.push_back(wall);
        scene.instances.push_back({1, glm::mat4(1.0f)});
        Material green;
        green.metallic = 0.0f;
        green.specular = 0.0f;
        green.base_color = glm::vec3(0.1f, 0.8f, 0.2f);
        scene.materials.push_back(green);
        Light point;
        point.position = glm::vec3(0, 0, -0.5f);
        point.intensity = 0.3f;
        scene.lights.push_back(point);
        return scene;
    };
    auto whitted = [&](const Scene& scene, bool gpu) {
        PackedScene p = pack_scene(scene);
        gpu::FrameParams frame = make_frame_params(*scene.camera, p, size, size, 1u, false);
        return gpu ? test::render_once(context, p, "whitted", frame) : render_whitted_reference(p, frame, 1);
    };
    Image gpu_image = whitted(scene_with(true, factor), true);
    Image expected = whitted(scene_with(false, factor * float(red) / 255.0f), false);
    Image untextured = whitted(scene_with(false, factor), false); // to show the texture matters
    expect_matches_on_quad(gpu_image, expected, untextured, size, 5e-4f);
    EXPECT_EQ(context.validation_messages(), 0u);
}

TEST(TexturesGpu, MirrorAndClampWrapBilinear)
{
    Sampling sampling;
    sampling.wrap_s = Texture::Wrap::mirror;
    sampling.wrap_t = Texture::Wrap::clamp;
    sampling.transform = test::transform_past_every_edge();
    expect_lookups(sampling);
}

} // namespace
} // namespace rs
