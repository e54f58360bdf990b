// The GPU `whitted` integrator against the independent CPU implementation (host/reference/whitted_reference)
// pixel by pixel, and against analytic values: a mirror in front of a uniform emitter, a glass slab at normal
// incidence, the irradiance of disk and sphere lights; that max depth and min contribution change the image
// exactly where the ray tree reaches; no self-intersection acne at grazing angles or 10^4 m from the origin;
// dropped branches counted; samples independent of batching.
//
// Tolerance of the GPU-CPU comparison: both run the same intersection arithmetic and draw the same random
// numbers, but the shader compiler may fuse multiply-adds and evaluates pow, sin, cos, normalize and division
// with GPU precision, and the reference computes refraction with another (equivalent) formula. So rays differ
// in the last bits, which rarely flips a decision at an edge, a shadow boundary or a stratum's sample
// landing just in or out of a light. Every pixel but 1% must agree within 2e-3 relative (plus 2e-4
// absolute), and the mean absolute difference must stay under 1e-3 of the image's mean.
#include <cmath>
#include <sstream>

#include <gtest/gtest.h>

#include "bvh/bvh_traversal.h"
#include "gpu/vulkan_context.h"
#include "packed/packed_scene.h"
#include "reference/whitted_reference.h"
#include "render/renderer.h"
#include "scene/gltf_loader.h"
#include "scene/json_scene_loader.h"
#include "scene/scene_defaults.h"
#include "shared/intersect_shapes.h"
#include "shared/optics.h"
#include "shared/ray_offset.h"
#include "shared/ray_tree.h"
#include "support/image_compare.h"
#include "support/test_support.h"

namespace rs {
namespace {


Scene scene_from_json(const std::string& text)
{
    std::ostringstream notes;
    Scene scene = parse_json_scene(text, "test.json", test::source_dir() / "scenes", notes);
    complete_scene(scene, notes);
    return scene;
}

class WhittedGpu : public ::testing::Test {
protected:
    VulkanContext context{ContextOptions{true, std::nullopt}};
    void TearDown() override { EXPECT_EQ(context.validation_messages(), 0u) << "Vulkan validation messages"; }

    Image render(const PackedScene& packed, const gpu::FrameParams& frame, std::uint32_t spp, std::uint32_t batch,
                 RenderCounts* counts = nullptr)
    {
        Renderer renderer(context, packed, "whitted", frame);
        for (std::uint32_t done = 0; done < spp; done += batch)
            renderer.add_samples(std::min(batch, spp - done));
        RenderCounts c = renderer.counts();
        EXPECT_EQ(c.nonfinite_samples, 0u);
        if (counts)
            *counts = c;
        return renderer.mean();
    }

    void expect_matches_cpu(const Scene& scene, std::uint32_t w, std::uint32_t h, std::uint32_t spp,
                            const TracingOptions& tracing)
    {
        PackedScene packed = pack_scene(scene);
        gpu::FrameParams frame = make_frame_params(*scene.camera, packed, w, h, 11u, spp > 1, tracing);
        RenderCounts gpu_counts;
        Image gpu_image = render(packed, frame, spp, spp, &gpu_counts);
        WhittedReferenceCounts cpu_counts;
        Image cpu_image = render_whitted_reference(packed, frame, spp, &cpu_counts);
        test::PixelComparison c = test::compare_pixels(gpu_image, cpu_image, 2e-3, 2e-4);
        EXPECT_LE(c.outlier_fraction, 0.01);
        EXPECT_LE(c.mean_abs_difference, 1e-3 * c.mean_value);
        EXPECT_GT(c.max_value, 0.05) << "the reference image is black: the test would prove nothing";
        EXPECT_NEAR(double(gpu_counts.rays), double(cpu_counts.rays), 1e-3 * double(cpu_counts.rays));
        EXPECT_EQ(gpu_counts.dropped_rays, cpu_counts.dropped);
    }
};

// Whitted's 1980 composition: a checkerboard plane, a mirror sphere, a glass sphere with Fresnel mixing, a
// point light, a blue environment.
const char* whitted_1980 = R"({
  "camera": {"position": [0, 1.4, 5], "look_at": [0, 0.9, 0], "fov": 40},
  "environment": {"color": [0.3, 0.45, 0.8]},
  "materials": [
    {"name": "floor", "kd": [0.9, 0.15, 0.1], "ka": 0.05, "checker": {"color": [0.95, 0.85, 0.1], "scale": 0.7}},
    {"name": "mirror", "kd": 0.05, "ks": 0.6, "q": 120, "k_refl": 0.85},
    {"name": "glass", "ks": 0.6, "q": 200, "k_refl": 1, "k_trans": [0.95, 0.97, 1], "ior": 1.5, "fresnel": true}
  ],
  "objects": [
    {"type": "plane", "normal": [0, 1, 0], "size": 30, "material": "floor"},
    {"type": "sphere", "center": [-0.9, 0.8, -0.6], "radius": 0.8, "material": "mirror"},
    {"type": "sphere", "center": [0.8, 0.9, 0.6], "radius": 0.65, "material": "glass"}
  ],
  "lights": [{"type": "point", "position": [2, 5, 4], "intensity": 30}]
})";

TEST_F(WhittedGpu, Whitted1980SceneMatchesCpu)
{
    TracingOptions t;
    t.max_depth = 6;
    expect_matches_cpu(scene_from_json(whitted_1980), 64, 48, 1, t);
}

// Soft shadows from a quad, a disk and a sphere light, glossy reflection, and a thin-walled pane that
// transmits without bending, with jittered samples.
const char* area_glossy = R"({
  "camera": {"position": [0, 2, 5], "look_at": [0, 0.6, 0], "fov": 45},
  "materials": [
    {"name": "floor", "kd": 0.7},
    {"name": "glossy", "kd": 0.1, "ks": 0.3, "q": 40, "k_refl": 0.7, "glossy_exponent": 60},
    {"name": "red", "kd": [0.8, 0.2, 0.2]},
    {"name": "pane", "k_refl": 1, "k_trans": [0.8, 0.9, 1], "fresnel": true, "thin_walled": true}
  ],
  "objects": [
    {"type": "plane", "normal": [0, 1, 0], "size": 20, "material": "floor"},
    {"type": "sphere", "center": [-0.8, 0.6, 0], "radius": 0.6, "material": "glossy"},
    {"type": "sphere", "center": [0.9, 0.5, 0.3], "radius": 0.5, "material": "red"},
    {"type": "plane", "center": [0.6, 0.5, 1.3], "normal": [0.3, 0, 1], "size": [0.8, 1], "material": "pane"}
  ],
  "lights": [
    {"type": "quad", "corner": [-1, 3, -1], "edge_u": [1.2, 0, 0], "edge_v": [0, 0, 1.2], "radiance": 6},
    {"type": "disk", "center": [2, 2.5, 1], "normal": [-0.5, -1, 0], "radius": 0.4, "radiance": [8, 6, 4]},
    {"type": "sphere", "center": [-2.5, 1.5, 1.5], "radius": 0.3, "radiance": [3, 4, 8]}
  ]
})";

TEST_F(WhittedGpu, AreaLightsAndGlossyMatchCpu)
{
    TracingOptions t;
    t.shadow_rays = 6;
    t.glossy_rays = 4;
    expect_matches_cpu(scene_from_json(area_glossy), 48, 40, 2, t);
}

// Glass in water in air (nested media), seen through the water's surface: refraction with the index
// ratios of each pair of media, and total internal reflection at the water surface seen from below.
const char* nested_media = R"({
  "camera": {"position": [0, 0.5, 4], "look_at": [0, -0.4, 0], "fov": 50},
  "environment": {"color": [0.6, 0.7, 0.9]},
  "materials": [
    {"name": "floor", "kd": 0.8, "checker": {"color": [0.1, 0.3, 0.8], "scale": 0.5}},
    {"name": "water", "k_refl": 1, "k_trans": 1, "ior": 1.33, "fresnel": true},
    {"name": "glass", "k_refl": 1, "k_trans": [1, 0.9, 0.8], "ior": 1.6, "fresnel": true}
  ],
  "objects": [
    {"type": "plane", "center": [0, -1.6, 0], "normal": [0, 1, 0], "size": 12, "material": "floor"},
    {"type": "mesh", "file": "meshes/cube.gltf", "material": "water",
     "transform": {"translate": [0, -0.75, 0], "scale": [2, 0.75, 2]}},
    {"type": "sphere", "center": [0.2, -0.8, 0.3], "radius": 0.45, "material": "glass"}
  ],
  "lights": [{"type": "directional", "direction": [-0.3, -1, -0.4], "intensity": 2.5}]
})";

TEST_F(WhittedGpu, NestedMediaAndTotalInternalReflectionMatchCpu)
{
    TracingOptions t;
    t.max_depth = 8;
    expect_matches_cpu(scene_from_json(nested_media), 48, 40, 1, t);
}

TEST_F(WhittedGpu, GltfCornellBoxMatchesCpu)
{
    std::ostringstream notes;
    Scene scene = load_gltf(test::source_dir() / "scenes" / "cornell-box.gltf", notes);
    complete_scene(scene, notes);
    expect_matches_cpu(scene, 40, 40, 1, TracingOptions{});
}

// ---- analytic values ----------------------------------------------------------------------------------

// Renders a JSON scene at w x h with the given ray-tree settings (pixel centres when spp is 1).
class WhittedAnalytic : public WhittedGpu {
protected:
    Image render_json(const std::string& json, std::uint32_t w, std::uint32_t h, TracingOptions t = {},
                      std::uint32_t spp = 1, RenderCounts* counts = nullptr, PackedScene* packed_out = nullptr,
                      gpu::FrameParams* frame_out = nullptr)
    {
        Scene scene = scene_from_json(json);
        PackedScene packed = pack_scene(scene);
        gpu::FrameParams frame = make_frame_params(*scene.camera, packed, w, h, 5u, spp > 1, t);
        Image image = render(packed, frame, spp, spp, counts);
        if (packed_out)
            *packed_out = std::move(packed);
        if (frame_out)
            *frame_out = frame;
        return image;
    }
};

std::string vec(glm::dvec3 v)
{
    std::ostringstream s;
    s.precision(17);
    s << "[" << v.x << ", " << v.y << ", " << v.z << "]";
    return s.str();
}

// A mirror sphere under a uniform environment: every direction it reflects sees the same radiance L, so
// every pixel on it is k_refl L, and every other pixel L. Also 10^4 m from the origin, where a reflected
// ray that hit its own sphere again would show.
TEST_F(WhittedAnalytic, MirrorInFrontOfUniformEmitterReturnsKReflTimesL)
{
    const glm::vec3 L(2.0f, 1.5f, 1.0f), k(0.7f, 0.5f, 0.3f);
    for (glm::dvec3 at : {glm::dvec3(0.0), glm::dvec3(1e4, 1e4, 1e4)}) {
        std::string json = R"({"camera": {"position": )" + vec(at + glm::dvec3(0, 0, 3)) + R"(, "look_at": )" + vec(at) +
                           R"(, "fov": 30},
            "environment": {"color": [2, 1.5, 1]},
            "materials": [{"name": "mirror", "ka": 0, "k_refl": [0.7, 0.5, 0.3]}],
            "objects": [{"type": "sphere", "center": )" + vec(at) + R"(, "radius": 0.6, "material": "mirror"}]})";
        Image image = render_json(json, 32, 32);
        int on_mirror = 0;
        for (const glm::vec3& p : image.pixels) {
            bool mirror = p.x < 1.9f;
            on_mirror += mirror;
            glm::vec3 expected = mirror ? k * L : L;
            for (int c = 0; c < 3; ++c)
                ASSERT_NEAR(p[c], expected[c], 1e-5f * expected[c]) << "at " << vec(at);
        }
        EXPECT_GT(on_mirror, 250) << "the sphere should fill about a third of the image";
    }
}

// A glass slab, ior 1.5, seen at normal incidence in front of an emitter of radiance L: Fresnel mode
// transmits (1 - F0) at each face, F0 = 0.04, so (1 - F0)^2 L = 0.9216 L reaches the camera (the front
// reflection sees the black environment; max depth 2 leaves out light reflected to and fro inside). With
// constant coefficients it is k_trans^2 L.
TEST_F(WhittedAnalytic, GlassSlabAtNormalIncidenceTransmitsOneMinusF0Squared)
{
    for (bool fresnel : {true, false}) {
        std::string glass = fresnel ? R"({"name": "glass", "k_refl": 1, "k_trans": 1, "ior": 1.5, "fresnel": true})"
                                    : R"({"name": "glass", "k_refl": 0.2, "k_trans": 0.8, "ior": 1.5})";
        std::string json = R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0], "fov": 2},
            "materials": [)" + glass + R"(, {"name": "glow", "ka": 0, "emission": [1, 2, 3]}],
            "objects": [
              {"type": "plane", "center": [0, 0, 0.5], "normal": [0, 0, 1], "size": 10, "material": "glass"},
              {"type": "plane", "center": [0, 0, -0.5], "normal": [0, 0, -1], "size": 10, "material": "glass"},
              {"type": "plane", "center": [0, 0, -3], "normal": [0, 0, 1], "size": 100, "material": "glow"}]})";
        TracingOptions t;
        t.max_depth = 2;
        Image image = render_json(json, 5, 5, t);
        const float factor = fresnel ? 0.96f * 0.96f : 0.8f * 0.8f;
        for (const glm::vec3& p : image.pixels)
            for (int c = 0; c < 3; ++c)
                EXPECT_NEAR(p[c], factor * float(c + 1), 2e-5f * float(c + 1)) << (fresnel ? "Fresnel" : "constant");
    }
}

// From inside glass (ior 1.5) towards its surface, a red emitter above it and a blue one below. Just under
// the critical angle (41.81 degrees) the ray refracts and sees red; just over it is totally internally
// reflected and sees blue. With constant coefficients (k_trans 1, k_refl 0) the transmitted share goes to
// the reflection; in Fresnel mode F = 1 there, and under it F is Schlick's at the refracted (thinner-side)
// angle, so the pixel is F blue + (1 - F) red.
TEST_F(WhittedAnalytic, JustUnderTheCriticalAngleRefractsJustOverReflectsTotally)
{
    const double critical = std::asin(1.0 / 1.5);
    for (bool fresnel : {false, true}) {
        for (double delta : {-glm::radians(0.3), glm::radians(0.3)}) {
            const double theta = critical + delta;
            std::string glass = fresnel ? R"({"name": "glass", "k_refl": 1, "k_trans": 1, "ior": 1.5, "fresnel": true})"
                                        : R"({"name": "glass", "k_trans": 1, "ior": 1.5})";
            std::string json = R"({"camera": {"position": [0, 0, 0], "look_at": )" +
                               vec(glm::dvec3(std::sin(theta), std::cos(theta), 0)) + R"(, "up": [0, 0, 1], "fov": 0.01},
                "materials": [)" + glass + R"(, {"name": "red", "ka": 0, "emission": [1, 0, 0]},
                              {"name": "blue", "ka": 0, "emission": [0, 0, 1]}],
                "objects": [
                  {"type": "plane", "center": [0, 1, 0], "normal": [0, 1, 0], "size": 1000, "material": "glass"},
                  {"type": "plane", "center": [0, 2, 0], "normal": [0, -1, 0], "size": 10000, "material": "red"},
                  {"type": "plane", "center": [0, -1, 0], "normal": [0, 1, 0], "size": 10000, "material": "blue"}]})";
            TracingOptions t;
            t.max_depth = 1;
            glm::vec3 p = render_json(json, 3, 3, t).at(1, 1);
            glm::vec3 expected(0.0f, 0.0f, 1.0f); // totally reflected
            if (delta < 0.0) {
                double cos_t = std::sqrt(1.0 - std::pow(1.5 * std::sin(theta), 2.0));
                double F = fresnel ? 0.04 + 0.96 * std::pow(1.0 - cos_t, 5.0) : 0.0;
                expected = glm::vec3(float(1.0 - F), 0.0f, float(F));
            }
            for (int c = 0; c < 3; ++c)
                EXPECT_NEAR(p[c], expected[c], 2e-3f) << (fresnel ? "Fresnel, " : "constant, ")
                                                       << glm::degrees(theta) << " degrees";
        }
    }
}

// A white diffuse floor (kd 1, the classic model: radiance kd E) directly under a disk light of radius R
// at height h: E = pi L R^2 / (h^2 + R^2) on the axis; under a sphere light of radius R at distance d,
// E = pi L (R / d)^2. The camera looks at the foot point through a tiny field of view, so every pixel
// sees the same E; 64 stratified shadow rays x 16 samples per pixel x 64 pixels estimate it.
TEST_F(WhittedAnalytic, DiskAndSphereLightIrradianceIsAnalytic)
{
    const double pi = 3.14159265358979;
    struct Case {
        const char* light;
        double E;
    } cases[] = {
        {R"({"type": "disk", "center": [0, 1, 0], "normal": [0, -1, 0], "radius": 0.4, "radiance": 1})", pi * 0.16 / 1.16},
        {R"({"type": "sphere", "center": [0, 2, 0], "radius": 0.5, "radiance": 1})", pi * 0.25 / 4.0},
        {R"({"type": "quad", "corner": [-0.01, 1.5, -0.01], "edge_u": [0.02, 0, 0], "edge_v": [0, 0, 0.02], "radiance": 2500})",
         2500.0 * 0.0004 / (1.5 * 1.5)}, // nearly a point: E = L A / h^2
    };
    for (const Case& c : cases) {
        std::string json = std::string(R"({"camera": {"position": [0, 5, 3], "look_at": [0, 0, 0], "fov": 0.5},
            "materials": [{"name": "white", "ka": 0, "kd": 1}],
            "objects": [{"type": "plane", "normal": [0, 1, 0], "size": 10, "material": "white"}],
            "lights": [)") + c.light + "]}";
        TracingOptions t;
        t.shadow_rays = 64;
        Image image = render_json(json, 8, 8, t, 16);
        double mean = 0.0;
        for (const glm::vec3& p : image.pixels)
            mean += p.x / double(image.pixels.size());
        EXPECT_NEAR(mean, c.E, 0.01 * c.E) << c.light;
    }
}

// ---- self-intersection ------------------------------------------------------------------------------------

// A diffuse sphere lit from the side by a directional light: every pixel is ka + kd max(n.l, 0) E with n
// from the analytic hit of the pixel's ray. Shadow acne would darken lit pixels, most of all at grazing
// angles near the terminator; at 10^4 m the hit point is known to about 1e-3 m, so n.l to about 1e-3.
TEST_F(WhittedAnalytic, NoAcneOnASphereLitAtGrazingAngles)
{
    for (glm::dvec3 at : {glm::dvec3(0.0), glm::dvec3(1e4, -1e4, 1e4)}) {
        std::string json = R"({"camera": {"position": )" + vec(at + glm::dvec3(0, 0, 4)) + R"(, "look_at": )" + vec(at) +
                           R"(, "fov": 32},
            "materials": [{"name": "white", "ka": 0.02, "kd": 0.9, "k_refl": 0.1}],
            "objects": [{"type": "sphere", "center": )" + vec(at) + R"(, "radius": 1, "material": "white"}],
            "lights": [{"type": "directional", "direction": [-1, 0, -0.05], "intensity": 1}]})";
        PackedScene packed;
        gpu::FrameParams frame;
        const std::uint32_t n = 64;
        Image image = render_json(json, n, n, {}, 1, nullptr, &packed, &frame);
        const glm::dvec3 l = -glm::normalize(glm::dvec3(-1, 0, -0.05));
        const glm::dvec3 eye(frame.camera_origin);
        int lit = 0, grazing = 0;
        for (std::uint32_t y = 0; y < n; ++y) {
            for (std::uint32_t x = 0; x < n; ++x) {
                double sx = 2.0 * (x + 0.5) / n - 1.0, sy = 1.0 - 2.0 * (y + 0.5) / n;
                glm::dvec3 d = glm::normalize(glm::dvec3(frame.camera_forward) + sx * glm::dvec3(frame.camera_right) +
                                              sy * glm::dvec3(frame.camera_up));
                glm::dvec3 f = eye - at;
                double b = glm::dot(f, d), disc = b * b - (glm::dot(f, f) - 1.0);
                if (disc < 0.02)
                    continue; // off the sphere or within a hair of its silhouette
                glm::dvec3 normal = f + (-b - std::sqrt(disc)) * d;
                double nl = glm::dot(normal, l);
                // The reflection sees the black sky; n.l below 0.01 is too close to the terminator to tell.
                if (nl < 0.01)
                    continue;
                double expected = 0.02 + 0.9 * nl;
                ++lit;
                grazing += nl < 0.15;
                EXPECT_NEAR(image.at(x, y).x, expected, 4e-3) << "pixel " << x << ", " << y << " at " << vec(at);
            }
        }
        EXPECT_GT(lit, 500);
        EXPECT_GT(grazing, 60) << "the test must cover grazing light";
    }
}

// A floor 10^4 m from the origin, lit 3 degrees above its horizon and seen at about 18 degrees, as an
// analytic rectangle and as two triangles: every floor pixel is kd sin(3 deg) E + k_refl L_env. Acne would
// remove the diffuse term; a reflected ray that hit the floor again would replace the environment term.
TEST_F(WhittedAnalytic, NoAcneOnAPlaneFarFromTheOrigin)
{
    const glm::dvec3 at(1e4, 1e4, -1e4);
    const double s3 = std::sin(glm::radians(3.0));
    const std::string light = vec(-glm::dvec3(std::cos(glm::radians(3.0)), s3, 0.0));
    const std::string common = R"("camera": {"position": )" + vec(at + glm::dvec3(0, 2, 6)) + R"(, "look_at": )" +
                               vec(at + glm::dvec3(0, 0, -4)) + R"(, "fov": 30},
        "environment": {"color": 1},
        "materials": [{"name": "floor", "ka": 0, "kd": 0.8, "k_refl": 0.25}],
        "lights": [{"type": "directional", "direction": )" + light + R"(, "intensity": 1}])";
    const glm::dvec3 c0 = at + glm::dvec3(-25, 0, 25), c1 = at + glm::dvec3(25, 0, 25), c2 = at + glm::dvec3(25, 0, -25),
                     c3 = at + glm::dvec3(-25, 0, -25);
    const std::string analytic = R"({"objects": [{"type": "plane", "center": )" + vec(at) +
                                 R"(, "normal": [0, 1, 0], "size": 50, "material": "floor"}],)" + common + "}";
    // The same floor as a glTF mesh would be two triangles; a quad light's mesh is exactly that, but it emits,
    // so the triangles are built here: the scene file's plane replaced after loading.
    for (bool triangles : {false, true}) {
        Scene scene = scene_from_json(analytic);
        if (triangles) {
            scene.shapes.clear();
            Mesh quad;
            quad.positions = {glm::vec3(c0), glm::vec3(c1), glm::vec3(c2), glm::vec3(c3)};
            quad.normals.assign(4, glm::vec3(0, 1, 0));
            quad.triangles = {{0, 1, 2}, {0, 2, 3}};
            quad.triangle_materials = {0, 0};
            scene.meshes.push_back(quad);
            scene.instances.push_back({std::uint32_t(scene.meshes.size() - 1), glm::mat4(1.0f)});
        }
        PackedScene packed = pack_scene(scene);
        gpu::FrameParams frame = make_frame_params(*scene.camera, packed, 48, 48, 1u, false);
        Image image = render(packed, frame, 1, 1);
        const float expected = float(0.8 * s3 + 0.25);
        int floor = 0;
        for (const glm::vec3& p : image.pixels) {
            if (p.x > 0.99f)
                continue; // the sky beyond the floor's far edge
            ++floor;
            ASSERT_NEAR(p.x, expected, 2e-3f) << (triangles ? "triangles" : "analytic rectangle");
        }
        EXPECT_GT(floor, 1500) << (triangles ? "triangles" : "analytic rectangle");
    }
}

// ---- stopping the ray tree ----------------------------------------------------------------------------

// Two mirror spheres (k_refl 0.5) side by side over a diffuse floor. Whether a pixel's tree has a branch at
// depth 2 is decided on the CPU with the BVH: the camera ray hits a mirror and its mirror ray hits a
// mirror too. Raising max depth from 1 to 2, or lowering min contribution below that branch's weight 0.25,
// must change exactly those pixels (every hit has ka > 0 and the sky is bright, so such a branch always
// adds something), and no other.
const char* two_mirrors = R"({
  "camera": {"position": [0, 1.2, 6], "look_at": [0, 1, 0], "fov": 30},
  "environment": {"color": 0.5},
  "materials": [{"name": "floor", "kd": 0.6}, {"name": "mirror", "kd": 0.05, "k_refl": 0.5}],
  "objects": [
    {"type": "plane", "normal": [0, 1, 0], "size": 40, "material": "floor"},
    {"type": "sphere", "center": [-1.05, 1, 0], "radius": 1, "material": "mirror"},
    {"type": "sphere", "center": [1.05, 1, 0], "radius": 1, "material": "mirror"}
  ],
  "lights": [{"type": "point", "position": [2, 6, 5], "intensity": 40}]
})";

std::vector<bool> pixels_with_depth_two_branch(const PackedScene& packed, const gpu::FrameParams& frame)
{
    const std::uint32_t w = frame.image.x, h = frame.image.y;
    std::vector<bool> deep(std::size_t(w) * h, false);
    for (std::uint32_t y = 0; y < h; ++y) {
        for (std::uint32_t x = 0; x < w; ++x) {
            float sx = 2.0f * (float(x) + 0.5f) / float(w) - 1.0f, sy = 1.0f - 2.0f * (float(y) + 0.5f) / float(h);
            glm::vec3 o(frame.camera_origin);
            glm::vec3 d = glm::normalize(glm::vec3(frame.camera_forward) + sx * glm::vec3(frame.camera_right) +
                                         sy * glm::vec3(frame.camera_up));
            int mirrors = 0;
            for (int bounce = 0; bounce < 2; ++bounce) {
                std::optional<Hit> hit = trace_closest(packed.bvh, packed.triangles, Ray{o, d});
                if (!hit || packed.materials[packed.triangles[hit->triangle].material].reflection.x <= 0.0f)
                    break;
                ++mirrors;
                glm::vec3 p, n;
                gpu::surface_point(packed.triangles[hit->triangle], hit->bary, p, n);
                if (glm::dot(n, d) > 0.0f)
                    n = -n;
                d = glm::normalize(gpu::mirror_direction(d, n));
                o = gpu::offset_ray_origin(p, n);
            }
            deep[y * w + x] = mirrors == 2;
        }
    }
    return deep;
}

void expect_changes_exactly(const Image& a, const Image& b, const std::vector<bool>& expected, const char* what)
{
    std::size_t changed = 0, expected_count = 0, wrong = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) {
        bool differs = glm::length(a.pixels[i] - b.pixels[i]) > 1e-6f;
        changed += differs;
        expected_count += expected[i];
        wrong += differs != expected[i];
    }
    EXPECT_GT(expected_count, a.pixels.size() / 40) << what << ": the test needs pixels with deep branches";
    EXPECT_LT(expected_count, a.pixels.size() / 2) << what;
    // Silhouette pixels may see a sphere in float on one side and not on the other.
    EXPECT_LE(wrong, a.pixels.size() / 200) << what << ": " << changed << " changed, " << expected_count << " expected";
}

TEST_F(WhittedAnalytic, MaxDepthChangesExactlyThePixelsWithDeeperBranches)
{
    PackedScene packed;
    gpu::FrameParams frame;
    TracingOptions t;
    t.max_depth = 1;
    Image one = render_json(two_mirrors, 64, 48, t, 1, nullptr, &packed, &frame);
    t.max_depth = 2;
    Image two = render_json(two_mirrors, 64, 48, t);
    expect_changes_exactly(one, two, pixels_with_depth_two_branch(packed, frame), "max depth 1 -> 2");
    t.max_depth = 0;
    Image zero = render_json(two_mirrors, 64, 48, t);
    // Depth 0 is ray casting: no pixel of the floor or the sky changes from 0 to 1, every mirror pixel does.
    std::size_t changed = 0;
    for (std::size_t i = 0; i < zero.pixels.size(); ++i)
        changed += glm::length(zero.pixels[i] - one.pixels[i]) > 1e-6f;
    EXPECT_GT(changed, zero.pixels.size() / 5);
}

TEST_F(WhittedAnalytic, MinContributionChangesExactlyThePixelsWithLighterBranches)
{
    PackedScene packed;
    gpu::FrameParams frame;
    TracingOptions t;
    t.max_depth = 6;
    t.min_contribution = 0.3f; // depth-1 branches (weight 0.5) traced, depth 2 (0.25) cut
    Image cut = render_json(two_mirrors, 64, 48, t, 1, nullptr, &packed, &frame);
    t.min_contribution = 0.2f; // depth 2 traced, depth 3 (0.125) cut
    Image kept = render_json(two_mirrors, 64, 48, t);
    expect_changes_exactly(cut, kept, pixels_with_depth_two_branch(packed, frame), "min contribution 0.3 -> 0.2");
}

// 24 glossy rays at each camera hit of the floor overflow the 16-entry stack: the lightest branches are
// dropped and counted, the same number as the CPU reference drops; 8 rays fit and drop nothing.
TEST_F(WhittedAnalytic, FullStackDropsTheLightestBranchesAndCountsThem)
{
    const char* json = R"({
      "camera": {"position": [0, 1, 3], "look_at": [0, 0, 0], "fov": 40},
      "environment": {"color": 0.8},
      "materials": [{"name": "glossy", "kd": 0.3, "k_refl": 0.5, "glossy_exponent": 50}],
      "objects": [{"type": "plane", "normal": [0, 1, 0], "size": 50, "material": "glossy"}],
      "lights": [{"type": "point", "position": [0, 3, 0], "intensity": 5}]})";
    for (std::uint32_t rays : {24u, 8u}) {
        TracingOptions t;
        t.glossy_rays = rays;
        RenderCounts counts;
        PackedScene packed;
        gpu::FrameParams frame;
        render_json(json, 24, 16, t, 1, &counts, &packed, &frame);
        WhittedReferenceCounts cpu;
        render_whitted_reference(packed, frame, 1, &cpu);
        EXPECT_EQ(counts.dropped_rays, cpu.dropped) << rays << " glossy rays";
        if (rays > gpu::RS_RAY_STACK_SIZE)
            EXPECT_GT(counts.dropped_rays, 24u * 16u) << "every floor pixel drops some of its 24 branches";
        else
            EXPECT_EQ(counts.dropped_rays, 0u);
    }
}

TEST_F(WhittedAnalytic, ImageDoesNotDependOnBatching)
{
    Scene scene = scene_from_json(area_glossy);
    PackedScene packed = pack_scene(scene);
    gpu::FrameParams frame = make_frame_params(*scene.camera, packed, 24, 16, 3u, true);
    Image once = render(packed, frame, 4, 4);
    Image split = render(packed, frame, 4, 1);
    for (std::size_t i = 0; i < once.pixels.size(); ++i)
        ASSERT_EQ(once.pixels[i], split.pixels[i]) << "pixel " << i;
}

} // namespace
} // namespace rs
