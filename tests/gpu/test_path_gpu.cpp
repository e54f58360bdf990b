// The GPU `path` integrator against independent answers:
//  * the converged images an independent renderer (Mitsuba 3) made of ../shared/scenes (skipped where that
//    folder is absent), within what Monte Carlo noise explains at the samples per pixel used here;
//  * analytic white-furnace values under a constant environment;
//  * the 1/sqrt(N) convergence of the error against a reference;
//  * no NaN or Inf from degenerate triangles and zero-area emitters;
//  * determinism however the samples are batched.
//
// How the reference thresholds are derived (not tuned): each scene is rendered as K independent renders
// (different seeds) at 64 x 64, the 256 x 256 reference averaged down over 4 x 4 blocks (its README: box
// averaging is exact). The spread of the K renders gives each pixel's variance of the mean, so the relMSE
// that noise alone explains is E = mean over pixels and channels of (s^2 + s_ref^2) / (b^2 + 0.01), with s^2
// the measured variance of the K-render mean and s_ref^2 the reference's (the same per-sample variance
// over its 16 x 4096 samples per block). A correct renderer scores E on average; the statistic's spread
// between seeds is a few percent (the README measures 1-3%), so the test allows 1.5 E. A bias of relative
// size d adds about d^2 to the relMSE of a bright pixel: with E ~ 3e-4 here, biases beyond about 1% fail.
// The mean luminance must agree within 4.5 standard errors, the standard error again from the measured
// per-pixel variances.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "gpu/vulkan_context.h"
#include "image/image_io.h"
#include "image/image_metrics.h"
#include "packed/packed_scene.h"
#include "render/renderer.h"
#include "scene/gltf_loader.h"
#include "scene/scene_loader.h"
#include "scene/material.h"
#include "scene/scene_defaults.h"
#include "shared/bsdf.h"
#include "support/test_scenes.h"
#include "support/test_support.h"

namespace rs {
namespace {

struct NoisyImage {
    Image mean;
    Image variance_of_mean; // per pixel and channel, from the spread of the independent renders
    std::uint32_t spp = 0;
    std::uint64_t nonfinite = 0;
};

class PathGpu : public ::testing::Test {
public:
    VulkanContext context{ContextOptions{true, std::nullopt}};
    void TearDown() override { EXPECT_EQ(context.validation_messages(), 0u) << "Vulkan validation messages"; }

    Image render(const PackedScene& packed, const gpu::FrameParams& frame, std::uint32_t spp, std::uint32_t batch,
                 RenderCounts* counts = nullptr)
    {
        Renderer renderer(context, packed, "path", frame);
        for (std::uint32_t done = 0; done < spp; done += batch)
            renderer.add_samples(std::min(batch, spp - done));
        RenderCounts c = renderer.counts();
        EXPECT_EQ(c.nonfinite_samples, 0u) << "NaN or infinite samples";
        EXPECT_EQ(c.truncated_invocations, 0u) << "sample loops cut short by the driver";
        if (counts)
            *counts = c;
        return renderer.mean();
    }

    // K renders with seeds 1..K of spp_each samples per pixel each; face_normals: shade every triangle
    // with its geometric normal, ignoring the vertex normals.
    NoisyImage render_noisy(const Scene& scene, std::uint32_t size, std::uint32_t spp_each, std::uint32_t k,
                            bool face_normals = false)
    {
        PackedScene packed = pack_scene(scene);
        if (face_normals)
            for (gpu::Triangle& t : packed.triangles)
                t.flags &= ~gpu::RS_TRIANGLE_HAS_NORMALS;
        std::vector<Image> images;
        NoisyImage out;
        // One renderer, restarted with each seed: building the pipeline is what costs most here.
        Renderer renderer(context, packed, "path", make_frame_params(*scene.camera, packed, size, size, 1000u, true));
        for (std::uint32_t i = 0; i < k; ++i) {
            renderer.restart(make_frame_params(*scene.camera, packed, size, size, 1000u + i, true));
            renderer.add_samples(spp_each);
            images.push_back(renderer.mean());
        }
        out.nonfinite = renderer.counts().nonfinite_samples;
        EXPECT_EQ(renderer.counts().truncated_invocations, 0u) << "sample loops cut short by the driver";
        EXPECT_EQ(out.nonfinite, 0u) << "NaN or infinite samples";
        out.spp = spp_each * k;
        out.mean = Image(size, size);
        out.variance_of_mean = Image(size, size);
        for (std::size_t p = 0; p < out.mean.pixels.size(); ++p) {
            glm::dvec3 sum(0.0), sum2(0.0);
            for (const Image& im : images) {
                glm::dvec3 v(im.pixels[p]);
                sum += v;
                sum2 += v * v;
            }
            glm::dvec3 mean = sum / double(k);
            glm::dvec3 var = glm::max((sum2 - double(k) * mean * mean) / double(k - 1), glm::dvec3(0.0));
            out.mean.pixels[p] = glm::vec3(mean);
            out.variance_of_mean.pixels[p] = glm::vec3(var / double(k));
        }
        return out;
    }
};

std::optional<std::filesystem::path> shared_scene(const std::string& name)
{
    auto shared = test::shared_dir();
    if (!shared)
        return std::nullopt;
    std::filesystem::path dir = *shared / "scenes" / name;
    if (!std::filesystem::exists(dir / (name + ".gltf")) || !std::filesystem::exists(dir / "reference.exr"))
        return std::nullopt;
    return dir;
}

Scene load_path_scene(const std::filesystem::path& file)
{
    std::ostringstream notes;
    Scene scene = load_gltf(file, notes);
    complete_scene(scene, notes, LightSources::punctual_and_emitters);
    return scene;
}

struct NoiseCheck {
    double relmse = 0.0;
    double expected = 0.0;     // what noise explains, from the measured variances
    double lum_ratio = 0.0;
    double lum_ratio_se = 0.0; // standard error of lum_ratio
};

// reference_samples: samples per pixel of the reference at the comparison resolution.
NoiseCheck check_noise(const NoisyImage& candidate, const Image& reference, double reference_samples)
{
    NoiseCheck c;
    double n = 3.0 * double(reference.pixels.size());
    double y_var = 0.0, y_ref = 0.0, y_a = 0.0;
    for (std::size_t p = 0; p < reference.pixels.size(); ++p) {
        for (int ch = 0; ch < 3; ++ch) {
            double a = candidate.mean.pixels[p][ch], b = reference.pixels[p][ch];
            double var = candidate.variance_of_mean.pixels[p][ch];
            double var_ref = var * candidate.spp / reference_samples;
            c.relmse += (a - b) * (a - b) / (b * b + 0.01);
            c.expected += (var + var_ref) / (b * b + 0.01);
        }
        glm::dvec3 v(candidate.variance_of_mean.pixels[p]);
        // Channels of one pixel are correlated (same paths): the luminance variance bound by full
        // correlation, (sum of w_c sigma_c)^2.
        double sd = 0.2126 * std::sqrt(v.r) + 0.7152 * std::sqrt(v.g) + 0.0722 * std::sqrt(v.b);
        y_var += sd * sd;
        y_ref += luminance(reference.pixels[p]);
        y_a += luminance(candidate.mean.pixels[p]);
    }
    c.relmse /= n;
    c.expected /= n;
    c.lum_ratio = y_a / y_ref;
    c.lum_ratio_se = std::sqrt(y_var) / y_ref;
    return c;
}

void expect_matches_reference(PathGpu& test, const std::string& name, std::uint32_t spp_each, bool face_normals = false)
{
    auto dir = shared_scene(name);
    if (!dir)
        GTEST_SKIP() << "../shared/scenes/" << name << " is absent";
    Scene scene = load_path_scene(*dir / (name + ".gltf"));
    Image reference = read_image(*dir / "reference.exr");
    ASSERT_EQ(reference.width, 256u);
    const std::uint32_t size = 64, k = 4;
    Image reference_small = box_downsample(reference, reference.width / size);
    double reference_spp = 4096.0 * double(reference.width / size) * double(reference.width / size);
    NoisyImage image = test.render_noisy(scene, size, spp_each, k, face_normals);
    EXPECT_EQ(image.nonfinite, 0u);
    NoiseCheck c = check_noise(image, reference_small, reference_spp);
    EXPECT_GT(c.expected, 0.0);
    EXPECT_LE(c.relmse, 1.5 * c.expected) << name << ": relMSE " << c.relmse << ", noise explains " << c.expected;
    EXPECT_NEAR(c.lum_ratio, 1.0, 4.5 * c.lum_ratio_se) << name << ": luminance ratio " << c.lum_ratio;
    std::cout << "[ path    ] " << name << " 64x64 " << image.spp << " spp: relMSE " << c.relmse << " (noise "
              << c.expected << "), lum_ratio " << c.lum_ratio << " +- " << c.lum_ratio_se << "\n";
}

TEST_F(PathGpu, CornellMatchesReference) { expect_matches_reference(*this, "cornell", 16); }
TEST_F(PathGpu, FurnaceMatchesReference) { expect_matches_reference(*this, "furnace", 8); }

// The references of glossy and mirror-glass were rendered with the spheres' face normals, not with their
// interpolated vertex normals as ../shared/scenes/README.md says (docs/path-tracing.md, "Validation"):
// the mirror sphere's reflections in reference.exr are the facet mosaic of the 64 x 32 mesh, matching a
// face-normal render to the noise level (64 x 64, 1024 spp: relMSE 0.00142 and luminance ratio 1.0002
// against 0.0014 that noise explains) while the smooth render scores 0.0070 and 1.0043. These two are
// therefore compared shaded as the reference was; the smooth shading is what `raystack render` does.
TEST_F(PathGpu, GlossyMatchesReference) { expect_matches_reference(*this, "glossy", 16, true); }
TEST_F(PathGpu, MirrorGlassMatchesReference) { expect_matches_reference(*this, "mirror-glass", 16, true); }

TEST_F(PathGpu, FurnaceSphereIsExactlyItsAlbedo)
{
    // The analytic part of the shared furnace: interior pixels 0.8, background exactly 1.
    auto dir = shared_scene("furnace");
    if (!dir)
        GTEST_SKIP() << "../shared/scenes/furnace is absent";
    Scene scene = load_path_scene(*dir / "furnace.gltf");
    NoisyImage image = render_noisy(scene, 64, 8, 4);
    Image reference = box_downsample(read_image(*dir / "reference.exr"), 4);
    double sum = 0.0, var = 0.0;
    int interior = 0;
    for (std::size_t p = 0; p < reference.pixels.size(); ++p) {
        float b = reference.pixels[p].g;
        if (b == 1.0f) { // background: a camera ray straight to the emitting enclosure
            EXPECT_FLOAT_EQ(image.mean.pixels[p].g, 1.0f) << "pixel " << p;
        } else if (std::abs(b - 0.8f) < 0.01f) {
            sum += image.mean.pixels[p].g;
            var += image.variance_of_mean.pixels[p].g;
            ++interior;
        }
    }
    ASSERT_GT(interior, 500);
    double mean = sum / interior, se = std::sqrt(var) / interior;
    EXPECT_NEAR(mean, 0.8, 4.5 * se + 1e-4) << "mean over " << interior << " interior pixels";
}

// A sphere under a constant environment of radiance 1: a convex object sees only the environment, so
// each pixel shows the directional albedo of its BSDF towards the camera: the base colour for a
// Lambertian, the integral of f cos for a metal (computed here by quadrature of the shared BSDF code, an
// integral the GPU estimates by sampling).
Scene furnace_sphere_scene(const Material& material)
{
    Scene scene;
    scene.materials = {material};
    test::add_mesh(scene, test::sphere_mesh({0, 0, 0}, 1.0f, 96, 48, 0));
    scene.environment.color = glm::vec3(1.0f);
    scene.camera = test::look_at({0, 0, 4}, {0, 0, 0}, {0, 1, 0}, 34.0f);
    return scene;
}

double metal_albedo(const Material& material, double cos_o)
{
    gpu::Material g = to_gpu_material(material);
    gpu::Bsdf b = gpu::make_bsdf(g, true);
    glm::vec3 wo(float(std::sqrt(1.0 - cos_o * cos_o)), 0.0f, float(cos_o));
    const int n = 200;
    const double pi = 3.14159265358979323846;
    double sum = 0.0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < 2 * n; ++j) {
            double theta = (i + 0.5) * 0.5 * pi / n, phi = (j + 0.5) * pi / n;
            glm::vec3 wi(float(std::sin(theta) * std::cos(phi)), float(std::sin(theta) * std::sin(phi)), float(std::cos(theta)));
            sum += gpu::bsdf_eval(b, wo, wi).g * std::sin(theta);
        }
    return sum * (0.5 * pi / n) * (pi / n);
}

TEST_F(PathGpu, WhiteFurnaceUnderConstantEnvironment)
{
    Material white;
    white.base_color = glm::vec3(1.0f);
    white.metallic = 0.0f;
    white.specular = 0.0f;
    Material grey = white;
    grey.base_color = glm::vec3(0.5f);
    Material metal;
    metal.base_color = glm::vec3(1.0f);
    metal.metallic = 1.0f;
    metal.roughness = 0.5f;
    struct Case {
        const char* name;
        Material material;
    } cases[] = {{"white Lambertian", white}, {"grey Lambertian", grey}, {"rough metal", metal}};
    const std::uint32_t size = 32;
    // The metal's albedo tabulated over cos(theta_o) in [0.5, 1] (the pixels used) and interpolated.
    std::vector<double> metal_table(33);
    for (std::size_t i = 0; i < metal_table.size(); ++i)
        metal_table[i] = metal_albedo(metal, 0.5 + 0.5 * double(i) / 32.0);
    auto metal_lookup = [&](double cos_o) {
        double t = std::clamp((cos_o - 0.5) / 0.5 * 32.0, 0.0, 32.0);
        std::size_t i = std::min<std::size_t>(std::size_t(t), 31);
        return metal_table[i] + (t - double(i)) * (metal_table[i + 1] - metal_table[i]);
    };
    for (const Case& c : cases) {
        Scene scene = furnace_sphere_scene(c.material);
        NoisyImage image = render_noisy(scene, size, 8, 4);
        // Pixels whose footprint lies well inside the silhouette, and pixels well outside it.
        Camera cam = *scene.camera;
        float t = std::tan(0.5f * cam.yfov);
        double sum = 0.0, expected = 0.0, var = 0.0;
        int interior = 0;
        for (std::uint32_t y = 0; y < size; ++y)
            for (std::uint32_t x = 0; x < size; ++x) {
                glm::vec3 d = glm::normalize(glm::vec3((2.0f * (x + 0.5f) / size - 1.0f) * t, (1.0f - 2.0f * (y + 0.5f) / size) * t, -1.0f));
                glm::vec3 o(0, 0, 4);
                float b = glm::dot(o, d), disc = b * b - (glm::dot(o, o) - 1.0f);
                float g = image.mean.at(x, y).g;
                if (disc < 0.0f) {
                    // Misses by more than a pixel: the environment, exactly.
                    float miss = std::sqrt(glm::dot(o, o) - b * b) - 1.0f;
                    float pixel_width = 4.0f * 2.0f * t / float(size); // at the sphere's distance
                    if (miss > 2.0f * pixel_width) {
                        EXPECT_FLOAT_EQ(g, 1.0f) << c.name << " background pixel " << x << "," << y;
                    }
                    continue;
                }
                float hit = -b - std::sqrt(disc);
                glm::vec3 n = glm::normalize(o + hit * d);
                double cos_o = glm::dot(n, -d);
                if (cos_o < 0.5)
                    continue;
                double e = c.material.metallic > 0.0f ? metal_lookup(cos_o) : c.material.base_color.g;
                sum += g;
                expected += e;
                var += image.variance_of_mean.at(x, y).g;
                ++interior;
            }
        ASSERT_GT(interior, 100) << c.name;
        double se = std::sqrt(var) / interior;
        // The tessellation (96 x 48) makes the silhouette and normals differ from the sphere's by < 0.1%.
        EXPECT_NEAR(sum / interior, expected / interior, 4.5 * se + 2e-3) << c.name;
        std::cout << "[ path    ] furnace " << c.name << ": " << sum / interior << " expected " << expected / interior
                  << " +- " << se << "\n";
    }
}

// The shared Cornell box at 16 x 16 (its reference averaged down) after 16, 64, 256 and 1024 samples per
// pixel: the RMSE at each, and the least-squares slope of log RMSE over log N.
struct ErrorCurve {
    std::vector<double> rmse;
    double slope = 0.0;
};

ErrorCurve cornell_error_curve(const VulkanContext& context, const std::filesystem::path& dir, bool low_discrepancy)
{
    Scene scene = load_path_scene(dir / "cornell.gltf");
    Image reference = box_downsample(read_image(dir / "reference.exr"), 16);
    PackedScene packed = pack_scene(scene);
    TracingOptions sampling;
    sampling.low_discrepancy = low_discrepancy;
    gpu::FrameParams frame = make_frame_params(*scene.camera, packed, 16, 16, 5u, true, sampling);
    Renderer renderer(context, packed, "path", frame);
    ErrorCurve curve;
    std::vector<double> log_n, log_rmse;
    std::uint32_t done = 0;
    for (std::uint32_t n : {16u, 64u, 256u, 1024u}) {
        renderer.add_samples(n - done);
        done = n;
        ImageMetrics m = compare_images(renderer.mean(), reference);
        curve.rmse.push_back(m.rmse);
        log_n.push_back(std::log(double(n)));
        log_rmse.push_back(std::log(m.rmse));
        std::cout << "[ path    ] cornell 16x16, " << (low_discrepancy ? "sobol" : "independent") << ", " << n
                  << " spp: RMSE " << m.rmse << " relMSE " << m.relmse << "\n";
    }
    EXPECT_EQ(renderer.counts().nonfinite_samples, 0u);
    double mx = 0, my = 0;
    for (std::size_t i = 0; i < log_n.size(); ++i) {
        mx += log_n[i] / log_n.size();
        my += log_rmse[i] / log_n.size();
    }
    double sxy = 0, sxx = 0;
    for (std::size_t i = 0; i < log_n.size(); ++i) {
        sxy += (log_n[i] - mx) * (log_rmse[i] - my);
        sxx += (log_n[i] - mx) * (log_n[i] - mx);
    }
    curve.slope = sxy / sxx;
    return curve;
}

TEST_F(PathGpu, ErrorFallsAsInverseSquareRootOfSamples)
{
    auto dir = shared_scene("cornell");
    if (!dir)
        GTEST_SKIP() << "../shared/scenes/cornell is absent";
    // With independent numbers the error of an unbiased estimator falls as N^-1/2; a bias flattens it.
    EXPECT_NEAR(cornell_error_curve(context, *dir, false).slope, -0.5, 0.1);
}

TEST_F(PathGpu, SobolSamplesConvergeFasterThanIndependentOnes)
{
    auto dir = shared_scene("cornell");
    if (!dir)
        GTEST_SKIP() << "../shared/scenes/cornell is absent";
    const ErrorCurve independent = cornell_error_curve(context, *dir, false);
    const ErrorCurve sobol = cornell_error_curve(context, *dir, true);
    // Scrambled nets are unbiased (each point is uniform) and stratify what a path draws, so the error is
    // lower at every sample count and falls at least as fast as N^-1/2: a bias would flatten the curve.
    for (std::size_t i = 0; i < sobol.rmse.size(); ++i)
        EXPECT_LT(sobol.rmse[i], independent.rmse[i]) << "checkpoint " << i;
    EXPECT_LT(sobol.slope, -0.45);
}

TEST_F(PathGpu, DegenerateTrianglesAndZeroAreaLightsGiveNoNaN)
{
    Scene scene;
    Material white;
    white.base_color = glm::vec3(0.8f);
    white.metallic = 0.0f;
    Material metal;
    metal.metallic = 1.0f;
    metal.roughness = 0.2f;
    Material glass;
    glass.metallic = 0.0f;
    glass.roughness = 0.0f;
    glass.transmission = 1.0f;
    glass.volume = true;
    Material lamp;
    lamp.base_color = glm::vec3(0.0f);
    lamp.emission = glm::vec3(5.0f);
    lamp.double_sided = true;
    scene.materials = {white, metal, glass, lamp};
    test::add_mesh(scene, test::quad_mesh({-2, 0, 2}, {4, 0, 0}, {0, 0, -4}, 0));
    test::add_mesh(scene, test::sphere_mesh({-0.6f, 0.5f, 0}, 0.5f, 16, 8, 1));
    test::add_mesh(scene, test::sphere_mesh({0.6f, 0.5f, 0}, 0.5f, 16, 8, 2));
    test::add_mesh(scene, test::quad_mesh({-0.5f, 2.0f, -0.5f}, {1, 0, 0}, {0, 0, 1}, 3));
    // Degenerate geometry: repeated vertices, collinear vertices, a zero-length normal, and emitters of
    // zero area (which the emitter table must leave out), some of them in view.
    Mesh bad;
    bad.positions = {{0, 0.5f, 1}, {0, 0.5f, 1}, {0, 0.5f, 1}, {-1, 1, 0.5f}, {0, 1, 0.5f}, {1, 1, 0.5f},
                     {0.2f, 0.3f, 1.2f}, {0.4f, 0.3f, 1.2f}, {0.3f, 0.6f, 1.2f}};
    bad.normals = {{0, 1, 0}, {0, 1, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 0}, {0, 0, 1}, {0, 0, 1}};
    bad.triangles = {{0, 1, 2}, {3, 4, 5}, {6, 7, 8}, {3, 5, 4}};
    bad.triangle_materials = {3, 3, 0, 3};
    test::add_mesh(scene, bad);
    scene.environment.color = glm::vec3(0.2f);
    scene.camera = test::look_at({0, 1.2f, 3.5f}, {0, 0.6f, 0}, {0, 1, 0}, 50.0f);
    PackedScene packed = pack_scene(scene);
    EXPECT_EQ(packed.emitters.size(), 2u) << "only the lamp's two triangles have area";
    gpu::FrameParams frame = make_frame_params(*scene.camera, packed, 32, 32, 9u, true);
    RenderCounts counts;
    Image image = render(packed, frame, 16, 16, &counts);
    EXPECT_EQ(counts.nonfinite_samples, 0u);
    for (const glm::vec3& p : image.pixels)
        ASSERT_TRUE(std::isfinite(p.r) && std::isfinite(p.g) && std::isfinite(p.b));

    // Only zero-area emitters: an empty emitter table, NEE skips them.
    Scene dark = scene;
    dark.meshes.erase(dark.meshes.begin() + 3);
    dark.instances.clear();
    for (std::uint32_t i = 0; i < dark.meshes.size(); ++i)
        dark.instances.push_back({i, glm::mat4(1.0f)});
    PackedScene dark_packed = pack_scene(dark);
    EXPECT_TRUE(dark_packed.emitters.empty());
    Image dark_image = render(dark_packed, make_frame_params(*dark.camera, dark_packed, 32, 32, 9u, true), 8, 8, &counts);
    EXPECT_EQ(counts.nonfinite_samples, 0u);
}

TEST_F(PathGpu, PunctualLightsAreExact)
{
    // A Lambertian floor of albedo 0.5 at y = 0, one light, nothing else: the pixel looking straight down
    // at the foot point shows (0.5 / pi) E, E the irradiance there, exactly, because a delta light is
    // sampled exactly and nothing else lights the floor. KHR_lights_punctual units: a point light of
    // intensity I W/sr at height h gives I / h^2, a spot the same inside its inner cone, a directional
    // light of E W/m^2 at incidence theta gives E cos(theta).
    struct Case {
        const char* name;
        Light light;
        double irradiance;
    };
    Light point;
    point.position = {0, 2, 0};
    point.intensity = 8.0f;
    Light spot = point;
    spot.kind = Light::Kind::spot;
    spot.direction = {0, -1, 0};
    spot.inner_cone = 0.3f;
    spot.outer_cone = 0.6f;
    Light sun;
    sun.kind = Light::Kind::directional;
    sun.direction = glm::normalize(glm::vec3(1, -1, 0));
    sun.intensity = 3.0f;
    const Case cases[] = {{"point", point, 8.0 / 4.0}, {"spot", spot, 8.0 / 4.0}, {"directional", sun, 3.0 * std::sqrt(0.5)}};
    for (const Case& c : cases) {
        Scene scene;
        Material floor;
        floor.base_color = glm::vec3(0.5f);
        floor.metallic = 0.0f;
        floor.specular = 0.0f;
        scene.materials = {floor};
        test::add_mesh(scene, test::quad_mesh({-10, 0, 10}, {20, 0, 0}, {0, 0, -20}, 0));
        scene.lights = {c.light};
        scene.camera = test::look_at({0, 5, 0.001f}, {0, 0, 0}, {0, 0, -1}, 10.0f);
        PackedScene packed = pack_scene(scene);
        gpu::FrameParams frame = make_frame_params(*scene.camera, packed, 33, 33, 0u, false);
        Image image = render(packed, frame, 1, 1);
        double expected = 0.5 / 3.14159265358979323846 * c.irradiance;
        EXPECT_NEAR(image.at(16, 16).g, expected, 1e-4 * expected) << c.name;
    }
}

TEST_F(PathGpu, AreaLightsGiveTheirAnalyticIrradiance)
{
    // The native format's area lights are emitters the path tracer samples (next-event estimation with
    // MIS). Above a Lambertian floor (albedo 0.5) the foot point's irradiance is, in closed form:
    //   a sphere of radius r and radiance L at height h: E = pi L (r / h)^2;
    //   a square of side 2a centred at height h, facing down: four times the corner form factor of an
    //   a x a rectangle, E = pi L F, F = 4 (1 / 2 pi) [X / sqrt(1 + X^2) atan(X / sqrt(1 + X^2)) x 2], X = a / h.
    const double pi = 3.14159265358979323846, L = 3.0, h = 2.0, r = 0.5, a = 0.5;
    double x = a / h, s = std::sqrt(1.0 + x * x);
    double square_form_factor = 4.0 / (2.0 * pi) * 2.0 * (x / s) * std::atan(x / s);
    struct Case {
        const char* name;
        std::string light; // JSON; empty: the square as emissive triangles
        double irradiance;
    } cases[] = {
        {"sphere", R"({"type": "sphere", "center": [0, 2, 0], "radius": 0.5, "radiance": 3})", pi * L * (r / h) * (r / h)},
        {"quad", R"({"type": "quad", "corner": [-0.5, 2, -0.5], "edge_u": [1, 0, 0], "edge_v": [0, 0, 1], "radiance": 3})",
         pi * L * square_form_factor},
        // The same square as four triangles of unequal areas (two rectangles, 0.6 and 0.4 wide, each cut
        // along a diagonal): the emitter is chosen by the cdf and the chosen interval's number reused for
        // the point (lib/emitters.glsl), which must keep the points uniform over the whole square.
        {"square of triangles", "", pi * L * square_form_factor},
    };
    for (const Case& c : cases) {
        std::filesystem::path file = test::scratch_dir() / "light.json";
        // Seen from 45 degrees through a 1-degree view (the lights stay out of it), the floor patch spans
        // +-5 cm around the foot point, where the irradiance falls by < 0.1%.
        std::ofstream(file) << R"({"camera": {"position": [0, 3, 3], "look_at": [0, 0, 0], "fov": 1},
            "materials": [{"name": "floor", "base_color": 0.5, "roughness": 1, "specular": 0}],
            "objects": [{"type": "plane", "normal": [0, 1, 0], "size": 20, "material": "floor"}],
            "lights": [)" << c.light << "]}";
        std::ostringstream notes;
        Scene scene = load_scene(file, notes);
        if (c.light.empty()) {
            Material lamp;
            lamp.base_color = glm::vec3(0.0f);
            lamp.emission = glm::vec3(float(L));
            scene.materials.push_back(lamp);
            Mesh square;
            square.name = "square light";
            for (float x : {-0.5f, 0.1f, 0.5f})
                for (float z : {-0.5f, 0.5f})
                    square.positions.push_back(glm::vec3(x, float(h), z));
            square.normals.assign(square.positions.size(), glm::vec3(0.0f, -1.0f, 0.0f));
            // Wound so that the front faces (counter-clockwise seen from the front) look down.
            square.triangles = {{0, 2, 3}, {0, 3, 1}, {2, 4, 5}, {2, 5, 3}};
            square.triangle_materials.assign(4, std::uint32_t(scene.materials.size() - 1));
            scene.meshes.push_back(square);
            scene.instances.push_back({std::uint32_t(scene.meshes.size() - 1), glm::mat4(1.0f)});
        }
        complete_scene(scene, notes, LightSources::punctual_and_emitters);
        ASSERT_EQ(scene.lights.size(), c.light.empty() ? 0u : 1u) << c.name;
        NoisyImage image = render_noisy(scene, 8, 64, 4);
        double sum = 0.0, var = 0.0;
        for (std::size_t p = 0; p < image.mean.pixels.size(); ++p) {
            sum += image.mean.pixels[p].g;
            var += image.variance_of_mean.pixels[p].g;
        }
        double n = double(image.mean.pixels.size());
        double expected = 0.5 / pi * c.irradiance;
        EXPECT_NEAR(sum / n, expected, 4.5 * std::sqrt(var) / n + 3e-3 * expected) << c.name;
    }
}

TEST_F(PathGpu, ImageDoesNotDependOnBatching)
{
    Scene scene = test::showcase_scene();
    std::ostringstream notes;
    complete_scene(scene, notes, LightSources::punctual_and_emitters);
    PackedScene packed = pack_scene(scene);
    gpu::FrameParams frame = make_frame_params(*scene.camera, packed, 24, 16, 3u, true);
    Image once = render(packed, frame, 6, 6);
    Image split = render(packed, frame, 6, 1);
    ASSERT_EQ(once.pixels.size(), split.pixels.size());
    for (std::size_t i = 0; i < once.pixels.size(); ++i)
        ASSERT_EQ(once.pixels[i], split.pixels[i]) << "pixel " << i;
}

} // namespace
} // namespace rs
