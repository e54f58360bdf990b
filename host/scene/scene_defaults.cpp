#include "scene/scene_defaults.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <glm/gtc/constants.hpp>

namespace rs {
namespace {

constexpr float default_yfov = glm::radians(45.0f);
constexpr float default_elevation = glm::radians(15.0f);
constexpr float framing_margin = 1.05f;
constexpr float light_offset_fraction = 0.01f;

std::string format(glm::vec3 v)
{
    std::ostringstream s;
    s.precision(6);
    s << "(" << v.x << ", " << v.y << ", " << v.z << ")";
    return s.str();
}

struct Sphere {
    glm::vec3 center{0.0f};
    float radius = 1.0f;
};

Sphere bounding_sphere(const Bounds& bounds)
{
    Sphere s;
    if (bounds.empty())
        return s;
    s.center = bounds.center();
    float r = 0.5f * glm::length(bounds.extent());
    s.radius = r > 0.0f && std::isfinite(r) ? r : 1.0f;
    return s;
}

} // namespace

Camera default_camera(const Bounds& bounds)
{
    Sphere sphere = bounding_sphere(bounds);
    float distance = framing_margin * sphere.radius / std::sin(0.5f * default_yfov);
    glm::vec3 back(0.0f, std::sin(default_elevation), std::cos(default_elevation));
    glm::vec3 eye = sphere.center + distance * back;
    glm::vec3 right = glm::normalize(glm::cross(glm::vec3(0.0f, 1.0f, 0.0f), back));
    glm::vec3 up = glm::cross(back, right);
    Camera camera;
    camera.camera_to_world = glm::mat4(glm::vec4(right, 0.0f), glm::vec4(up, 0.0f), glm::vec4(back, 0.0f), glm::vec4(eye, 1.0f));
    camera.yfov = default_yfov;
    return camera;
}

void complete_scene(Scene& scene, std::ostream& notes, LightSources sources)
{
    const Bounds bounds = scene.world_bounds();
    if (!scene.camera) {
        scene.camera = default_camera(bounds);
        notes << "raystack: the scene has no camera; adding one at " << format(glm::vec3(scene.camera->camera_to_world[3]))
              << " that frames the whole scene\n";
    }
    if (!scene.lights.empty())
        return;

    const TriangleSoup soup = flatten(scene);
    double weight = 0.0;
    glm::dvec3 centroid(0.0), normal(0.0), intensity(0.0);
    std::size_t emitters = 0;
    for (std::size_t t = 0; t < soup.size(); ++t) {
        glm::dvec3 emission(scene.materials[soup.materials[t]].emission);
        if (!(std::max({emission.r, emission.g, emission.b}) > 0.0))
            continue;
        glm::dvec3 a(soup.positions[3 * t]), b(soup.positions[3 * t + 1]), c(soup.positions[3 * t + 2]);
        glm::dvec3 cross = glm::cross(b - a, c - a);
        double area = 0.5 * glm::length(cross);
        if (!(area > 0.0) || !std::isfinite(area))
            continue;
        double w = area * (emission.r + emission.g + emission.b) / 3.0;
        weight += w;
        centroid += w * (a + b + c) / 3.0;
        normal += w * cross / (2.0 * area);
        intensity += emission * area;
        ++emitters;
    }

    bool environment_emits = !scene.environment.map_path.empty() || scene.environment.color != glm::vec3(0.0f);
    if (sources == LightSources::punctual_and_emitters && (emitters > 0 || environment_emits))
        return;
    bool one_way = glm::length(normal) >= 0.5 * weight;

    Light light;
    light.kind = Light::Kind::point;
    std::ostringstream why;
    glm::dvec3 rgb;
    if (weight > 0.0 && one_way) {
        glm::dvec3 position = centroid / weight;
        double diagonal = bounds.empty() ? 0.0 : glm::length(glm::dvec3(bounds.extent()));
        if (glm::length(normal) > 0.0)
            position += double(light_offset_fraction) * diagonal * glm::normalize(normal);
        light.position = glm::vec3(position);
        rgb = intensity;
        why << "standing in for its " << emitters << " emissive triangle" << (emitters > 1 ? "s" : "");
    } else {
        glm::vec3 eye(scene.camera->camera_to_world[3]);
        double d = glm::length(glm::dvec3(eye) - glm::dvec3(bounding_sphere(bounds).center));
        if (!(d > 0.0))
            d = bounding_sphere(bounds).radius;
        light.position = eye;
        rgb = glm::dvec3(d * d);
        why << "at the camera";
    }
    double peak = std::max({rgb.r, rgb.g, rgb.b});
    light.intensity = static_cast<float>(peak);
    light.color = glm::vec3(rgb / peak);
    scene.lights.push_back(light);
    notes << "raystack: the scene has no punctual light; adding a default point light at " << format(light.position) << " "
          << why.str() << ", intensity " << format(glm::vec3(rgb)) << " W/sr\n";
}

} // namespace rs
