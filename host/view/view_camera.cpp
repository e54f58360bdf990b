#include "view/view_camera.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace rs {

namespace {

constexpr glm::vec3 world_up{0.0f, 1.0f, 0.0f};
constexpr float pole_margin = 0.0174533f; // 1 degree, radians

// `direction` turned by yaw about +Y and pitch about its right axis, the pitch clamped off the poles.
glm::vec3 turn(glm::vec3 direction, float yaw, float pitch)
{
    glm::vec3 d = glm::normalize(direction);
    float polar = std::acos(std::clamp(glm::dot(d, world_up), -1.0f, 1.0f)); // angle from +Y
    // Looking up raises the direction: the polar angle shrinks.
    float new_polar = std::clamp(polar - pitch, pole_margin, float(M_PI) - pole_margin);
    float azimuth = std::atan2(d.x, d.z) + yaw;
    return glm::vec3(std::sin(new_polar) * std::sin(azimuth), std::cos(new_polar), std::sin(new_polar) * std::cos(azimuth));
}

} // namespace

glm::vec3 view_forward(const ViewCamera& view) { return glm::normalize(view.look_at - view.position); }

glm::vec3 view_right(const ViewCamera& view)
{
    glm::vec3 r = glm::cross(view_forward(view), view.up);
    float len = glm::length(r);
    // Looking along up: any right axis perpendicular to the view will do.
    return len > 1e-6f ? r / len : glm::normalize(glm::cross(view_forward(view), glm::vec3(1.0f, 0.0f, 0.0f)));
}

ViewCamera view_camera_from(const Camera& camera, const Bounds& scene_bounds)
{
    const glm::mat4& m = camera.camera_to_world;
    ViewCamera v;
    v.position = glm::vec3(m[3]);
    glm::vec3 forward = -glm::normalize(glm::vec3(m[2]));
    v.up = glm::normalize(glm::vec3(m[1]));
    v.yfov = camera.yfov;
    float depth = 0.0f;
    float diagonal = 1.0f;
    if (!scene_bounds.empty()) {
        depth = glm::dot(scene_bounds.center() - v.position, forward);
        diagonal = std::max(glm::length(scene_bounds.extent()), 1e-3f);
    }
    v.look_at = v.position + forward * (depth > 1e-3f * diagonal ? depth : 0.5f * diagonal);
    return v;
}

Camera to_camera(const ViewCamera& view)
{
    glm::vec3 forward = view_forward(view);
    glm::vec3 right = view_right(view);
    glm::vec3 up = glm::cross(right, forward);
    Camera c;
    c.camera_to_world = glm::mat4(glm::vec4(right, 0.0f), glm::vec4(up, 0.0f), glm::vec4(-forward, 0.0f),
                                  glm::vec4(view.position, 1.0f));
    c.yfov = view.yfov;
    return c;
}

void orbit(ViewCamera& view, float yaw, float pitch)
{
    glm::vec3 offset = view.position - view.look_at;
    float distance = glm::length(offset);
    // The eye moves opposite to the view direction: orbiting turns the view direction, then steps back.
    glm::vec3 forward = turn(-offset, -yaw, -pitch);
    view.position = view.look_at - forward * distance;
    view.up = world_up;
}

void look_around(ViewCamera& view, float yaw, float pitch)
{
    glm::vec3 offset = view.look_at - view.position;
    float distance = glm::length(offset);
    view.look_at = view.position + turn(offset, yaw, pitch) * distance;
    view.up = world_up;
}

void pan(ViewCamera& view, glm::vec2 pixels, float window_height)
{
    float distance = glm::length(view.look_at - view.position);
    // At look_at's depth the window is 2 d tan(yfov/2) metres high.
    float metres_per_pixel = 2.0f * distance * std::tan(0.5f * view.yfov) / std::max(window_height, 1.0f);
    glm::vec3 right = view_right(view);
    glm::vec3 up = glm::cross(right, view_forward(view));
    glm::vec3 move = (-pixels.x * right + pixels.y * up) * metres_per_pixel;
    view.position += move;
    view.look_at += move;
}

void dolly(ViewCamera& view, float steps, float min_distance)
{
    glm::vec3 forward = view_forward(view);
    float distance = glm::length(view.look_at - view.position);
    distance = std::max(distance * std::pow(0.85f, steps), min_distance);
    view.position = view.look_at - forward * distance;
}

void fly(ViewCamera& view, glm::vec3 metres)
{
    glm::vec3 forward = view_forward(view);
    glm::vec3 move = metres.x * view_right(view) + metres.y * world_up + metres.z * forward;
    view.position += move;
    view.look_at += move;
}

void frame_bounds(ViewCamera& view, const Bounds& bounds, float aspect)
{
    if (bounds.empty())
        return;
    glm::vec3 forward = view_forward(view);
    float radius = std::max(0.5f * glm::length(bounds.extent()), 1e-3f);
    float half_v = 0.5f * view.yfov;
    float half_h = std::atan(std::tan(half_v) * aspect);
    float distance = radius / std::sin(std::min(half_v, half_h));
    view.look_at = bounds.center();
    view.position = view.look_at - forward * distance;
}

std::string camera_json(const ViewCamera& view, float aperture_radius, float focus_distance)
{
    auto vec = [](glm::vec3 v) {
        char text[96];
        std::snprintf(text, sizeof(text), "[%.6g, %.6g, %.6g]", double(v.x), double(v.y), double(v.z));
        return std::string(text);
    };
    char fov[32];
    std::snprintf(fov, sizeof(fov), "%.6g", double(glm::degrees(view.yfov)));
    std::string s = "{\"camera\": {\"position\": " + vec(view.position) + ", \"look_at\": " + vec(view.look_at) +
                    ", \"up\": " + vec(view.up) + ", \"fov\": " + fov;
    if (aperture_radius > 0.0f) {
        char lens[96];
        std::snprintf(lens, sizeof(lens), ", \"aperture\": %.6g, \"focus_distance\": %.6g", double(aperture_radius),
                      double(focus_distance));
        s += lens;
    }
    return s + "}}";
}

} // namespace rs
