// Command-line settings of `raystack render` that change the scene as loaded: the environment and the
// camera's thin lens (a glTF file has neither; a native scene file may set them, and the command line
// overrides it).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <glm/glm.hpp>

#include "scene/scene.h"

namespace rs::app {

struct SceneOptions {
    std::optional<std::uint32_t> gltf_scene; // --scene N: which of a glTF file's scenes (load_scene)
    std::string environment_map;
    std::string environment_color; // "r,g,b" or one value for all three
    std::optional<float> environment_rotation_degrees;
    std::optional<float> aperture_radius;
    std::optional<float> focus_distance;
};

void add_scene_options(CLI::App& sub, SceneOptions& o);
// --scene N alone, for commands without the other scene options (view).
void add_gltf_scene_option(CLI::App& sub, std::optional<std::uint32_t>& scene);

// Applies the environment options given to the scene (before complete_scene, which asks whether the
// environment lights it). Throws std::invalid_argument for a malformed colour.
void apply_scene_options(const SceneOptions& o, Scene& scene);
// Applies the lens options to the camera (after complete_scene, which may add the camera).
void apply_camera_options(const SceneOptions& o, Camera& camera);

// "r,g,b" or "v": linear RGB radiance; std::nullopt when malformed or negative.
std::optional<glm::vec3> parse_color(const std::string& text);

} // namespace rs::app
