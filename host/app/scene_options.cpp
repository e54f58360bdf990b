#include "app/scene_options.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace rs::app {

std::optional<glm::vec3> parse_color(const std::string& text)
{
    std::vector<float> values;
    std::stringstream in(text);
    std::string part;
    while (std::getline(in, part, ',')) {
        try {
            std::size_t used = 0;
            float v = std::stof(part, &used);
            if (used != part.size() || !std::isfinite(v) || v < 0.0f)
                return std::nullopt;
            values.push_back(v);
        } catch (const std::exception&) {
            return std::nullopt;
        }
    }
    if (values.size() == 1)
        return glm::vec3(values[0]);
    if (values.size() == 3)
        return glm::vec3(values[0], values[1], values[2]);
    return std::nullopt;
}

void add_gltf_scene_option(CLI::App& sub, std::optional<std::uint32_t>& scene)
{
    sub.add_option("--scene", scene, "Index of the glTF scene to load (default: the file's `scene`, else 0)");
}

void add_scene_options(CLI::App& sub, SceneOptions& o)
{
    add_gltf_scene_option(sub, o.gltf_scene);
    sub.add_option("--environment", o.environment_map,
                   "Equirectangular environment map (.hdr or .exr, linear radiance) lighting the scene (path)")
        ->check(CLI::ExistingFile);
    sub.add_option("--environment-color", o.environment_color,
                   "Constant environment radiance R,G,B (or one value), W/(sr m^2); with --environment it scales the map")
        ->check([](const std::string& text) {
            return parse_color(text) ? std::string() : "expected R,G,B or one value, each >= 0, got '" + text + "'";
        });
    sub.add_option("--environment-rotation", o.environment_rotation_degrees,
                   "Rotation of the environment about +Y, degrees (counter-clockwise seen from above)")
        ->check(CLI::Range(-360.0f, 360.0f));
    sub.add_option("--aperture", o.aperture_radius, "Thin-lens aperture radius, metres (0: pinhole)")
        ->check(CLI::Range(0.0f, 1e6f));
    sub.add_option("--focus-distance", o.focus_distance, "Distance of the plane in focus along the view direction, metres")
        ->check(CLI::PositiveNumber);
}

void apply_scene_options(const SceneOptions& o, Scene& scene)
{
    if (!o.environment_map.empty()) {
        scene.environment.map_path = o.environment_map;
        // A map alone shows as it is: the constant colour multiplies it.
        if (o.environment_color.empty())
            scene.environment.color = glm::vec3(1.0f);
    }
    if (!o.environment_color.empty()) {
        std::optional<glm::vec3> c = parse_color(o.environment_color);
        if (!c)
            throw std::invalid_argument("--environment-color: malformed colour '" + o.environment_color + "'");
        scene.environment.color = *c;
    }
    if (o.environment_rotation_degrees)
        scene.environment.rotation_y = glm::radians(*o.environment_rotation_degrees);
}

void apply_camera_options(const SceneOptions& o, Camera& camera)
{
    if (o.aperture_radius)
        camera.aperture_radius = *o.aperture_radius;
    if (o.focus_distance)
        camera.focus_distance = *o.focus_distance;
}

} // namespace rs::app
