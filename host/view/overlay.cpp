#include "view/overlay.h"

#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_vulkan.h>

#include "gpu/vk_check.h"

namespace rs {

namespace {

void check_imgui_vk(VkResult r)
{
    if (r != VK_SUCCESS)
        throw GpuError(std::string("Dear ImGui's Vulkan backend: ") + vk_result_name(r));
}

} // namespace

Overlay::Overlay(const VulkanContext& context, GLFWwindow* window, const Swapchain& swapchain) : context_(context)
{
    try {
        VkAttachmentDescription color{};
        color.format = swapchain.format();
        color.samples = VK_SAMPLE_COUNT_1_BIT;
        color.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD; // the display pass's image is under the widgets
        color.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
        color.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
        color.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
        color.initialLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
        color.finalLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
        VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
        VkSubpassDescription subpass{};
        subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
        subpass.colorAttachmentCount = 1;
        subpass.pColorAttachments = &ref;
        // The copy into the image and its move to COLOR_ATTACHMENT_OPTIMAL happen before the pass, in a
        // barrier whose second scope is this stage; the pass's load and draws wait on it.
        VkSubpassDependency into{};
        into.srcSubpass = VK_SUBPASS_EXTERNAL;
        into.dstSubpass = 0;
        into.srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
        into.dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
        into.srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
        into.dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
        VkRenderPassCreateInfo pass{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
        pass.attachmentCount = 1;
        pass.pAttachments = &color;
        pass.subpassCount = 1;
        pass.pSubpasses = &subpass;
        pass.dependencyCount = 1;
        pass.pDependencies = &into;
        vk_check(vkCreateRenderPass(context.device(), &pass, nullptr, &render_pass_), "vkCreateRenderPass");

        // The backend allocates one combined image sampler, for its font atlas.
        VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1};
        VkDescriptorPoolCreateInfo pool{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
        pool.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
        pool.maxSets = 1;
        pool.poolSizeCount = 1;
        pool.pPoolSizes = &size;
        vk_check(vkCreateDescriptorPool(context.device(), &pool, nullptr, &pool_), "vkCreateDescriptorPool");

        IMGUI_CHECKVERSION();
        ImGui::CreateContext();
        imgui_context_ = true;
        ImGuiIO& io = ImGui::GetIO();
        io.IniFilename = nullptr; // no imgui.ini left in the working directory
        ImGui::StyleColorsDark();
        if (!ImGui_ImplGlfw_InitForVulkan(window, true))
            throw GpuError("Dear ImGui's GLFW backend failed to start");
        glfw_backend_ = true;

        ImGui_ImplVulkan_InitInfo info{};
        info.Instance = context.instance();
        info.PhysicalDevice = context.physical_device();
        info.Device = context.device();
        info.QueueFamily = context.queue_family();
        info.Queue = context.queue();
        info.DescriptorPool = pool_;
        info.Subpass = 0;
        // ImageCount is the number of vertex-buffer sets the backend cycles through; the viewer has one frame
        // in flight, so the minimum does whatever the swapchain's image count.
        info.MinImageCount = 2;
        info.ImageCount = 2;
        info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
        info.CheckVkResultFn = check_imgui_vk;
        if (!ImGui_ImplVulkan_Init(&info, render_pass_))
            throw GpuError("Dear ImGui's Vulkan backend failed to start");
        vulkan_backend_ = true;
        context.submit_and_wait([](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
        ImGui_ImplVulkan_DestroyFontUploadObjects();
        attach(swapchain);
    } catch (...) {
        release();
        throw;
    }
}

Overlay::~Overlay() { release(); }

void Overlay::release()
{
    if (context_.device())
        vkDeviceWaitIdle(context_.device());
    release_framebuffers();
    if (vulkan_backend_)
        ImGui_ImplVulkan_Shutdown();
    if (glfw_backend_)
        ImGui_ImplGlfw_Shutdown();
    if (imgui_context_)
        ImGui::DestroyContext();
    vulkan_backend_ = glfw_backend_ = imgui_context_ = false;
    if (pool_)
        vkDestroyDescriptorPool(context_.device(), pool_, nullptr);
    if (render_pass_)
        vkDestroyRenderPass(context_.device(), render_pass_, nullptr);
    pool_ = VK_NULL_HANDLE;
    render_pass_ = VK_NULL_HANDLE;
}

void Overlay::release_framebuffers()
{
    for (VkFramebuffer f : framebuffers_)
        vkDestroyFramebuffer(context_.device(), f, nullptr);
    framebuffers_.clear();
}

void Overlay::attach(const Swapchain& swapchain)
{
    release_framebuffers();
    extent_ = swapchain.extent();
    for (std::uint32_t i = 0; i < swapchain.image_count(); ++i) {
        VkImageView view = swapchain.view(i);
        VkFramebufferCreateInfo info{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
        info.renderPass = render_pass_;
        info.attachmentCount = 1;
        info.pAttachments = &view;
        info.width = extent_.width;
        info.height = extent_.height;
        info.layers = 1;
        VkFramebuffer f = VK_NULL_HANDLE;
        vk_check(vkCreateFramebuffer(context_.device(), &info, nullptr, &f), "vkCreateFramebuffer");
        framebuffers_.push_back(f);
    }
}

void Overlay::begin_frame()
{
    ImGui_ImplVulkan_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
}

void Overlay::end_frame() { ImGui::Render(); }

void Overlay::record(VkCommandBuffer cmd, std::uint32_t image_index, bool visible) const
{
    VkRenderPassBeginInfo begin{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    begin.renderPass = render_pass_;
    begin.framebuffer = framebuffers_.at(image_index);
    begin.renderArea.extent = extent_;
    vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
    ImDrawData* draw = ImGui::GetDrawData();
    if (visible && draw)
        ImGui_ImplVulkan_RenderDrawData(draw, cmd);
    vkCmdEndRenderPass(cmd);
}

bool Overlay::wants_mouse() const { return ImGui::GetIO().WantCaptureMouse; }
bool Overlay::wants_keyboard() const { return ImGui::GetIO().WantCaptureKeyboard; }

} // namespace rs
