// The path tracer's environment lighting and thin-lens camera against independent computations:
//  * the equirectangular convention (shared/environment_map.h) seen by camera rays: -Z at the map's centre,
//    +X a quarter turn to its right, +Y at the top row, and the rotation about +Y;
//  * a diffuse plane under a map with a small, very bright sun: every pixel is albedo / pi times the
//    irradiance, integrated here over the texels by quadrature; only importance sampling of the map
//    (with MIS against BSDF sampling) converges to it at a few samples per pixel;
//  * the thin lens: a plane in focus is as sharp as with the pinhole; out of focus, an edge spreads into
//    the profile of a disk of the aperture's radius, computed in closed form.
#include <cmath>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "gpu/vulkan_context.h"
#include "packed/environment_map.h"
#include "packed/packed_scene.h"
#include "render/renderer.h"
#include "shared/environment_map.h"
#include "support/path_render_test.h"
#include "support/test_scenes.h"

namespace rs {
namespace {

constexpr double pi = 3.14159265358979323846;

class PathEnvironmentGpu : public test::PathRenderTest {};

// A scene whose only geometry is a speck far behind the camera (the BVH needs a primitive).
Scene empty_scene()
{
    Scene scene;
    Material m;
    scene.materials = {m};
    test::add_mesh(scene, test::quad_mesh({0, 0, 1000}, {0.001f, 0, 0}, {0, 0.001f, 0}, 0));
    return scene;
}

TEST_F(PathEnvironmentGpu, CameraRaysSeeTheMapInItsConvention)
{
    // A 8 x 4 map, every texel its own colour; a narrow camera looking along an axis sees the texel of
    // that axis: -Z the centre (u = 1/2), +X u = 3/4, -X u = 1/4, +Y the top row.
    Image map(8, 4);
    for (std::uint32_t y = 0; y < 4; ++y)
        for (std::uint32_t x = 0; x < 8; ++x)
            map.at(x, y) = glm::vec3(float(x + 1), float(y + 1), 0.5f);
    struct View {
        glm::vec3 direction;
        float rotation;
        glm::uvec2 texel;
    } views[] = {
        // A hair above the horizon (v = 1/2 is a row boundary), so row 1 of 4.
        {{0, 0.01f, -1}, 0.0f, {4, 1}},     // -Z: u = 1/2, the centre column
        {{1, 0.01f, -0.01f}, 0.0f, {5, 1}}, // +X: u = 3/4 - a hair
        {{-1, 0.01f, -0.01f}, 0.0f, {2, 1}}, // -X: u = 1/4 + a hair
        {{0.01f, 1, -0.3f}, 0.0f, {4, 0}},  // near the zenith: the top row
        // Turned by 90 degrees about +Y (counter-clockwise seen from above): what lay towards -Z now lies
        // towards -X.
        {{-1, 0.01f, -0.01f}, float(pi / 2), {4, 1}},
    };
    for (const View& v : views) {
        Scene scene = empty_scene();
        glm::vec3 up = std::abs(v.direction.y) > 0.9f ? glm::vec3(0, 0, -1) : glm::vec3(0, 1, 0);
        scene.camera = test::look_at({0, 0, 0}, v.direction, up, 0.5f);
        scene.environment.color = glm::vec3(1.0f);
        scene.environment.rotation_y = v.rotation;
        PackedScene packed = pack_scene(scene);
        packed.environment_map = pack_environment_map(map);
        gpu::FrameParams frame = make_frame_params(*scene.camera, packed, 3, 3, 0u, false);
        Image image = render(packed, frame, 1);
        glm::vec3 expected = map.at(v.texel.x, v.texel.y);
        EXPECT_EQ(image.at(1, 1), expected) << "looking along " << v.direction.x << "," << v.direction.y << ","
                                            << v.direction.z << " rotated " << v.rotation;
    }
}

// A sky of smooth radiance with a sun of a few texels a thousand times brighter.
Image sun_and_sky(std::uint32_t w, std::uint32_t h)
{
    Image map(w, h);
    for (std::uint32_t y = 0; y < h; ++y)
        for (std::uint32_t x = 0; x < w; ++x) {
            float v = (y + 0.5f) / h, u = (x + 0.5f) / w;
            map.at(x, y) = glm::vec3(0.2f + 0.3f * (1.0f - v), 0.3f + 0.2f * u, 0.6f * (1.0f - v) + 0.05f);
        }
    for (std::uint32_t y = 5; y < 7; ++y)
        for (std::uint32_t x = 40; x < 42; ++x)
            map.at(x, y) = glm::vec3(400.0f, 380.0f, 300.0f);
    return map;
}

// Irradiance on a surface of normal n: the integral of L max(0, n.d) over the sphere, each texel by an
// 8 x 8 midpoint rule in (u, v) with the solid angle (2 pi / W)(pi / H) sin(theta) per unit (u, v).
// second_moment (green channel): the integral of L^2 max(0, n.d), for the variance of cosine sampling.
glm::dvec3 irradiance(const Image& map, glm::vec3 n, float rotation, double* second_moment = nullptr)
{
    double m2 = 0.0;
    const int sub = 8;
    glm::dvec3 e(0.0);
    for (std::uint32_t y = 0; y < map.height; ++y)
        for (std::uint32_t x = 0; x < map.width; ++x)
            for (int j = 0; j < sub; ++j)
                for (int i = 0; i < sub; ++i) {
                    glm::vec2 uv((x + (i + 0.5f) / sub) / map.width, (y + (j + 0.5f) / sub) / map.height);
                    glm::vec3 d = gpu::environment_from_map(gpu::environment_direction(uv), rotation);
                    double c = std::max(0.0f, glm::dot(n, d));
                    double d_omega = (2.0 * pi / map.width) * (pi / map.height) * std::sin(pi * uv.y) / (sub * sub);
                    e += glm::dvec3(map.at(x, y)) * c * d_omega;
                    m2 += double(map.at(x, y).g) * map.at(x, y).g * c * d_omega;
                }
    if (second_moment)
        *second_moment = m2;
    return e;
}

TEST_F(PathEnvironmentGpu, DiffusePlaneUnderASunlitSkyGetsTheIrradiance)
{
    Image map = sun_and_sky(64, 32);
    const float albedo = 0.5f;
    glm::vec3 n = glm::normalize(glm::vec3(0.4f, 1.0f, 0.3f));
    for (float rotation : {0.0f, 2.0f}) {
        Scene scene;
        Material m;
        m.base_color = glm::vec3(albedo);
        m.metallic = 0.0f;
        m.specular = 0.0f;
        scene.materials = {m};
        // A large square of normal n; the camera looks at it from 2 m along n.
        glm::vec3 t = glm::normalize(glm::cross(n, glm::vec3(0, 0, 1)));
        glm::vec3 b = glm::cross(t, n);
        test::add_mesh(scene, test::quad_mesh(-20.0f * t - 20.0f * b, 40.0f * b, 40.0f * t, 0));
        scene.camera = test::look_at(2.0f * n, {0, 0, 0}, b, 20.0f);
        scene.environment.color = glm::vec3(1.0f);
        scene.environment.rotation_y = rotation;
        PackedScene packed = pack_scene(scene);
        packed.environment_map = pack_environment_map(map);
        gpu::FrameParams frame = make_frame_params(*scene.camera, packed, 16, 16, 21u, true);
        Image image = render(packed, frame, 16);
        glm::dvec3 mean(0.0), mean2(0.0);
        for (const glm::vec3& p : image.pixels) {
            mean += glm::dvec3(p);
            mean2 += glm::dvec3(p) * glm::dvec3(p);
        }
        double count = double(image.pixels.size());
        mean /= count;
        glm::dvec3 se = glm::sqrt(glm::max(mean2 / count - mean * mean, glm::dvec3(0.0)) / count);
        double m2 = 0.0;
        glm::dvec3 e = irradiance(map, n, rotation, &m2);
        glm::dvec3 expected = double(albedo) / pi * e;
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(mean[c], expected[c], 4.5 * se[c] + 1e-3 * expected[c]) << "rotation " << rotation << ", channel " << c;
        // Importance sampling makes the sun cheap. Cosine-weighted BSDF sampling alone estimates E by
        // pi L(w), of relative variance pi (integral of L^2 cos) / E^2 - 1 per sample; the per-pixel noise
        // here must be well under a third of what that gives at 16 spp.
        double cosine_only = std::sqrt((pi * m2 / (e.g * e.g) - 1.0) / 16.0);
        double measured = se.g * std::sqrt(count) / mean.g;
        EXPECT_LT(measured, cosine_only / 3.0) << "rotation " << rotation;
        std::cout << "[ path    ] sunlit plane, rotation " << rotation << ": relative noise per pixel " << measured
                  << ", cosine sampling alone " << cosine_only << "\n";
    }
}

TEST_F(PathEnvironmentGpu, ThinLensBlursWhatIsOutOfFocus)
{
    // An emitting half-plane x < 0 at z = 0, radiance 1, seen from z = 4 along -Z; the image spans
    // x in [-2, 2] at the plane, 32 pixels wide.
    Scene scene;
    Material lamp;
    lamp.base_color = glm::vec3(0.0f);
    lamp.emission = glm::vec3(1.0f);
    scene.materials = {lamp};
    test::add_mesh(scene, test::quad_mesh({-50, -50, 0}, {50, 0, 0}, {0, 100, 0}, 0));
    const float distance = 4.0f, half_width = 2.0f;
    const std::uint32_t w = 32, h = 8;
    float yfov = 2.0f * std::atan(half_width * float(h) / float(w) / distance);
    scene.camera = test::look_at({0, 0, distance}, {0, 0, 0}, {0, 1, 0}, glm::degrees(yfov));
    const float aperture = 0.5f;
    for (float focus : {distance, distance / 2.0f}) {
        scene.camera->aperture_radius = aperture;
        scene.camera->focus_distance = focus;
        PackedScene packed = pack_scene(scene);
        gpu::FrameParams frame = make_frame_params(*scene.camera, packed, w, h, 4u, true);
        Image image = render(packed, frame, 64);
        // Points of the plane a pixel sees: its pinhole point moved by minus the lens offset scaled by
        // |d - f| / f, a uniform disk of radius r around it.
        double r = aperture * std::abs(distance - focus) / focus;
        auto covered = [&](double x) { // fraction of the disk around x that lies at x' < 0
            if (r == 0.0)
                return x < 0.0 ? 1.0 : 0.0;
            double s = std::clamp(x / r, -1.0, 1.0);
            return (std::acos(s) - s * std::sqrt(1.0 - s * s)) / pi;
        };
        for (std::uint32_t x = 0; x < w; ++x) {
            double expected = 0.0;
            const int sub = 64;
            for (int i = 0; i < sub; ++i)
                expected += covered(-half_width + 2.0 * half_width * (x + (i + 0.5) / sub) / w) / sub;
            double column = 0.0;
            for (std::uint32_t y = 0; y < h; ++y)
                column += image.at(x, y).g / h;
            if (r == 0.0) {
                EXPECT_EQ(column, expected) << "in focus, column " << x; // every sample the pinhole's point
            } else {
                // Each pixel mean is a fraction of 64 Bernoulli samples; over 8 rows the standard error is
                // at most 0.5 / sqrt(512).
                EXPECT_NEAR(column, expected, 4.5 * 0.5 / std::sqrt(512.0)) << "out of focus, column " << x;
            }
        }
    }
}

} // namespace
} // namespace rs
