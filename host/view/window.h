// The viewer's window: GLFW initialised for the life of the object, one window without a client API
// (Vulkan presents to it), and the Vulkan surface it needs.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>
#include <glm/glm.hpp>

struct GLFWwindow;

namespace rs {

// No window system to open a window on (no DISPLAY or WAYLAND_DISPLAY, or it cannot be reached).
struct NoDisplayError : std::runtime_error {
    using std::runtime_error::runtime_error;
};
// A window system that is there but cannot give raystack a Vulkan window.
struct WindowError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

class Window {
public:
    // Throws NoDisplayError or WindowError; `width` and `height` are in screen coordinates.
    Window(std::uint32_t width, std::uint32_t height, const std::string& title);
    ~Window();
    Window(const Window&) = delete;
    Window& operator=(const Window&) = delete;

    GLFWwindow* handle() const { return window_; }
    // The instance extensions a surface for this window needs (VK_KHR_surface and the platform's).
    std::vector<std::string> surface_extensions() const;
    // A surface for the window; the caller destroys it (VulkanContext does, when it created it).
    VkSurfaceKHR create_surface(VkInstance instance) const;
    // The size in pixels of the window's drawable area; zero while it is minimised.
    glm::uvec2 framebuffer_size() const;
    bool should_close() const;
    void set_title(const std::string& title);

private:
    GLFWwindow* window_ = nullptr;
};

} // namespace rs
