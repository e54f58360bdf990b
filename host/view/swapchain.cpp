#include "view/swapchain.h"

#include <algorithm>

#include "gpu/vk_check.h"

namespace rs {

namespace {

// UNORM, not SRGB: the display pass writes sRGB-encoded bytes itself (a copy does no encoding), and Dear
// ImGui's colours are meant for a UNORM target.
std::pair<VkFormat, VkColorSpaceKHR> choose_format(VkPhysicalDevice pd, VkSurfaceKHR surface)
{
    std::uint32_t n = 0;
    vk_check(vkGetPhysicalDeviceSurfaceFormatsKHR(pd, surface, &n, nullptr), "vkGetPhysicalDeviceSurfaceFormatsKHR");
    std::vector<VkSurfaceFormatKHR> formats(n);
    vk_check(vkGetPhysicalDeviceSurfaceFormatsKHR(pd, surface, &n, formats.data()), "vkGetPhysicalDeviceSurfaceFormatsKHR");
    for (VkFormat wanted : {VK_FORMAT_B8G8R8A8_UNORM, VK_FORMAT_R8G8B8A8_UNORM})
        for (const VkSurfaceFormatKHR& f : formats)
            if (f.format == wanted && f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR)
                return {f.format, f.colorSpace};
    throw GpuError("the window's surface offers neither B8G8R8A8_UNORM nor R8G8B8A8_UNORM in the sRGB colour space");
}

VkPresentModeKHR choose_present_mode(VkPhysicalDevice pd, VkSurfaceKHR surface, bool vsync)
{
    if (vsync)
        return VK_PRESENT_MODE_FIFO_KHR; // the one mode every surface supports
    std::uint32_t n = 0;
    vk_check(vkGetPhysicalDeviceSurfacePresentModesKHR(pd, surface, &n, nullptr), "vkGetPhysicalDeviceSurfacePresentModesKHR");
    std::vector<VkPresentModeKHR> modes(n);
    vk_check(vkGetPhysicalDeviceSurfacePresentModesKHR(pd, surface, &n, modes.data()),
             "vkGetPhysicalDeviceSurfacePresentModesKHR");
    for (VkPresentModeKHR wanted : {VK_PRESENT_MODE_MAILBOX_KHR, VK_PRESENT_MODE_IMMEDIATE_KHR})
        if (std::find(modes.begin(), modes.end(), wanted) != modes.end())
            return wanted;
    return VK_PRESENT_MODE_FIFO_KHR;
}

} // namespace

Swapchain::Swapchain(const VulkanContext& context, VkExtent2D size, bool vsync) : context_(context)
{
    if (context.surface() == VK_NULL_HANDLE)
        throw GpuError("Swapchain needs a context created with a window surface");
    auto [format, space] = choose_format(context.physical_device(), context.surface());
    format_ = format;
    color_space_ = space;
    create(size, vsync);
}

Swapchain::~Swapchain()
{
    vkDeviceWaitIdle(context_.device());
    release_images();
    if (swapchain_)
        vkDestroySwapchainKHR(context_.device(), swapchain_, nullptr);
}

void Swapchain::release_images()
{
    for (VkImageView v : views_)
        vkDestroyImageView(context_.device(), v, nullptr);
    for (VkSemaphore s : rendered_)
        vkDestroySemaphore(context_.device(), s, nullptr);
    views_.clear();
    rendered_.clear();
    images_.clear();
}

bool Swapchain::recreate(VkExtent2D size, bool vsync)
{
    vk_check(vkDeviceWaitIdle(context_.device()), "vkDeviceWaitIdle");
    release_images();
    create(size, vsync);
    return valid();
}

void Swapchain::create(VkExtent2D size, bool vsync)
{
    VkDevice device = context_.device();
    VkSurfaceCapabilitiesKHR caps;
    vk_check(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(context_.physical_device(), context_.surface(), &caps),
             "vkGetPhysicalDeviceSurfaceCapabilitiesKHR");
    // The surface's current extent where it has one (X11, Win32); else the framebuffer size, in its limits.
    VkExtent2D extent = caps.currentExtent;
    if (extent.width == 0xFFFFFFFFu) {
        extent.width = std::clamp(size.width, caps.minImageExtent.width, caps.maxImageExtent.width);
        extent.height = std::clamp(size.height, caps.minImageExtent.height, caps.maxImageExtent.height);
    }
    VkSwapchainKHR old = swapchain_;
    swapchain_ = VK_NULL_HANDLE;
    vsync_ = vsync;
    if (extent.width == 0 || extent.height == 0) { // minimised: no swapchain until the window has a size again
        if (old)
            vkDestroySwapchainKHR(device, old, nullptr);
        extent_ = {0, 0};
        return;
    }
    const VkImageUsageFlags usage = VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
    if ((caps.supportedUsageFlags & usage) != usage)
        throw GpuError("the window's surface does not take transfers and colour attachments into its images");

    VkSwapchainCreateInfoKHR info{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    info.surface = context_.surface();
    // One more than the minimum, so that acquiring rarely waits for the presentation engine.
    info.minImageCount = caps.maxImageCount ? std::min(caps.minImageCount + 1, caps.maxImageCount) : caps.minImageCount + 1;
    info.imageFormat = format_;
    info.imageColorSpace = color_space_;
    info.imageExtent = extent;
    info.imageArrayLayers = 1;
    info.imageUsage = usage;
    info.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    info.preTransform = caps.currentTransform;
    info.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    for (VkCompositeAlphaFlagBitsKHR a : {VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR, VK_COMPOSITE_ALPHA_INHERIT_BIT_KHR,
                                          VK_COMPOSITE_ALPHA_PRE_MULTIPLIED_BIT_KHR, VK_COMPOSITE_ALPHA_POST_MULTIPLIED_BIT_KHR})
        if (caps.supportedCompositeAlpha & a) {
            info.compositeAlpha = a;
            break;
        }
    info.presentMode = choose_present_mode(context_.physical_device(), context_.surface(), vsync);
    info.clipped = VK_TRUE;
    info.oldSwapchain = old;
    VkResult r = vkCreateSwapchainKHR(device, &info, nullptr, &swapchain_);
    if (old)
        vkDestroySwapchainKHR(device, old, nullptr);
    vk_check(r, "vkCreateSwapchainKHR");
    extent_ = extent;

    std::uint32_t n = 0;
    vk_check(vkGetSwapchainImagesKHR(device, swapchain_, &n, nullptr), "vkGetSwapchainImagesKHR");
    images_.resize(n);
    vk_check(vkGetSwapchainImagesKHR(device, swapchain_, &n, images_.data()), "vkGetSwapchainImagesKHR");
    for (VkImage image : images_) {
        VkImageViewCreateInfo view{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        view.image = image;
        view.viewType = VK_IMAGE_VIEW_TYPE_2D;
        view.format = format_;
        view.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        VkImageView v = VK_NULL_HANDLE;
        vk_check(vkCreateImageView(device, &view, nullptr, &v), "vkCreateImageView");
        views_.push_back(v);
        VkSemaphoreCreateInfo semaphore{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
        VkSemaphore s = VK_NULL_HANDLE;
        vk_check(vkCreateSemaphore(device, &semaphore, nullptr, &s), "vkCreateSemaphore");
        rendered_.push_back(s);
    }
}

std::optional<std::uint32_t> Swapchain::acquire(VkSemaphore acquired, bool& suboptimal)
{
    std::uint32_t index = 0;
    VkResult r = vkAcquireNextImageKHR(context_.device(), swapchain_, UINT64_MAX, acquired, VK_NULL_HANDLE, &index);
    suboptimal = r == VK_SUBOPTIMAL_KHR;
    if (r == VK_ERROR_OUT_OF_DATE_KHR)
        return std::nullopt;
    if (r != VK_SUBOPTIMAL_KHR)
        vk_check(r, "vkAcquireNextImageKHR");
    return index;
}

bool Swapchain::present(std::uint32_t i)
{
    VkPresentInfoKHR info{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
    info.waitSemaphoreCount = 1;
    info.pWaitSemaphores = &rendered_[i];
    info.swapchainCount = 1;
    info.pSwapchains = &swapchain_;
    info.pImageIndices = &i;
    VkResult r = vkQueuePresentKHR(context_.queue(), &info);
    if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR)
        return false;
    vk_check(r, "vkQueuePresentKHR");
    return true;
}

} // namespace rs
