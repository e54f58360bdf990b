#include "view/camera_input.h"

#include <GLFW/glfw3.h>

namespace rs {

void CameraInput::on_button(int glfw_button, bool pressed, bool captured)
{
    bool* state = glfw_button == GLFW_MOUSE_BUTTON_LEFT     ? &left_
                  : glfw_button == GLFW_MOUSE_BUTTON_MIDDLE ? &middle_
                  : glfw_button == GLFW_MOUSE_BUTTON_RIGHT  ? &right_
                                                            : nullptr;
    if (!state)
        return;
    if (!pressed)
        *state = false;
    else if (!captured)
        *state = true;
}

void CameraInput::on_cursor(glm::dvec2 position, bool shift)
{
    glm::vec2 delta = have_cursor_ ? glm::vec2(position - cursor_) : glm::vec2(0.0f);
    cursor_ = position;
    have_cursor_ = true;
    if (middle_ || (left_ && shift))
        pan_ += delta;
    else if (left_)
        orbit_ += delta;
    else if (right_)
        look_ += delta;
}

void CameraInput::on_scroll(double steps, bool captured)
{
    if (!captured)
        wheel_ += float(steps);
}

void CameraInput::clear()
{
    orbit_ = pan_ = look_ = glm::vec2(0.0f);
    wheel_ = 0.0f;
}

bool CameraInput::apply(GLFWwindow* window, ViewCamera& camera, float dt, float window_height, float scene_size,
                        bool keyboard_free)
{
    bool changed = false;
    // Dragging right turns the scene to the right under the cursor; dragging down tilts its top towards
    // the viewer (the eye rises).
    if (orbit_ != glm::vec2(0.0f)) {
        orbit(camera, -orbit_.x * radians_per_pixel, -orbit_.y * radians_per_pixel);
        changed = true;
    }
    if (pan_ != glm::vec2(0.0f)) {
        pan(camera, pan_, window_height);
        changed = true;
    }
    if (look_ != glm::vec2(0.0f)) {
        look_around(camera, -look_.x * radians_per_pixel, -look_.y * radians_per_pixel);
        changed = true;
    }
    if (wheel_ != 0.0f) {
        dolly(camera, wheel_, 1e-4f * scene_size);
        changed = true;
    }
    clear();
    if (keyboard_free && dt > 0.0f) {
        auto held = [&](int key) { return glfwGetKey(window, key) == GLFW_PRESS ? 1.0f : 0.0f; };
        glm::vec3 direction(held(GLFW_KEY_D) - held(GLFW_KEY_A), held(GLFW_KEY_E) - held(GLFW_KEY_Q),
                            held(GLFW_KEY_W) - held(GLFW_KEY_S));
        if (direction != glm::vec3(0.0f)) {
            bool fast = held(GLFW_KEY_LEFT_SHIFT) + held(GLFW_KEY_RIGHT_SHIFT) > 0.0f;
            // Half the scene's diagonal per second, so that any scene is crossed in a few seconds.
            float speed = 0.5f * scene_size * (fast ? 5.0f : 1.0f);
            fly(camera, direction * speed * dt);
            changed = true;
        }
    }
    return changed;
}

} // namespace rs
