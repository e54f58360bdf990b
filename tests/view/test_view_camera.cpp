// The viewer's camera motions against their geometric definitions, and the JSON it prints.
#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scene/scene_loader.h"
#include "support/test_scenes.h"
#include "support/test_support.h"
#include "view/refinement.h"
#include "view/view_camera.h"

namespace rs {
namespace {

void expect_near(glm::vec3 a, glm::vec3 b, float tolerance, const char* what)
{
    EXPECT_LE(glm::length(a - b), tolerance) << what << ": (" << a.x << ", " << a.y << ", " << a.z << ") vs (" << b.x << ", "
                                             << b.y << ", " << b.z << ")";
}

Bounds unit_box()
{
    Bounds b;
    b.extend(glm::vec3(-1.0f));
    b.extend(glm::vec3(1.0f));
    return b;
}

TEST(ViewCamera, ReproducesTheFilesCamera)
{
    Camera file = test::look_at(glm::vec3(1.0f, 2.0f, 5.0f), glm::vec3(0.0f, 0.5f, 0.0f), glm::vec3(0, 1, 0), 40.0f);
    ViewCamera v = view_camera_from(file, unit_box());
    Camera back = to_camera(v);
    for (int c = 0; c < 4; ++c)
        expect_near(glm::vec3(back.camera_to_world[c]), glm::vec3(file.camera_to_world[c]), 1e-5f, "column");
    EXPECT_FLOAT_EQ(back.yfov, file.yfov);
    // look_at on the view axis, at the depth of the scene's centre.
    glm::vec3 forward = -glm::vec3(file.camera_to_world[2]);
    EXPECT_NEAR(glm::dot(v.look_at - v.position, forward), glm::dot(-v.position, forward), 1e-5f);
    expect_near(glm::normalize(v.look_at - v.position), forward, 1e-5f, "view axis");
}

TEST(ViewCamera, OrbitKeepsThePivotAndTheDistance)
{
    ViewCamera v{glm::vec3(0.0f, 1.0f, 4.0f), glm::vec3(0.0f, 1.0f, 0.0f), glm::vec3(0, 1, 0), 0.7f};
    orbit(v, float(M_PI) / 2.0f, 0.0f); // a quarter turn about +Y through the pivot
    expect_near(v.look_at, glm::vec3(0.0f, 1.0f, 0.0f), 1e-6f, "pivot");
    EXPECT_NEAR(glm::length(v.position - v.look_at), 4.0f, 1e-5f);
    EXPECT_NEAR(v.position.y, 1.0f, 1e-5f);
    EXPECT_NEAR(std::abs(v.position.x), 4.0f, 1e-4f) << "moved a quarter circle";
    // Pitch stops short of the pole: the view never lines up with up.
    orbit(v, 0.0f, 10.0f);
    glm::vec3 forward = view_forward(v);
    EXPECT_LT(std::abs(glm::dot(forward, glm::vec3(0, 1, 0))), std::cos(0.017f));
    EXPECT_NEAR(glm::length(v.position - v.look_at), 4.0f, 1e-4f);
}

TEST(ViewCamera, LookAroundTurnsAboutTheEye)
{
    ViewCamera v{glm::vec3(0.0f, 0.0f, 3.0f), glm::vec3(0.0f), glm::vec3(0, 1, 0), 0.7f};
    look_around(v, 0.3f, 0.2f);
    expect_near(v.position, glm::vec3(0.0f, 0.0f, 3.0f), 1e-6f, "eye");
    EXPECT_NEAR(glm::length(v.look_at - v.position), 3.0f, 1e-5f);
    EXPECT_GT(v.look_at.y, 0.0f) << "a positive pitch looks up";
}

TEST(ViewCamera, PanMovesBothPointsWithTheCursor)
{
    ViewCamera v{glm::vec3(0.0f, 0.0f, 2.0f), glm::vec3(0.0f), glm::vec3(0, 1, 0), 2.0f * std::atan(0.5f)};
    // tan(yfov/2) = 0.5 at distance 2: the window is 2 m high at the pivot, 100 px: 2 cm per pixel.
    pan(v, glm::vec2(10.0f, -5.0f), 100.0f);
    expect_near(v.look_at, glm::vec3(-0.2f, -0.1f, 0.0f), 1e-5f, "pivot follows the cursor");
    expect_near(v.position - v.look_at, glm::vec3(0.0f, 0.0f, 2.0f), 1e-5f, "offset");
}

TEST(ViewCamera, DollyScalesTheDistanceAndStopsAtTheMinimum)
{
    ViewCamera v{glm::vec3(0.0f, 0.0f, 2.0f), glm::vec3(0.0f), glm::vec3(0, 1, 0), 0.7f};
    dolly(v, 2.0f, 0.01f);
    EXPECT_NEAR(v.position.z, 2.0f * 0.85f * 0.85f, 1e-5f);
    dolly(v, -2.0f, 0.01f);
    EXPECT_NEAR(v.position.z, 2.0f, 1e-5f);
    dolly(v, 1000.0f, 0.01f);
    EXPECT_NEAR(v.position.z, 0.01f, 1e-6f);
}

TEST(ViewCamera, FlyMovesInTheCamerasFrame)
{
    ViewCamera v{glm::vec3(0.0f, 0.0f, 2.0f), glm::vec3(0.0f), glm::vec3(0, 1, 0), 0.7f};
    fly(v, glm::vec3(1.0f, 0.5f, 0.25f)); // right is +X, forward -Z
    expect_near(v.position, glm::vec3(1.0f, 0.5f, 1.75f), 1e-6f, "eye");
    expect_near(v.look_at, glm::vec3(1.0f, 0.5f, -0.25f), 1e-6f, "pivot");
}

TEST(ViewCamera, FrameFitsTheBoundingSphere)
{
    ViewCamera v{glm::vec3(5.0f, 1.0f, 9.0f), glm::vec3(4.0f, 1.0f, 7.0f), glm::vec3(0, 1, 0), 0.8f};
    glm::vec3 forward = view_forward(v);
    Bounds b = unit_box();
    for (float aspect : {2.0f, 0.5f}) {
        frame_bounds(v, b, aspect);
        expect_near(v.look_at, glm::vec3(0.0f), 1e-6f, "centre");
        expect_near(view_forward(v), forward, 1e-5f, "direction kept");
        // The sphere touches the narrower field of view's edges.
        float half = std::min(0.4f, std::atan(std::tan(0.4f) * aspect));
        EXPECT_NEAR(std::sqrt(3.0f) / glm::length(v.position), std::sin(half), 1e-5f) << aspect;
    }
}

TEST(ViewCamera, PrintsTheSceneFormatsCameraObject)
{
    ViewCamera v{glm::vec3(1.5f, -2.0f, 3.25f), glm::vec3(0.0f, 0.5f, 0.0f), glm::vec3(0, 1, 0), glm::radians(39.6f)};
    nlohmann::json j = nlohmann::json::parse(camera_json(v, 0.0f, 1.0f));
    ASSERT_EQ(j.size(), 1u);
    const nlohmann::json& c = j.at("camera");
    EXPECT_EQ(c.size(), 4u);
    EXPECT_EQ(c.at("position"), nlohmann::json({1.5, -2.0, 3.25}));
    EXPECT_EQ(c.at("look_at"), nlohmann::json({0.0, 0.5, 0.0}));
    EXPECT_EQ(c.at("up"), nlohmann::json({0.0, 1.0, 0.0}));
    EXPECT_NEAR(c.at("fov").get<double>(), 39.6, 1e-4);
    nlohmann::json lens = nlohmann::json::parse(camera_json(v, 0.05f, 2.5f)).at("camera");
    EXPECT_NEAR(lens.at("aperture").get<double>(), 0.05, 1e-7);
    EXPECT_NEAR(lens.at("focus_distance").get<double>(), 2.5, 1e-7);
}

TEST(ViewCamera, ThePrintedCameraLoadsAsTheSameCamera)
{
    // The line C prints is itself a scene file of the native format; its loader gives back the camera.
    ViewCamera v{glm::vec3(1.5f, 2.0f, 3.25f), glm::vec3(0.0f, 0.5f, -1.0f), glm::vec3(0, 1, 0), glm::radians(39.6f)};
    std::filesystem::path file = test::scratch_dir() / "camera.json";
    std::ofstream(file) << camera_json(v, 0.05f, 2.5f) << "\n";
    std::ostringstream notes;
    Scene scene = load_scene(file, notes);
    ASSERT_TRUE(scene.camera);
    Camera expected = to_camera(v);
    for (int c = 0; c < 4; ++c)
        expect_near(glm::vec3(scene.camera->camera_to_world[c]), glm::vec3(expected.camera_to_world[c]), 1e-5f, "column");
    EXPECT_NEAR(scene.camera->yfov, v.yfov, 1e-6f);
    EXPECT_NEAR(scene.camera->aperture_radius, 0.05f, 1e-7f);
    EXPECT_NEAR(scene.camera->focus_distance, 2.5f, 1e-6f);
}

TEST(Refinement, FullResolutionWhenStillAndAPassInHalfTheBudgetWhileMoving)
{
    Refinement r(0.030);
    const glm::uvec2 window(512, 512);
    EXPECT_EQ(r.scale(false, window, 1), 1u);
    EXPECT_EQ(r.scale(true, window, 1), Refinement::max_scale / 2) << "unmeasured: cautious";
    // 85 ms for a 512x512 pass (lavapipe on 2 cores): 1/4 is the largest size whose pass fits 15 ms.
    r.record_pass(0.085, 512 * 512);
    EXPECT_EQ(r.scale(true, window, 1), 4u);
    EXPECT_EQ(r.scale(true, window, 4), 8u) << "more samples per frame, smaller preview";
    EXPECT_EQ(r.scale(false, window, 4), 1u);
    Refinement fast(0.030);
    fast.record_pass(0.002, 512 * 512);
    EXPECT_EQ(fast.scale(true, window, 1), 1u) << "a fast device previews at full size";
    Refinement slow(0.030);
    slow.record_pass(100.0, 1);
    EXPECT_EQ(slow.scale(true, window, 1), Refinement::max_scale);
    // Tiles: 64 until measured; then what half the budget holds, in multiples of 16, within [16, max].
    EXPECT_EQ(Refinement(0.030).tile(1, 256), 64u);
    EXPECT_EQ(r.tile(1, 256), 208u) << "sqrt(15 ms / 0.324 us) = 215 pixels a side";
    EXPECT_EQ(fast.tile(1, 256), 256u);
    EXPECT_EQ(slow.tile(1, 256), 16u);
    EXPECT_EQ(Refinement::render_size(glm::uvec2(101, 50), 4), glm::uvec2(26, 13));
    EXPECT_EQ(Refinement::render_size(glm::uvec2(3, 2), 16), glm::uvec2(1, 1));
}

} // namespace
} // namespace rs
