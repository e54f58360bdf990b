// The camera the viewer moves: a pinhole at `position` looking at `look_at`, with `up` fixing the roll,
// in world space (glTF's: right-handed, +Y up, metres). Orbit and pan keep `look_at` as their pivot; fly
// moves both points together. The conversions keep the scene model's convention: a camera looks down its
// local -Z with +Y up (host/scene/scene.h).
#pragma once

#include <string>

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace rs {

struct ViewCamera {
    glm::vec3 position{0.0f, 0.0f, 1.0f};
    glm::vec3 look_at{0.0f};
    glm::vec3 up{0.0f, 1.0f, 0.0f};
    float yfov = 0.6911f; // full vertical field of view, radians
};

// The file's camera as a ViewCamera: look_at on its view axis, at the scene's centre's depth (or, when the
// centre is behind it, half the scene's diagonal ahead).
ViewCamera view_camera_from(const Camera& camera, const Bounds& scene_bounds);
// The scene-model camera of a ViewCamera (pinhole; the caller sets the lens).
Camera to_camera(const ViewCamera& view);

glm::vec3 view_forward(const ViewCamera& view); // unit, from position to look_at
glm::vec3 view_right(const ViewCamera& view);   // unit

// Orbit about look_at: yaw about the world's +Y, then pitch about the camera's right axis, radians; the
// pitch stops 1 degree short of the poles. Afterwards up is +Y.
void orbit(ViewCamera& view, float yaw, float pitch);
// Turn the view direction about the eye (fly mode's mouse look); same conventions as orbit.
void look_around(ViewCamera& view, float yaw, float pitch);
// Pan: moves both points so that the point at look_at's depth under the cursor follows it; `pixels` is
// the cursor's motion (x right, y down) in a window `window_height` pixels high.
void pan(ViewCamera& view, glm::vec2 pixels, float window_height);
// Dolly: the distance to look_at scales by 0.85 per wheel step (positive: closer), never below `min_distance`.
void dolly(ViewCamera& view, float steps, float min_distance);
// Fly: moves both points by `metres` in the camera's frame (x right, y world up, z forward).
void fly(ViewCamera& view, glm::vec3 metres);
// Frames the scene: looks at its bounding sphere's centre from along the current view direction, at the
// distance where the sphere fits the narrower of the two fields of view.
void frame_bounds(ViewCamera& view, const Bounds& bounds, float aspect);

// The camera as the native scene format's JSON object (docs/scene-format.md), one line that is itself a
// valid scene file: {"camera": {"position": [x, y, z], "look_at": [x, y, z], "up": [x, y, z], "fov": f}}
// (fov: the full vertical field of view, degrees), plus "aperture" (thin-lens radius) and
// "focus_distance" (metres) when the lens is a thin lens.
std::string camera_json(const ViewCamera& view, float aperture_radius, float focus_distance);

} // namespace rs
