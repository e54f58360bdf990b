// The window's swapchain: 8-bit UNORM images the display pass copies into and the overlay draws onto, one
// "rendering done" semaphore per image, and recreation for a new window size or present mode.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <vulkan/vulkan.h>

#include "gpu/vulkan_context.h"

namespace rs {

class Swapchain {
public:
    // The context must own a surface (ContextOptions::create_surface). `size` is the window's framebuffer
    // size, used where the surface leaves the extent to the application.
    Swapchain(const VulkanContext& context, VkExtent2D size, bool vsync);
    ~Swapchain();
    Swapchain(const Swapchain&) = delete;
    Swapchain& operator=(const Swapchain&) = delete;

    // Waits for the device to be idle, then replaces the images (the old swapchain is handed to the new
    // one). Returns false, and keeps no images, when the surface has zero size (a minimised window).
    bool recreate(VkExtent2D size, bool vsync);
    bool valid() const { return swapchain_ != VK_NULL_HANDLE; }

    VkFormat format() const { return format_; }
    bool bgra() const { return format_ == VK_FORMAT_B8G8R8A8_UNORM; } // memory order of the pixels
    VkExtent2D extent() const { return extent_; }
    bool vsync() const { return vsync_; }
    std::uint32_t image_count() const { return std::uint32_t(images_.size()); }
    VkImage image(std::uint32_t i) const { return images_[i]; }
    VkImageView view(std::uint32_t i) const { return views_[i]; }
    // Signalled by the submission that renders image i, waited on by its presentation. One per image, as
    // an image is acquired again only after its previous presentation has finished with the semaphore.
    VkSemaphore rendered(std::uint32_t i) const { return rendered_[i]; }

    // The next image, with `acquired` signalled when it may be written; none when the swapchain is out of
    // date (recreate it). `suboptimal` is set when the image is usable but the swapchain should be recreated.
    std::optional<std::uint32_t> acquire(VkSemaphore acquired, bool& suboptimal);
    // Presents image i after rendered(i); false when the swapchain is out of date or suboptimal.
    bool present(std::uint32_t i);

private:
    void create(VkExtent2D size, bool vsync);
    void release_images();

    const VulkanContext& context_;
    VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
    VkFormat format_ = VK_FORMAT_UNDEFINED;
    VkColorSpaceKHR color_space_ = VK_COLOR_SPACE_SRGB_NONLINEAR_KHR;
    VkExtent2D extent_{0, 0};
    bool vsync_ = true;
    std::vector<VkImage> images_;
    std::vector<VkImageView> views_;
    std::vector<VkSemaphore> rendered_;
};

} // namespace rs
