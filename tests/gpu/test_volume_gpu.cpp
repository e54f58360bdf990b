// KHR_materials_volume in the path tracer (shaders/lib/media.glsl) against closed forms of Beer-Lambert
// absorption, T = attenuationColor^(d / attenuationDistance) = exp(-sigma_a d) per channel:
//  * an index-matched (ior 1), smooth slab under a white environment: every camera ray crosses it without
//    bending or reflection, so each pixel is exactly T of its own path length through the slab, which also
//    shows that the path leaves the medium at the back face (else the segment to the environment, of
//    infinite length, would absorb everything);
//  * the same slab of glass (ior 1.5), where the interfaces reflect R = ((n - 1) / (n + 1))^2 at normal
//    incidence: the slab returns R + (1 - R)^2 T / (1 - R T) of a uniform environment (the incoherent sum of
//    the inter-reflections), which the stochastic paths must average to within their noise;
//  * a thin-walled material (no volume) with the same attenuation does not absorb;
//  * next-event estimation inside a medium: a diffuse floor and a point light inside an index-matched
//    absorbing box, seen from outside: the shadow ray is attenuated over its length too.
#include <cmath>

#include <gtest/gtest.h>

#include "gpu/vulkan_context.h"
#include "packed/packed_scene.h"
#include "reference/reference_camera.h"
#include "render/renderer.h"
#include "support/path_render_test.h"
#include "support/test_scenes.h"

namespace rs {
namespace {

constexpr double pi = 3.14159265358979323846;

class VolumeGpu : public test::PathRenderTest {};

const glm::vec3 attenuation_color(0.8f, 0.5f, 0.2f);
constexpr float attenuation_distance = 2.0f;
constexpr float slab_thickness = 1.5f; // along z, from z = -0.75 to 0.75

Material slab_material(float ior, bool volume)
{
    Material m;
    m.base_color = glm::vec3(1.0f);
    m.metallic = 0.0f;
    m.roughness = 0.0f;
    m.transmission = 1.0f;
    m.ior = ior;
    m.volume = volume;
    m.thickness = volume ? slab_thickness : 0.0f;
    m.attenuation_color = attenuation_color;
    m.attenuation_distance = attenuation_distance;
    return m;
}

// A slab wide enough that every camera ray enters through its front (+z) face and leaves through its back,
// under a white environment; the camera on +z looks down -z.
Scene slab_scene(float ior, bool volume, float fov_degrees)
{
    Scene scene;
    scene.materials = {slab_material(ior, volume)};
    const float h = 0.5f * slab_thickness;
    test::add_mesh(scene, test::box_mesh({-20, -20, -h}, {20, 20, h}, 0));
    scene.camera = test::look_at({0, 0, 4}, {0, 0, 0}, {0, 1, 0}, fov_degrees);
    scene.environment.color = glm::vec3(1.0f);
    return scene;
}

// exp(-sigma_a d) with sigma_a = -ln(c) / attenuationDistance, per channel.
glm::dvec3 transmittance(double length)
{
    glm::dvec3 t;
    for (int c = 0; c < 3; ++c)
        t[c] = std::exp(std::log(double(attenuation_color[c])) * length / attenuation_distance);
    return t;
}

TEST_F(VolumeGpu, IndexMatchedSlabTransmitsBeerLambertExactly)
{
    Scene scene = slab_scene(1.0f, true, 40.0f);
    PackedScene packed = pack_scene(scene);
    const std::uint32_t size = 16;
    gpu::FrameParams frame = make_frame_params(*scene.camera, packed, size, size, 0u, false);
    Image image = render(packed, frame, 1); // 1 spp: the pixel centres, one deterministic path each
    for (std::uint32_t y = 0; y < size; ++y)
        for (std::uint32_t x = 0; x < size; ++x) {
            std::uint32_t rng = 0;
            glm::vec3 d = reference_camera_direction(frame, x, y, rng);
            glm::dvec3 expected = transmittance(slab_thickness / std::abs(double(d.z)));
            for (int c = 0; c < 3; ++c)
                ASSERT_NEAR(image.at(x, y)[c], expected[c], 2e-4 * expected[c] + 1e-6)
                    << "pixel " << x << "," << y << " channel " << c;
        }
}

TEST_F(VolumeGpu, GlassSlabTransmitsBeerLambertBetweenFresnelInterfaces)
{
    // Nearly normal incidence (a 2 degree field of view: the Fresnel reflectance varies by < 1e-5 over it).
    Scene scene = slab_scene(1.5f, true, 2.0f);
    PackedScene packed = pack_scene(scene);
    const std::uint32_t size = 16, spp = 64;
    gpu::FrameParams frame = make_frame_params(*scene.camera, packed, size, size, 3u, true);
    Image image = render(packed, frame, spp);
    const double r = 0.04; // ((1.5 - 1) / (1.5 + 1))^2
    glm::dvec3 t = transmittance(slab_thickness);
    for (int c = 0; c < 3; ++c) {
        const double expected = r + (1 - r) * (1 - r) * t[c] / (1 - r * t[c]);
        double sum = 0.0, sum2 = 0.0;
        for (std::uint32_t y = 0; y < size; ++y)
            for (std::uint32_t x = 0; x < size; ++x) {
                double v = image.at(x, y)[c];
                sum += v;
                sum2 += v * v;
            }
        const double n = double(size) * size, mean = sum / n;
        const double standard_error = std::sqrt(std::max(0.0, sum2 / n - mean * mean) / n);
        EXPECT_NEAR(mean, expected, 4.5 * standard_error + 1e-4)
            << "channel " << c << ": without absorption it would be 1, without the interfaces " << t[c];
        EXPECT_GT(1.0 - mean, 10.0 * standard_error) << "channel " << c << ": no absorption";
    }
}

TEST_F(VolumeGpu, ThinWallsDoNotAbsorb)
{
    Scene scene = slab_scene(1.0f, false, 40.0f);
    PackedScene packed = pack_scene(scene);
    gpu::FrameParams frame = make_frame_params(*scene.camera, packed, 8, 8, 0u, false);
    Image image = render(packed, frame, 1);
    for (std::uint32_t y = 0; y < 8; ++y)
        for (std::uint32_t x = 0; x < 8; ++x)
            for (int c = 0; c < 3; ++c)
                ASSERT_NEAR(image.at(x, y)[c], 1.0f, 1e-5f) << "pixel " << x << "," << y;
}

TEST_F(VolumeGpu, ShadowRaysInsideAMediumAreAttenuated)
{
    // Inside an index-matched absorbing box [-3, 3]^3: a diffuse floor at y = -1 (albedo rho) and a point light
    // of intensity I at (0, 1, 0). The environment is black, so each pixel that sees the floor is exactly
    // T(camera ray inside the box) x rho / pi x I cos(theta) / r^2 x T(r).
    const float rho = 0.5f, intensity = 10.0f, floor_y = -1.0f;
    const glm::vec3 light(0, 1, 0);
    Scene scene;
    scene.materials = {slab_material(1.0f, true), Material{}};
    scene.materials[1].base_color = glm::vec3(rho);
    scene.materials[1].metallic = 0.0f;
    scene.materials[1].specular = 0.0f; // exactly Lambertian
    test::add_mesh(scene, test::box_mesh({-3, -3, -3}, {3, 3, 3}, 0));
    test::add_mesh(scene, test::quad_mesh({-2, floor_y, 2}, {4, 0, 0}, {0, 0, -4}, 1)); // faces +y
    Light l;
    l.kind = Light::Kind::point;
    l.position = light;
    l.intensity = intensity;
    scene.lights = {l};
    scene.camera = test::look_at({0, 1, 6}, {0, floor_y, 0}, {0, 1, 0}, 20.0f);
    PackedScene packed = pack_scene(scene);
    const std::uint32_t size = 12;
    gpu::FrameParams frame = make_frame_params(*scene.camera, packed, size, size, 0u, false);
    Image image = render(packed, frame, 1);
    const glm::vec3 eye(0, 1, 6);
    int checked = 0;
    for (std::uint32_t y = 0; y < size; ++y)
        for (std::uint32_t x = 0; x < size; ++x) {
            std::uint32_t rng = 0;
            glm::dvec3 d = reference_camera_direction(frame, x, y, rng);
            double t_floor = (floor_y - eye.y) / d.y;
            glm::dvec3 p = glm::dvec3(eye) + t_floor * d;
            if (!(t_floor > 0.0) || std::abs(p.x) > 1.9 || std::abs(p.z) > 1.9)
                continue;
            double t_enter = (3.0 - eye.z) / d.z; // the box's +z face
            glm::dvec3 to_light = glm::dvec3(light) - p;
            double r = glm::length(to_light);
            glm::dvec3 shadow = transmittance(r), camera = transmittance(t_floor - t_enter);
            for (int c = 0; c < 3; ++c) {
                double expected = camera[c] * rho / pi * intensity * (to_light.y / r) / (r * r) * shadow[c];
                ASSERT_NEAR(image.at(x, y)[c], expected, 1e-3 * expected + 1e-6) << "pixel " << x << "," << y << " channel " << c;
            }
            ++checked;
        }
    EXPECT_GT(checked, 60);
}

} // namespace
} // namespace rs
