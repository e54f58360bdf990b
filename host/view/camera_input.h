// Mouse and keyboard to camera motion. GLFW's callbacks feed the events in the order they happened
// (a press, motion and release inside one frame still make a drag); once a frame the viewer applies what
// came in:
//   left drag: orbit about look_at      middle drag or shift + left drag: pan      wheel: dolly
//   right drag: look around (fly)       W/S, A/D, Q/E: fly forward/back, left/right, down/up (shift: 5x)
#pragma once

#include <glm/glm.hpp>

#include "view/view_camera.h"

struct GLFWwindow;

namespace rs {

class CameraInput {
public:
    // `captured`: the overlay has the mouse (the press starts no drag).
    void on_button(int glfw_button, bool pressed, bool captured);
    void on_cursor(glm::dvec2 position, bool shift);
    void on_scroll(double steps, bool captured);
    // Forgets pending motion (after the camera jumps: frame, home).
    void clear();

    // Applies the motion since the last call and the fly keys held now (`dt` seconds of flight, when the
    // overlay leaves the keyboard free). `scene_size` (metres, the scene's diagonal) sets speeds and the
    // closest dolly. Returns whether the camera changed.
    bool apply(GLFWwindow* window, ViewCamera& camera, float dt, float window_height, float scene_size, bool keyboard_free);

    bool dragging() const { return left_ || middle_ || right_; }

    static constexpr float radians_per_pixel = 0.005f;

private:
    bool left_ = false, middle_ = false, right_ = false;
    bool have_cursor_ = false;
    glm::dvec2 cursor_{0.0};
    glm::vec2 orbit_{0.0f}, pan_{0.0f}, look_{0.0f};
    float wheel_ = 0.0f;
};

} // namespace rs
