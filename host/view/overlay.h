// The viewer's overlay: Dear ImGui (Debian's libimgui-dev, its GLFW and Vulkan backends) drawn in a render
// pass onto the swapchain image after the display pass's copy. The pass always runs, with or without
// widgets, because it also moves the image into the layout for presentation.
#pragma once

#include <cstdint>
#include <vector>

#include <vulkan/vulkan.h>

#include "gpu/vulkan_context.h"
#include "view/swapchain.h"

struct GLFWwindow;

namespace rs {

class Overlay {
public:
    // Installs ImGui's GLFW callbacks, which chain to those the window had before.
    Overlay(const VulkanContext& context, GLFWwindow* window, const Swapchain& swapchain);
    ~Overlay();
    Overlay(const Overlay&) = delete;
    Overlay& operator=(const Overlay&) = delete;

    // Framebuffers for the swapchain's current images (after each recreation).
    void attach(const Swapchain& swapchain);

    void begin_frame(); // then ImGui:: calls build the widgets
    void end_frame();   // closes the frame; nothing is drawn until record()

    // Records the render pass over image i, which must be in COLOR_ATTACHMENT_OPTIMAL layout; it leaves the
    // image in PRESENT_SRC_KHR. Draws the widgets of the last frame when `visible`.
    void record(VkCommandBuffer cmd, std::uint32_t image_index, bool visible) const;

    bool wants_mouse() const;
    bool wants_keyboard() const;

private:
    void release_framebuffers();
    void release();

    const VulkanContext& context_;
    VkRenderPass render_pass_ = VK_NULL_HANDLE;
    VkDescriptorPool pool_ = VK_NULL_HANDLE;
    std::vector<VkFramebuffer> framebuffers_;
    VkExtent2D extent_{0, 0};
    bool imgui_context_ = false;
    bool glfw_backend_ = false;
    bool vulkan_backend_ = false;
};

} // namespace rs
