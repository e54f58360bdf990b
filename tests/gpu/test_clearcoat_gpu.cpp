// KHR_materials_clearcoat in the path tracer (shaders/path.comp, lib/clearcoat.glsl, shared/bsdf.h): a coated
// floor under a uniform white environment of radiance 1, nothing else in the scene, so every pixel that
// sees the floor is the directional albedo of the coated BSDF at its viewing angle (a plane sees only the
// sky, and everything it returns goes to the sky):
//  * a smooth coat (clearcoatRoughness 0, a delta mirror) over a Lambertian base of albedo rho: the
//    extension's fresnel_coat gives exactly c F(cos theta) + (1 - c F(cos theta)) rho with the Schlick term
//    F = 0.04 + 0.96 (1 - cos theta)^5, a closed form written out here; checked in bands of viewing angle,
//    so that a coat without its Fresnel dependence on the angle fails as well as a missing coat;
//  * a rough coat over rough plastic: the mean of the pixels against the integral of the shared BSDF's
//    bsdf_eval over the hemisphere, by quadrature on the CPU, which the GPU's mixture of coat and base
//    sampling with next-event estimation and MIS must reproduce.
#include <cmath>

#include <gtest/gtest.h>

#include "gpu/vulkan_context.h"
#include "packed/packed_scene.h"
#include "reference/reference_camera.h"
#include "render/renderer.h"
#include "shared/bsdf.h"
#include "support/path_render_test.h"
#include "support/test_scenes.h"

namespace rs {
namespace {

constexpr double pi = 3.14159265358979323846;

class ClearcoatGpu : public test::PathRenderTest {};

constexpr float floor_half = 20.0f; // the floor: y = 0, x and z in [-20, 20], facing +y

Scene floor_scene(const Material& m, glm::vec3 eye, glm::vec3 target, float fov_degrees)
{
    Scene scene;
    scene.materials = {m};
    test::add_mesh(scene, test::quad_mesh({-floor_half, 0, floor_half}, {2 * floor_half, 0, 0},
                                          {0, 0, -2 * floor_half}, 0));
    scene.camera = test::look_at(eye, target, {0, 1, 0}, fov_degrees);
    scene.environment.color = glm::vec3(1.0f);
    return scene;
}

Material plastic(glm::vec3 albedo, float roughness, bool lambertian)
{
    Material m;
    m.base_color = albedo;
    m.metallic = 0.0f;
    m.roughness = roughness;
    if (lambertian)
        m.specular = 0.0f; // no specular layer: exactly Lambertian
    return m;
}

// Mean and standard error of the residuals (pixel - expected) of a set of pixels, independent samples.
struct Residuals {
    double sum = 0.0, sum2 = 0.0, expected_sum = 0.0;
    int n = 0;
    void add(double got, double expected)
    {
        sum += got - expected;
        sum2 += (got - expected) * (got - expected);
        expected_sum += expected;
        ++n;
    }
    double mean() const { return sum / n; }
    double standard_error() const { return std::sqrt(std::max(0.0, sum2 / n - mean() * mean()) / n); }
};

TEST_F(ClearcoatGpu, SmoothCoatAddsItsFresnelReflectionToTheBase)
{
    const glm::vec3 rho(0.2f, 0.4f, 0.6f);
    const float c = 0.8f;
    Material m = plastic(rho, 1.0f, true);
    m.clearcoat = c;
    m.clearcoat_roughness = 0.0f;
    // From 1 m above the floor, looking down at 40 degrees with a 60 degree field: viewing angles from 0.17
    // to nearly 1.0 in cos theta, where Schlick's F goes from about 0.4 down to 0.04.
    const glm::vec3 eye(0, 1, 0);
    Scene scene = floor_scene(m, eye, eye + glm::vec3(0, -std::sin(glm::radians(40.0f)), -std::cos(glm::radians(40.0f))), 60.0f);
    PackedScene packed = pack_scene(scene);
    const std::uint32_t size = 32, spp = 256;
    gpu::FrameParams frame = make_frame_params(*scene.camera, packed, size, size, 7u, false); // pixel centres
    Image image = render(packed, frame, spp);

    // Bands of cos theta: near grazing the coat dominates, near normal incidence it adds little.
    const double band_edges[] = {0.0, 0.35, 0.6, 1.01};
    Residuals bands[3][3];
    int floor_pixels = 0;
    for (std::uint32_t y = 0; y < size; ++y)
        for (std::uint32_t x = 0; x < size; ++x) {
            std::uint32_t rng = 0;
            glm::dvec3 d = reference_camera_direction(frame, x, y, rng);
            double t = -eye.y / d.y;
            glm::dvec3 p = glm::dvec3(eye) + t * d;
            if (!(t > 0.0) || std::abs(p.x) > floor_half - 0.5 || std::abs(p.z) > floor_half - 0.5) {
                for (int k = 0; k < 3; ++k)
                    ASSERT_NEAR(image.at(x, y)[k], 1.0f, 1e-5f) << "sky pixel " << x << "," << y;
                continue;
            }
            ++floor_pixels;
            double cos_theta = -d.y / glm::length(d);
            double fresnel = 0.04 + 0.96 * std::pow(1.0 - cos_theta, 5.0);
            int band = cos_theta < band_edges[1] ? 0 : cos_theta < band_edges[2] ? 1 : 2;
            for (int k = 0; k < 3; ++k)
                bands[band][k].add(image.at(x, y)[k], c * fresnel + (1.0 - c * fresnel) * rho[k]);
        }
    ASSERT_GT(floor_pixels, 500);
    for (int band = 0; band < 3; ++band)
        for (int k = 0; k < 3; ++k) {
            const Residuals& r = bands[band][k];
            ASSERT_GT(r.n, 50) << "band " << band;
            SCOPED_TRACE("cos theta in [" + std::to_string(band_edges[band]) + ", " + std::to_string(band_edges[band + 1]) +
                         "), channel " + std::to_string(k));
            EXPECT_NEAR(r.mean(), 0.0, 4.5 * r.standard_error() + 1e-4);
            // The coat's share is resolved: the uncoated base (rho) would be many standard errors off.
            double brightening = r.expected_sum / r.n - rho[k];
            EXPECT_GT(brightening, 8.0 * r.standard_error());
        }
}

TEST_F(ClearcoatGpu, RoughCoatMatchesTheQuadratureOfItsBsdf)
{
    Material m = plastic(glm::vec3(0.3f, 0.1f, 0.05f), 0.6f, false);
    m.clearcoat = 1.0f;
    m.clearcoat_roughness = 0.4f;
    // A narrow view (2 degrees) of the floor at 65 degrees from its normal: every pixel has nearly the same
    // viewing angle (the albedo changes by well under the noise across it).
    const float theta = glm::radians(65.0f);
    const glm::vec3 eye(0, 5.0f * std::cos(theta), 5.0f * std::sin(theta));
    Scene scene = floor_scene(m, eye, {0, 0, 0}, 2.0f);
    PackedScene packed = pack_scene(scene);
    const std::uint32_t size = 16, spp = 128;
    gpu::FrameParams frame = make_frame_params(*scene.camera, packed, size, size, 11u, false);
    Image image = render(packed, frame, spp);

    // The directional albedo of the packed material at theta_o, by the midpoint rule over the hemisphere.
    gpu::Bsdf b = gpu::make_bsdf(packed.materials[0], true);
    const glm::vec3 wo(std::sin(theta), 0.0f, std::cos(theta));
    const int n = 400;
    glm::dvec3 albedo(0.0);
    for (int it = 0; it < n; ++it)
        for (int ip = 0; ip < 4 * n; ++ip) {
            double t = (it + 0.5) * 0.5 * pi / n, phi = (ip + 0.5) * 0.5 * pi / n;
            glm::vec3 wi(float(std::sin(t) * std::cos(phi)), float(std::sin(t) * std::sin(phi)), float(std::cos(t)));
            albedo += glm::dvec3(gpu::bsdf_eval(b, wo, wi)) * std::sin(t);
        }
    albedo *= (0.5 * pi / n) * (0.5 * pi / n);

    gpu::Bsdf uncoated = b;
    uncoated.clearcoat = 0.0f;
    for (int k = 0; k < 3; ++k) {
        Residuals r;
        for (std::uint32_t y = 0; y < size; ++y)
            for (std::uint32_t x = 0; x < size; ++x)
                r.add(image.at(x, y)[k], albedo[k]);
        EXPECT_NEAR(r.mean(), 0.0, 4.5 * r.standard_error() + 2e-3 * albedo[k]) << "channel " << k << ": expected " << albedo[k];
        double base_only = 0.0;
        for (int it = 0; it < n; ++it)
            for (int ip = 0; ip < 4 * n; ip += 4) {
                double t = (it + 0.5) * 0.5 * pi / n, phi = (ip + 0.5) * 0.5 * pi / n;
                glm::vec3 wi(float(std::sin(t) * std::cos(phi)), float(std::sin(t) * std::sin(phi)), float(std::cos(t)));
                base_only += gpu::bsdf_eval(uncoated, wo, wi)[k] * std::sin(t);
            }
        base_only *= (0.5 * pi / n) * (2.0 * pi / n);
        EXPECT_GT(std::abs(albedo[k] - base_only), 8.0 * r.standard_error()) << "channel " << k << ": the coat is not resolved";
    }
}

} // namespace
} // namespace rs
