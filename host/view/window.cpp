#include "view/window.h"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <algorithm>

namespace rs {

namespace {

// GLFW reports errors through a callback; the last one becomes the message of the exception thrown.
thread_local std::string last_glfw_error;

void on_glfw_error(int, const char* description) { last_glfw_error = description ? description : "unknown GLFW error"; }

} // namespace

Window::Window(std::uint32_t width, std::uint32_t height, const std::string& title)
{
    glfwSetErrorCallback(on_glfw_error);
    last_glfw_error.clear();
    if (!glfwInit())
        throw NoDisplayError("no display to open a window on (" + last_glfw_error +
                             "); `raystack render` renders without one");
    if (!glfwVulkanSupported()) {
        glfwTerminate();
        throw WindowError("GLFW finds no Vulkan loader that can present to this display (" + last_glfw_error + ")");
    }
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
    window_ = glfwCreateWindow(int(width), int(height), title.c_str(), nullptr, nullptr);
    if (!window_) {
        std::string why = last_glfw_error;
        glfwTerminate();
        throw WindowError("cannot open a " + std::to_string(width) + "x" + std::to_string(height) + " window (" + why + ")");
    }
}

Window::~Window()
{
    if (window_)
        glfwDestroyWindow(window_);
    glfwTerminate();
}

std::vector<std::string> Window::surface_extensions() const
{
    std::uint32_t n = 0;
    const char** names = glfwGetRequiredInstanceExtensions(&n);
    if (!names)
        throw WindowError("the window system offers no Vulkan surface (" + last_glfw_error + ")");
    return std::vector<std::string>(names, names + n);
}

VkSurfaceKHR Window::create_surface(VkInstance instance) const
{
    VkSurfaceKHR surface = VK_NULL_HANDLE;
    VkResult r = glfwCreateWindowSurface(instance, window_, nullptr, &surface);
    return r == VK_SUCCESS ? surface : VK_NULL_HANDLE;
}

glm::uvec2 Window::framebuffer_size() const
{
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    return glm::uvec2(std::uint32_t(std::max(w, 0)), std::uint32_t(std::max(h, 0)));
}

bool Window::should_close() const { return glfwWindowShouldClose(window_); }

void Window::set_title(const std::string& title) { glfwSetWindowTitle(window_, title.c_str()); }

} // namespace rs
