// The bindless texture path (render/bindless_textures.h, the *_bindless shaders; docs/textures.md) against
// the buffer path and against CPU lookups written here (support/texture_lookup.h, and a trilinear lookup over
// the host's mip chain below): wrap modes, NEAREST and bilinear, TEXCOORD_1 and KHR_texture_transform, mip
// levels chosen by ray cones on a floor at grazing angles, linear (already decoded sRGB) baseColor texels, a
// normal map, and the alpha MASK test in traversal (camera rays and shadow rays).
//
// Tolerance. raycast's radiance is linear in the base colour here (no specular layer, no metal:
// host/scene/material.h), so each pixel divided by the untextured (white) render is the filtered texel
// value, compared in texel units (0..1). The buffer path filters in float; lavapipe's hardware path (llvmpipe's
// 8-bit AoS sampler for RGBA8) quantises each bilinear weight to 1/256 and returns 8-bit results, so one
// bilinear lookup may be off by up to 1/256 per axis times the contrast between neighbouring texels (at most
// 1) plus half a unit in the last place of the 8-bit result: 2/256 + 0.5/255 < 0.0098; trilinear adds the
// level weight's quantisation, 1/256 times the (smaller) contrast between levels. tolerance = 3.5/255 = 0.0137
// covers that. A wrong wrap mode, a wrong mip level or a second sRGB decode moves the test textures' values by
// far more (each test checks that the wrong answer would fail in many pixels).
//
// These tests skip where the device has no descriptor indexing for sampled images (Mesa 22.3's lavapipe,
// the system driver CI runs). Run them on Mesa 25 with
//   RAYSTACK_VALIDATE=1 tools/mesa_side_by_side.sh run build/<dir>/rs_gpu_tests --gtest_filter='BindlessTexturesGpu.*'
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <vector>

#include <gtest/gtest.h>

#include "gpu/vulkan_context.h"
#include "packed/mip_chain.h"
#include "packed/packed_scene.h"
#include "render/renderer.h"
#include "scene/gltf_textures.h"
#include "support/bindless_texture_test.h"
#include "support/quad_render_check.h"
#include "support/test_scenes.h"
#include "support/texture_lookup.h"
#include "support/texture_sampling.h"

namespace rs {
namespace {

constexpr float tolerance = 3.5f / 255.0f; // texel units; see the header comment

// Skips without descriptor indexing for sampled images; checks the validation layers after each test.
class BindlessTexturesGpu : public test::BindlessTextureTest {};

// Texel value rgb from a textured pixel and the same pixel untextured (white): the radiance is linear in it.
glm::vec3 texel_of(glm::vec3 textured, glm::vec3 white) { return textured / glm::max(white, glm::vec3(1e-9f)); }

float max_difference(glm::vec3 a, glm::vec3 b)
{
    glm::vec3 d = glm::abs(a - b);
    return std::max({d.r, d.g, d.b});
}

// Deterministic pseudo-random 8-bit texels (a PCG hash of the index), alpha 255.
Texture noise_texture(std::uint32_t width, std::uint32_t height, std::uint32_t seed)
{
    Texture t;
    t.width = width;
    t.height = height;
    for (std::uint32_t i = 0; i < 4 * width * height; ++i) {
        std::uint32_t h = i * 747796405u + 2891336453u * (seed + 1u);
        h = ((h >> ((h >> 28u) + 4u)) ^ h) * 277803737u;
        h = (h >> 22u) ^ h;
        t.rgba.push_back(i % 4 == 3 ? std::uint8_t(255) : std::uint8_t(h));
    }
    return t;
}

// --- Level 0: wrap modes, filters, texture coordinate sets (the quad of TexturesGpu) ---

using Sampling = test::TextureSampling;

// A quad (-1, -1, 0) to (1, 1, 0) with u = x + 1, v = 1 - y in the sampling's TEXCOORD set, seen from
// (0, 0, 3) with half the image height covering 1.2 m at the quad, lit head-on. Textured, it carries a 4 x 4
// texture, magnified (level 0 with the sampler's magFilter).
Scene quad_scene(bool textured, const Sampling& s, const Texture& texture)
{
    Scene scene;
    scene.meshes.push_back(test::textured_quad_mesh(s.texcoord));
    scene.instances.push_back({0, glm::mat4(1.0f)});
    Material m = test::matte_material();
    if (textured) {
        Texture t = texture;
        t.wrap_s = s.wrap_s;
        t.wrap_t = s.wrap_t;
        t.nearest = s.nearest;
        scene.textures.push_back(t);
        m.base_color_texture.texture = 0;
        m.base_color_texture.texcoord = s.texcoord;
        m.base_color_texture.transform = s.transform;
    }
    scene.materials.push_back(m);
    test::add_quad_light_and_camera(scene, glm::vec3(0, 0, -1));
    return scene;
}

// Renders the quad on both paths; every third pixel of the bindless image must show the CPU lookup, and the
// buffer path's value, within `tolerance`; `wrong` is a sampling that must be told apart in many pixels.
void expect_level_zero_lookups(const VulkanContext& context, const Sampling& sampling, const Sampling& wrong,
                               const Texture& texture)
{
    const std::uint32_t size = 64;
    const Scene textured = quad_scene(true, sampling, texture);
    const auto [bindless, buffers, white] = test::render_texture_paths(
        context, [&](bool with) { return quad_scene(with, sampling, texture); }, size);
    Texture t = textured.textures[0], t_wrong = texture;
    t_wrong.wrap_s = wrong.wrap_s;
    t_wrong.wrap_t = wrong.wrap_t;
    t_wrong.nearest = wrong.nearest;
    std::size_t checked = 0, failed = 0, wrong_would_fail = 0;
    float worst = 0.0f, worst_paths = 0.0f;
    test::for_each_quad_texture_sample(size, sampling.transform, [&](std::uint32_t x, std::uint32_t y, glm::vec2 st) {
        // Within float rounding of a texel edge either neighbour is right.
        if (t.nearest && test::near_texel_edge(t, st, 2e-2f))
            return;
        const glm::vec3 expected = test::texture_lookup(t, st);
        const glm::vec3 got = texel_of(bindless.at(x, y), white.at(x, y));
        const glm::vec3 reference = texel_of(buffers.at(x, y), white.at(x, y));
        ++checked;
        worst = std::max(worst, max_difference(got, expected));
        worst_paths = std::max(worst_paths, max_difference(got, reference));
        bool bad = !(max_difference(got, expected) <= tolerance) || !(max_difference(got, reference) <= tolerance);
        failed += bad;
        EXPECT_FALSE(bad) << "pixel " << x << "," << y << ": bindless " << got.r << " " << got.g << " " << got.b
                          << ", CPU " << expected.r << " " << expected.g << " " << expected.b << ", buffers "
                          << reference.r << " " << reference.g << " " << reference.b;
        wrong_would_fail += max_difference(test::texture_lookup(t_wrong, st), expected) > 2.0f * tolerance;
    });
    EXPECT_GT(checked, 250u);
    EXPECT_EQ(failed, 0u);
    EXPECT_GT(wrong_would_fail, checked / 5) << "the wrong sampler would hardly differ: the test would prove little";
    std::printf("[ bindless ] level 0: %zu pixels, largest difference %.4f from the CPU lookup, %.4f from the buffer "
                "path (tolerance %.4f); the wrong sampler differs in %zu\n",
                checked, worst, worst_paths, tolerance, wrong_would_fail);
}

Texture quad_texture()
{
    Texture t;
    t.width = t.height = 4;
    for (std::uint32_t i = 0; i < 4 * 16; ++i)
        t.rgba.push_back(std::uint8_t((i * 67u + 13u) % 256u));
    return t;
}

TEST_F(BindlessTexturesGpu, RepeatBilinearUnderTextureTransformMatchesCpuAndBuffers)
{
    Sampling wrong;
    wrong.nearest = true;
    expect_level_zero_lookups(context, {}, wrong, quad_texture());
}

// s in [-0.6, 1.4], t in [-0.5, 2.5]: every wrap mode decides texels.
TEST_F(BindlessTexturesGpu, ClampAndMirrorWrapNearestTexcoordOne)
{
    const Sampling sampling = test::clamp_mirror_nearest_texcoord_one();
    const Sampling wrong = test::with_wrap_modes(sampling, Texture::Wrap::repeat, Texture::Wrap::repeat);
    expect_level_zero_lookups(context, sampling, wrong, quad_texture());
}

TEST_F(BindlessTexturesGpu, MirrorAndClampWrapBilinear)
{
    Sampling past_every_edge;
    past_every_edge.transform = test::transform_past_every_edge();
    const Sampling sampling = test::with_wrap_modes(past_every_edge, Texture::Wrap::mirror, Texture::Wrap::clamp);
    const Sampling wrong = test::with_wrap_modes(past_every_edge, Texture::Wrap::clamp, Texture::Wrap::mirror);
    expect_level_zero_lookups(context, sampling, wrong, quad_texture());
}

// baseColor texels are sRGB in the file and linear once loaded (gltf_textures.h decodes them with the exact
// IEC 61966-2-1 curve, checked by GltfTextures.*): the bindless images must hand them to the shader as
// stored (UNORM). Here the texels are an sRGB ramp decoded as the loader does; an _SRGB image would decode
// them a second time, which the check below would see.
TEST_F(BindlessTexturesGpu, DecodedSrgbBaseColourIsNotDecodedAgain)
{
    Texture t;
    t.width = t.height = 4;
    for (std::uint32_t i = 0; i < 16; ++i)
        for (std::uint32_t c = 0; c < 4; ++c) {
            float encoded = c == 3 ? 1.0f : float((i * 16u + c * 40u) % 256u) / 255.0f;
            t.rgba.push_back(std::uint8_t(std::lround(255.0f * (c == 3 ? 1.0f : srgb_to_linear(encoded)))));
        }
    // The wrong answer: sampling the once-decoded texels decoded again.
    Sampling sampling;
    sampling.nearest = true;
    sampling.transform = glm::mat3(1.0f);
    const std::uint32_t size = 64;
    const Scene textured = quad_scene(true, sampling, t);
    const Image bindless = test::render_on_texture_path(context, textured, "raycast", size, TexturePath::bindless);
    const Image white =
        test::render_on_texture_path(context, quad_scene(false, sampling, t), "raycast", size, TexturePath::buffers);
    std::size_t checked = 0, failed = 0, double_decode_would_fail = 0;
    test::for_each_quad_texture_sample(size, sampling.transform, [&](std::uint32_t x, std::uint32_t y, glm::vec2 st) {
        if (test::near_texel_edge(textured.textures[0], st, 2e-2f))
            return;
        const glm::vec3 expected = test::texture_lookup(textured.textures[0], st);
        const glm::vec3 got = texel_of(bindless.at(x, y), white.at(x, y));
        ++checked;
        bool bad = !(max_difference(got, expected) <= tolerance);
        failed += bad;
        EXPECT_FALSE(bad) << "pixel " << x << "," << y << ": " << got.r << " " << got.g << " " << got.b << ", expected "
                          << expected.r << " " << expected.g << " " << expected.b;
        glm::vec3 twice(srgb_to_linear(expected.r), srgb_to_linear(expected.g), srgb_to_linear(expected.b));
        double_decode_would_fail += max_difference(twice, expected) > 2.0f * tolerance;
    });
    EXPECT_GT(checked, 250u);
    EXPECT_EQ(failed, 0u);
    EXPECT_GT(double_decode_would_fail, checked / 2);
}

// --- Mip levels from ray cones ---

// Level `lod` of the chain (as the buffer path defines it: level 0 with magFilter up to 0, then trilinear
// between floor(lod) and floor(lod) + 1, clamped to the last level), by support/texture_lookup.h per level.
glm::vec3 trilinear_lookup(const std::vector<Texture>& levels, glm::vec2 st, float lod)
{
    if (!(lod > 0.0f))
        return test::texture_lookup(levels[0], st);
    const float level = std::min(lod, float(levels.size() - 1));
    const std::size_t l0 = std::size_t(std::floor(level));
    const float f = level - float(l0);
    glm::vec3 a = test::texture_lookup(levels[l0], st);
    return f > 0.0f ? glm::mix(a, test::texture_lookup(levels[l0 + 1], st), f) : a;
}

// The host's mip chain (packed/mip_chain.h, checked by MipChain.*) split into one Texture per level.
std::vector<Texture> mip_levels(const Texture& t)
{
    const std::vector<std::uint32_t> chain = build_mip_chain(t);
    std::vector<Texture> levels;
    std::size_t first = 0;
    for (std::uint32_t k = 0; k < mip_level_count(t.width, t.height); ++k) {
        Texture level = t;
        level.width = std::max(t.width >> k, 1u);
        level.height = std::max(t.height >> k, 1u);
        level.rgba.resize(4 * std::size_t(level.width) * level.height);
        std::memcpy(level.rgba.data(), chain.data() + first, level.rgba.size());
        first += std::size_t(level.width) * level.height;
        levels.push_back(level);
    }
    return levels;
}

// A floor at y = -1 from z = 2 to z = -60, 8 texels a metre of a 64 x 64 noise texture (its levels all
// differ), seen from (0, 0, 3) looking along -z: the ray cones run from magnification (level 0) to the last
// level. Noise averages to grey in the upper levels, so "one level off would fail" is asked of the pixels
// below level 3, where neighbouring levels differ most.
TEST_F(BindlessTexturesGpu, ConeLevelsOnAGrazingFloorMatchCpuTrilinearAndBuffers)
{
    const Texture texture = noise_texture(64, 64, 7);
    auto floor_scene = [&](bool textured) {
        Scene scene;
        Material m = test::matte_material();
        if (textured) {
            scene.textures.push_back(texture);
            m.base_color_texture.texture = 0;
        }
        scene.materials.push_back(m);
        Mesh quad = test::quad_mesh({-30, -1, 2}, {0, 0, -62}, {60, 0, 0}, 0);
        for (glm::vec3 p : quad.positions)
            quad.texcoords0.push_back(glm::vec2(p.x, p.z) * 0.125f);
        test::add_mesh(scene, quad);
        Light l;
        l.kind = Light::Kind::directional;
        l.direction = glm::vec3(0, -1, 0);
        scene.lights.push_back(l);
        Camera c;
        c.camera_to_world[3] = glm::vec4(0, 0, 3, 1);
        c.yfov = 2.0f * std::atan(1.2f / 3.0f);
        scene.camera = c;
        return scene;
    };
    const std::uint32_t size = 48;
    const auto [bindless, buffers, white] = test::render_texture_paths(context, floor_scene, size);
    const std::vector<Texture> levels = mip_levels(texture);
    const float tan_half = 1.2f / 3.0f;
    const float spread = std::atan(2.0f * tan_half / float(size));
    std::size_t checked = 0, failed = 0, next_level_would_fail = 0, minified = 0, low_levels = 0;
    float worst = 0.0f, worst_paths = 0.0f;
    for (std::uint32_t y = size / 2 + 1; y < size; ++y)
        for (std::uint32_t x = 0; x < size; ++x) {
            glm::vec3 d = glm::normalize(glm::vec3(tan_half * (2.0f * (x + 0.5f) / size - 1.0f),
                                                   tan_half * (1.0f - 2.0f * (y + 0.5f) / size), -1.0f));
            float t = -1.0f / d.y;
            glm::vec3 hit = glm::vec3(0, 0, 3) + t * d;
            if (!(hit.z < 1.8f && hit.z > -59.0f && std::abs(hit.x) < 29.0f))
                continue;
            // The level the ray cone asks for (textures.glsl): 8 texels a metre, cosine clamped at 1/64.
            float lod = std::log2(8.0f * spread * t / std::max(std::abs(d.y), 1.0f / 64.0f));
            glm::vec2 st = glm::vec2(hit.x, hit.z) * 0.125f;
            const glm::vec3 expected = trilinear_lookup(levels, st, lod);
            const glm::vec3 got = texel_of(bindless.at(x, y), white.at(x, y));
            const glm::vec3 reference = texel_of(buffers.at(x, y), white.at(x, y));
            ++checked;
            minified += lod > 1.0f;
            worst = std::max(worst, max_difference(got, expected));
            worst_paths = std::max(worst_paths, max_difference(got, reference));
            bool bad = !(max_difference(got, expected) <= tolerance) || !(max_difference(got, reference) <= tolerance);
            failed += bad;
            EXPECT_FALSE(bad) << "pixel " << x << "," << y << " (lod " << lod << "): bindless " << got.r << " " << got.g
                              << " " << got.b << ", CPU " << expected.r << " " << expected.g << " " << expected.b
                              << ", buffers " << reference.r << " " << reference.g << " " << reference.b;
            if (lod < 3.0f) {
                ++low_levels;
                next_level_would_fail +=
                    max_difference(trilinear_lookup(levels, st, std::max(lod, 0.0f) + 1.0f), expected) > 2.0f * tolerance;
            }
        }
    EXPECT_GT(checked, 400u);
    EXPECT_GT(minified, 200u);
    EXPECT_GT(low_levels, 200u);
    EXPECT_EQ(failed, 0u);
    EXPECT_GT(next_level_would_fail, low_levels * 3 / 4) << "one level off would hardly differ: the test proves little";
    std::printf("[ bindless ] mips: %zu pixels (%zu above level 1), largest difference %.4f from the CPU trilinear "
                "lookup, %.4f from the buffer path (tolerance %.4f); one level off differs in %zu of the %zu below "
                "level 3\n",
                checked, minified, worst, worst_paths, tolerance, next_level_would_fail, low_levels);
}

// --- Normal map and alpha MASK ---

// A quad whose normal texture holds one tilted normal in every texel (so any filter weights give it
// exactly), with given tangents, under an oblique light: the bindless render must equal the buffer path's
// (NormalMapsGpu.* checks that one against the CPU reference of the analytic mapped normal).
TEST_F(BindlessTexturesGpu, NormalMapShadesAsOnTheBufferPath)
{
    auto scene_with = [](bool mapped) {
        Scene scene;
        Material m = test::matte_material();
        m.base_color = glm::vec3(0.8f, 0.7f, 0.6f);
        if (mapped) {
            Texture t;
            t.width = t.height = 4;
            for (int i = 0; i < 16; ++i)
                t.rgba.insert(t.rgba.end(), {200, 90, 210, 255});
            scene.textures.push_back(t);
            m.normal_texture.texture = 0;
        }
        scene.materials.push_back(m);
        Mesh quad = test::quad_mesh({-1, -1, 0}, {2, 0, 0}, {0, 2, 0}, 0);
        for (glm::vec3 p : quad.positions)
            quad.texcoords0.push_back(glm::vec2(p.x + 1.0f, 1.0f - p.y) * 0.5f);
        quad.tangents.assign(quad.positions.size(), glm::vec4(1, 0, 0, 1));
        test::add_mesh(scene, quad);
        test::add_quad_light_and_camera(scene, glm::normalize(glm::vec3(0.5f, -0.3f, -1.0f)));
        return scene;
    };
    const std::uint32_t size = 48;
    const auto [bindless, buffers, flat] = test::render_texture_paths(context, scene_with, size);
    std::size_t checked = 0, failed = 0;
    double contrast = 0.0;
    for (std::uint32_t y = 4; y < size - 4; ++y)
        for (std::uint32_t x = 4; x < size - 4; ++x) {
            const glm::vec3 got = bindless.at(x, y), want = buffers.at(x, y);
            ++checked;
            bool bad = !(max_difference(got, want) <= 1e-5f + 1e-4f * std::max({want.r, want.g, want.b}));
            failed += bad;
            EXPECT_FALSE(bad) << "pixel " << x << "," << y << ": bindless " << got.r << ", buffers " << want.r;
            contrast = std::max(contrast, double(max_difference(want, flat.at(x, y))));
        }
    EXPECT_EQ(failed, 0u);
    EXPECT_GT(contrast, 0.05) << "the normal map hardly changes the image: the test would prove little";
}

// alphaMode MASK in traversal (lib/hit_filter.glsl): a quad with a NEAREST 4 x 4 checker of alpha 0 and 1
// floats in front of a wall under an oblique light. Camera rays see the wall through its holes and shadow
// rays carry the checker's shadow onto the wall; both paths must decide every intersection alike (pixels
// whose ray meets the checker within float rounding of a texel edge may differ: at most 2%).
TEST_F(BindlessTexturesGpu, AlphaMaskCoverageAndShadowsAsOnTheBufferPath)
{
    auto scene_with = [](bool masked) {
        Scene scene;
        Material wall = test::matte_material();
        scene.materials.push_back(wall);
        Material mask = test::matte_material();
        mask.base_color = glm::vec3(0.9f, 0.3f, 0.2f);
        if (masked) {
            Texture t;
            t.width = t.height = 4;
            t.nearest = true;
            for (int y = 0; y < 4; ++y)
                for (int x = 0; x < 4; ++x)
                    t.rgba.insert(t.rgba.end(), {255, 255, 255, std::uint8_t((x + y) % 2 ? 255 : 0)});
            scene.textures.push_back(t);
            mask.base_color_texture.texture = 0;
            mask.alpha_mode = Material::AlphaMode::mask;
        }
        scene.materials.push_back(mask);
        test::add_mesh(scene, test::quad_mesh({-3, -3, -1}, {6, 0, 0}, {0, 6, 0}, 0));
        Mesh quad = test::quad_mesh({-0.6f, -0.6f, 0.5f}, {1.2f, 0, 0}, {0, 1.2f, 0}, 1);
        for (glm::vec3 p : quad.positions)
            quad.texcoords0.push_back(glm::vec2(p.x + 0.6f, 0.6f - p.y) / 1.2f);
        test::add_mesh(scene, quad);
        test::add_quad_light_and_camera(scene, glm::normalize(glm::vec3(0.4f, 0.3f, -1.0f)));
        return scene;
    };
    const std::uint32_t size = 64;
    const auto [bindless, buffers, opaque] = test::render_texture_paths(context, scene_with, size);
    std::size_t differ = 0, masked_matters = 0;
    for (std::uint32_t y = 0; y < size; ++y)
        for (std::uint32_t x = 0; x < size; ++x) {
            differ += max_difference(bindless.at(x, y), buffers.at(x, y)) > 1e-4f;
            masked_matters += max_difference(buffers.at(x, y), opaque.at(x, y)) > 0.05f;
        }
    EXPECT_LE(differ, size * size / 50);
    EXPECT_GT(masked_matters, size * size / 10) << "the mask hardly changes the image: the test would prove little";
    std::printf("[ bindless ] alpha mask: %zu of %u pixels differ from the buffer path; the mask changes %zu\n", differ,
                size * size, masked_matters);
}

// A textured scene through whitted and path too (their *_bindless builds): the same pixels as the buffer
// path up to the filter precision, scaled by the radiance. Same seed, same samples: only the texel values
// differ, by at most `tolerance` each (texel values of the quad texture are at least 13/255, so relative to
// the radiance they scale, well under 2 % on average).
void expect_integrator_agrees(const VulkanContext& context, const char* integrator)
{
    const Scene scene = quad_scene(true, Sampling{}, quad_texture());
    PackedScene packed = pack_scene(scene);
    gpu::FrameParams frame = make_frame_params(*scene.camera, packed, 32, 32, 3u, false);
    std::vector<Image> images;
    for (TexturePath path : {TexturePath::buffers, TexturePath::bindless}) {
        Renderer r(context, packed, integrator, frame, path);
        EXPECT_EQ(r.texture_path(), path);
        r.add_samples(4);
        images.push_back(r.mean());
    }
    double sum = 0.0, sum_difference = 0.0;
    for (std::uint32_t y = 0; y < 32; ++y)
        for (std::uint32_t x = 0; x < 32; ++x)
            for (int k = 0; k < 3; ++k) {
                sum += images[0].at(x, y)[k];
                sum_difference += std::abs(images[0].at(x, y)[k] - images[1].at(x, y)[k]);
            }
    EXPECT_GT(sum, 1.0);
    EXPECT_LT(sum_difference / sum, 0.02);
    std::printf("[ bindless ] %s: mean relative difference from the buffer path %.5f\n", integrator, sum_difference / sum);
}

TEST_F(BindlessTexturesGpu, WhittedAgreesWithTheBufferPath) { expect_integrator_agrees(context, "whitted"); }

TEST_F(BindlessTexturesGpu, PathAgreesWithTheBufferPath) { expect_integrator_agrees(context, "path"); }

} // namespace
} // namespace rs
