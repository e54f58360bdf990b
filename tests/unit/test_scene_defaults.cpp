// Which default light complete_scene adds, for which integrators.
#include <sstream>

#include <gtest/gtest.h>

#include "scene/scene_defaults.h"
#include "support/test_scenes.h"

namespace rs {
namespace {

Scene emitter_scene(bool enclosure)
{
    Scene s;
    Material lamp;
    lamp.emission = glm::vec3(2.0f);
    s.materials = {lamp};
    if (enclosure) // a box whose faces all emit outwards: the emitters face every way
        test::add_mesh(s, test::box_mesh(glm::vec3(-1.0f), glm::vec3(1.0f), 0));
    else // one quad facing down, at y = 2
        test::add_mesh(s, test::quad_mesh({-0.5f, 2.0f, -0.5f}, {1, 0, 0}, {0, 0, 1}, 0));
    s.camera = test::look_at({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 40.0f);
    return s;
}

TEST(SceneDefaults, PunctualIntegratorsGetAStandInBelowTheEmitter)
{
    Scene s = emitter_scene(false);
    std::ostringstream notes;
    complete_scene(s, notes);
    ASSERT_EQ(s.lights.size(), 1u);
    EXPECT_LT(s.lights[0].position.y, 2.0f) << "moved off the emitter along its normal (down)";
    // On-axis intensity of a Lambertian emitter: L x A = 2 x 1.
    EXPECT_NEAR(s.lights[0].intensity * s.lights[0].color.r, 2.0f, 1e-5f);
}

TEST(SceneDefaults, EmittersFacingEveryWayGetAHeadlight)
{
    Scene s = emitter_scene(true);
    std::ostringstream notes;
    complete_scene(s, notes);
    ASSERT_EQ(s.lights.size(), 1u);
    EXPECT_EQ(s.lights[0].position, glm::vec3(0, 0, 5));
    EXPECT_NE(notes.str().find("at the camera"), std::string::npos) << notes.str();
}

TEST(SceneDefaults, EmitterSamplingIntegratorsNeedNoExtraLight)
{
    Scene s = emitter_scene(false);
    std::ostringstream notes;
    complete_scene(s, notes, LightSources::punctual_and_emitters);
    EXPECT_TRUE(s.lights.empty());
    EXPECT_EQ(notes.str(), "");
    Scene dark = emitter_scene(false);
    dark.materials[0].emission = glm::vec3(0.0f);
    complete_scene(dark, notes, LightSources::punctual_and_emitters);
    EXPECT_EQ(dark.lights.size(), 1u) << "nothing emits: the path tracer needs a light too";
    Scene lit_by_sky = emitter_scene(false);
    lit_by_sky.materials[0].emission = glm::vec3(0.0f);
    lit_by_sky.environment.color = glm::vec3(1.0f);
    complete_scene(lit_by_sky, notes, LightSources::punctual_and_emitters);
    EXPECT_TRUE(lit_by_sky.lights.empty());
}

} // namespace
} // namespace rs
