#include "view/viewer.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <sstream>

#include <GLFW/glfw3.h>

#include "gpu/image_barrier.h"
#include "gpu/vk_check.h"
#include "gpu/vulkan_context.h"
#include "image/image_io.h"
#include "packed/packed_scene.h"
#include "packed/tracing_options.h"
#include "render/integrators.h"
#include "render/render_defaults.h"
#include "render/renderer.h"
#include "scene/scene_defaults.h"
#include "scene/scene_error.h"
#include "scene/scene_loader.h"
#include "view/camera_input.h"
#include "view/control_panel.h"
#include "view/display_pass.h"
#include "view/overlay.h"
#include "view/refinement.h"
#include "view/screenshot.h"
#include "view/swapchain.h"
#include "view/view_camera.h"
#include "view/window.h"

namespace rs {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_between(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// After the last camera change the render stays at the preview resolution this long, so that a drag
// that pauses for a frame or two does not start a full-resolution pass it would throw away at once.
constexpr double settle_seconds = 0.15;

// The objects of the one frame in flight: its command buffer, the fence its submission signals, and the
// semaphore the acquired swapchain image signals.
class FrameSync {
public:
    explicit FrameSync(const VulkanContext& context) : device_(context.device())
    {
        VkCommandPoolCreateInfo pool{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
        pool.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
        pool.queueFamilyIndex = context.queue_family();
        vk_check(vkCreateCommandPool(device_, &pool, nullptr, &pool_), "vkCreateCommandPool");
        try {
            VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
            alloc.commandPool = pool_;
            alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
            alloc.commandBufferCount = 1;
            vk_check(vkAllocateCommandBuffers(device_, &alloc, &cmd), "vkAllocateCommandBuffers");
            VkFenceCreateInfo fence_info{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
            fence_info.flags = VK_FENCE_CREATE_SIGNALED_BIT; // the first frame has no predecessor to wait for
            vk_check(vkCreateFence(device_, &fence_info, nullptr, &fence), "vkCreateFence");
            VkSemaphoreCreateInfo semaphore{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
            vk_check(vkCreateSemaphore(device_, &semaphore, nullptr, &acquired), "vkCreateSemaphore");
        } catch (...) {
            release();
            throw;
        }
    }
    ~FrameSync() { release(); }
    FrameSync(const FrameSync&) = delete;
    FrameSync& operator=(const FrameSync&) = delete;

    VkCommandBuffer cmd = VK_NULL_HANDLE;
    VkFence fence = VK_NULL_HANDLE;
    VkSemaphore acquired = VK_NULL_HANDLE;

private:
    void release()
    {
        vkDeviceWaitIdle(device_);
        if (acquired)
            vkDestroySemaphore(device_, acquired, nullptr);
        if (fence)
            vkDestroyFence(device_, fence, nullptr);
        if (pool_)
            vkDestroyCommandPool(device_, pool_, nullptr); // frees cmd
        acquired = VK_NULL_HANDLE;
        fence = VK_NULL_HANDLE;
        pool_ = VK_NULL_HANDLE;
    }
    VkDevice device_;
    VkCommandPool pool_ = VK_NULL_HANDLE;
};

class Viewer {
public:
    Viewer(const ViewerOptions& options, std::ostream& out, std::ostream& err);
    int run();

private:
    static Viewer& of(GLFWwindow* w) { return *static_cast<Viewer*>(glfwGetWindowUserPointer(w)); }
    void on_key(int key, int action);
    bool overlay_wants_mouse() const { return overlay_ && settings_.overlay && overlay_->wants_mouse(); }
    bool overlay_wants_keyboard() const { return overlay_ && settings_.overlay && overlay_->wants_keyboard(); }

    gpu::FrameParams frame_params(glm::uvec2 size) const;
    void pack_for(const std::string& integrator, std::ostream& notes);
    void draw_frame(glm::uvec2 window, glm::uvec2 render);
    void screenshot();
    void print_camera();
    void update_stats(Clock::time_point now);

    const ViewerOptions& options_;
    std::ostream& out_;
    std::ostream& err_;
    Scene loaded_; // as the file has it; completed per integrator into scene_
    Scene scene_;
    PackedScene packed_;
    std::uint32_t seed_ = 0;
    TracingOptions tracing_; // the scene file's; the panel's max depth replaces max_depth
    Camera file_camera_;
    ViewCamera file_view_;
    ViewCamera view_;
    bool file_pose_ = true; // the camera is the file's, bit for bit (what `render` would use)
    float scene_size_ = 1.0f;
    ViewSettings settings_;
    ViewSettings applied_; // the settings the accumulation was started with
    Refinement refinement_;
    CameraInput input_;

    std::unique_ptr<Window> window_;
    std::unique_ptr<VulkanContext> context_;
    std::unique_ptr<Swapchain> swapchain_;
    std::unique_ptr<DisplayPass> display_;
    std::unique_ptr<Overlay> overlay_;
    std::unique_ptr<Renderer> renderer_;
    std::unique_ptr<FrameSync> sync_;

    // Requests from keys and buttons, carried out at the next frame.
    bool want_screenshot_ = false, want_camera_ = false, want_frame_ = false, want_home_ = false;
    bool need_swapchain_ = false;

    std::uint32_t frames_ = 0;
    std::uint32_t restarts_ = 0;
    std::uint32_t scale_ = 1;
    std::uint32_t pass_samples_ = 0;
    double pass_seconds_ = 0.0;
    double ms_per_frame_ = 0.0;
    double mrays_per_second_ = 0.0;
    double sample_seconds_ = 0.0; // wall time spent in sample dispatches (each waits for its completion)
    Clock::time_point stats_time_;
    std::uint64_t stats_rays_ = 0;
    double stats_sample_seconds_ = 0.0;
    std::uint32_t title_spp_ = ~0u;
    Clock::time_point title_time_;
    bool screenshot_failed_ = false;
};

Viewer::Viewer(const ViewerOptions& options, std::ostream& out, std::ostream& err)
    : options_(options), out_(out), err_(err), refinement_(options.frame_budget_ms * 1e-3)
{
    loaded_ = load_scene(options.scene, err, options.gltf_scene);
    const RenderSettings& r = loaded_.render;
    std::string integrator = options.integrator.value_or(r.integrator.value_or("raycast"));
    if (!is_integrator(integrator))
        throw SceneError(options.scene.string() + ": render.integrator: unknown integrator '" + integrator + "'");
    seed_ = options.seed.value_or(r.seed.value_or(0u));
    tracing_.max_depth = r.max_depth.value_or(tracing_.max_depth);
    tracing_.min_contribution = r.min_contribution.value_or(tracing_.min_contribution);
    tracing_.shadow_rays = r.shadow_rays.value_or(tracing_.shadow_rays);
    tracing_.glossy_rays = r.glossy_rays.value_or(tracing_.glossy_rays);
    tracing_.low_discrepancy = options.low_discrepancy.value_or(r.low_discrepancy.value_or(tracing_.low_discrepancy));
    scene_ = loaded_;
    complete_scene(scene_, err, light_sources(integrator));
    file_camera_ = *scene_.camera;
    glm::uvec2 size = image_size(options.width ? options.width : r.width, options.height ? options.height : r.height,
                                  file_camera_);
    // The window first: without a display the viewer stops here, before the BVH build.
    window_ = std::make_unique<Window>(size.x, size.y, "raystack view: " + options.scene.filename().string());
    packed_ = pack_scene(scene_);
    Bounds bounds = scene_.world_bounds();
    scene_size_ = bounds.empty() ? 1.0f : std::max(glm::length(bounds.extent()), 1e-3f);
    file_view_ = view_camera_from(file_camera_, bounds);
    view_ = file_view_;

    settings_.integrator = integrator;
    settings_.samples_per_frame = std::max(options.samples_per_frame, 1u);
    settings_.max_depth = options.max_depth.value_or(tracing_.max_depth);
    settings_.aperture_radius = file_camera_.aperture_radius;
    settings_.focus_distance = file_camera_.focus_distance;
    settings_.mapping = ToneMapping{options.exposure, parse_tone_curve(options.tonemap).value_or(ToneCurve::clamp)};
    settings_.vsync = options.vsync;
    settings_.overlay = options.overlay;
    applied_ = settings_;

    ContextOptions context_options{options.validate, options.device};
    context_options.surface_extensions = window_->surface_extensions();
    Window* window = window_.get();
    context_options.create_surface = [window](VkInstance instance) { return window->create_surface(instance); };
    context_ = std::make_unique<VulkanContext>(context_options);
    glm::uvec2 fb = window_->framebuffer_size();
    swapchain_ = std::make_unique<Swapchain>(*context_, VkExtent2D{fb.x, fb.y}, settings_.vsync);
    display_ = std::make_unique<DisplayPass>(*context_);

    // Installed before the overlay's: Dear ImGui's GLFW backend chains to the callbacks it finds.
    GLFWwindow* w = window_->handle();
    glfwSetWindowUserPointer(w, this);
    glfwSetKeyCallback(w, [](GLFWwindow* win, int key, int, int action, int) { of(win).on_key(key, action); });
    glfwSetMouseButtonCallback(w, [](GLFWwindow* win, int button, int action, int) {
        Viewer& v = of(win);
        v.input_.on_button(button, action == GLFW_PRESS, v.overlay_wants_mouse());
    });
    glfwSetCursorPosCallback(w, [](GLFWwindow* win, double x, double y) {
        bool shift = glfwGetKey(win, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS || glfwGetKey(win, GLFW_KEY_RIGHT_SHIFT) == GLFW_PRESS;
        of(win).input_.on_cursor(glm::dvec2(x, y), shift);
    });
    glfwSetScrollCallback(w, [](GLFWwindow* win, double, double dy) {
        Viewer& v = of(win);
        v.input_.on_scroll(dy, v.overlay_wants_mouse());
    });
    overlay_ = std::make_unique<Overlay>(*context_, w, *swapchain_);

    glm::uvec2 extent = swapchain_->valid() ? glm::uvec2(swapchain_->extent().width, swapchain_->extent().height) : size;
    renderer_ = std::make_unique<Renderer>(*context_, packed_, settings_.integrator, frame_params(extent));
    sync_ = std::make_unique<FrameSync>(*context_);
    stats_time_ = Clock::now();
}

void Viewer::on_key(int key, int action)
{
    if (action != GLFW_PRESS || overlay_wants_keyboard())
        return;
    switch (key) {
    case GLFW_KEY_ESCAPE: glfwSetWindowShouldClose(window_->handle(), GLFW_TRUE); break;
    case GLFW_KEY_P: want_screenshot_ = true; break;
    case GLFW_KEY_C: want_camera_ = true; break;
    case GLFW_KEY_F: want_frame_ = true; break;
    case GLFW_KEY_HOME: want_home_ = true; break;
    case GLFW_KEY_TAB: settings_.overlay = !settings_.overlay; break;
    case GLFW_KEY_V: settings_.vsync = !settings_.vsync; break;
    default: break;
    }
}

gpu::FrameParams Viewer::frame_params(glm::uvec2 size) const
{
    Camera camera = file_pose_ ? file_camera_ : to_camera(view_);
    camera.aperture_radius = settings_.aperture_radius;
    camera.focus_distance = settings_.focus_distance;
    TracingOptions tracing = tracing_;
    tracing.max_depth = settings_.max_depth;
    // Jittered from the first sample on, as `render` does for more than one sample per pixel.
    return make_frame_params(camera, packed_, size.x, size.y, seed_, true, tracing);
}

void Viewer::pack_for(const std::string& integrator, std::ostream& notes)
{
    scene_ = loaded_;
    complete_scene(scene_, notes, light_sources(integrator));
    packed_ = pack_scene(scene_);
}

int Viewer::run()
{
    const std::uint32_t limit = options_.quit_at_spp ? options_.quit_at_spp : options_.max_spp;
    Clock::time_point last_frame = Clock::now();
    Clock::time_point last_change = last_frame - std::chrono::hours(1);
    bool quit = false;
    while (!quit) {
        bool converged = limit && renderer_->samples_done() >= limit && !renderer_->pass_in_progress();
        // Nothing left to add: sleep until something happens (the overlay still redraws 4 times a second).
        if (converged && !input_.dragging())
            glfwWaitEventsTimeout(0.25);
        else
            glfwPollEvents();
        if (window_->should_close())
            break;
        glm::uvec2 fb = window_->framebuffer_size();
        if (fb.x == 0 || fb.y == 0) { // minimised: no swapchain, no work, until it is restored
            glfwWaitEvents();
            continue;
        }
        Clock::time_point start = Clock::now();
        float dt = float(std::min(seconds_between(last_frame, start), 0.1));
        last_frame = start;

        bool changed = false;
        if (want_home_) {
            view_ = file_view_;
            file_pose_ = true;
            changed = true;
        }
        if (want_frame_) {
            frame_bounds(view_, scene_.world_bounds(), float(fb.x) / float(fb.y));
            file_pose_ = false;
            changed = true;
        }
        if (want_home_ || want_frame_)
            input_.clear();
        want_home_ = want_frame_ = false;
        if (input_.apply(window_->handle(), view_, dt, float(fb.y), scene_size_, !overlay_wants_keyboard())) {
            file_pose_ = false;
            changed = true;
        }
        if (changed)
            last_change = start;
        bool moving = changed || seconds_between(last_change, start) < settle_seconds;

        VkExtent2D extent = swapchain_->extent();
        if (need_swapchain_ || !swapchain_->valid() || extent.width != fb.x || extent.height != fb.y ||
            settings_.vsync != swapchain_->vsync()) {
            need_swapchain_ = false;
            if (!swapchain_->recreate(VkExtent2D{fb.x, fb.y}, settings_.vsync)) {
                glfwWaitEvents(); // the surface has no size yet
                continue;
            }
            overlay_->attach(*swapchain_);
        }
        glm::uvec2 window(swapchain_->extent().width, swapchain_->extent().height);

        std::uint32_t scale = refinement_.scale(moving, window, settings_.samples_per_frame);
        glm::uvec2 render = Refinement::render_size(window, scale);
        if (settings_.integrator != applied_.integrator) {
            renderer_.reset();
            if (light_sources(settings_.integrator) != light_sources(applied_.integrator)) {
                std::ostringstream notes; // said once at the start already
                pack_for(settings_.integrator, notes);
            }
            renderer_ = std::make_unique<Renderer>(*context_, packed_, settings_.integrator, frame_params(render));
            stats_rays_ = 0; // a new renderer counts from zero
            stats_sample_seconds_ = sample_seconds_;
            applied_ = settings_;
            ++restarts_;
        } else if (changed || settings_.changes_image(applied_) || render.x != renderer_->frame().image.x ||
                   render.y != renderer_->frame().image.y) {
            renderer_->restart(frame_params(render));
            applied_ = settings_;
            ++restarts_;
        }
        if (!renderer_->pass_in_progress())
            pass_seconds_ = 0.0;
        scale_ = scale;

        if (!limit || renderer_->samples_done() < limit) {
            if (!renderer_->pass_in_progress())
                pass_samples_ = limit ? std::min(settings_.samples_per_frame, limit - renderer_->samples_done())
                                      : settings_.samples_per_frame;
            Clock::time_point t = Clock::now();
            auto deadline = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(refinement_.budget()));
            bool complete = renderer_->add_samples_until(pass_samples_, deadline,
                                                         refinement_.tile(pass_samples_, Renderer::tile_size));
            double seconds = seconds_between(t, Clock::now());
            pass_seconds_ += seconds;
            sample_seconds_ += seconds;
            if (complete)
                refinement_.record_pass(pass_seconds_, std::uint64_t(render.x) * render.y * pass_samples_);
        }
        if (options_.quit_at_spp && renderer_->samples_done() >= options_.quit_at_spp && !renderer_->pass_in_progress()) {
            want_screenshot_ = true;
            quit = true;
        }
        if (want_screenshot_)
            screenshot();
        if (want_camera_)
            print_camera();
        want_screenshot_ = want_camera_ = false;
        update_stats(start);

        overlay_->begin_frame();
        if (settings_.overlay) {
            PanelStats stats;
            stats.device = context_->info().name;
            stats.spp = renderer_->samples_done();
            stats.max_spp = limit;
            stats.ms_per_frame = ms_per_frame_;
            stats.mrays_per_second = mrays_per_second_;
            stats.render_size = render;
            stats.window_size = window;
            stats.preview_scale = scale;
            PanelActions actions = draw_control_panel(settings_, stats);
            want_screenshot_ |= actions.screenshot;
            want_camera_ |= actions.print_camera;
            want_frame_ |= actions.frame_scene;
            want_home_ |= actions.file_camera;
        }
        overlay_->end_frame();
        draw_frame(window, render);

        double ms = seconds_between(start, Clock::now()) * 1e3;
        ms_per_frame_ = frames_ ? 0.9 * ms_per_frame_ + 0.1 * ms : ms;
        ++frames_;
        if (options_.log_frames) {
            char line[160];
            std::snprintf(line, sizeof(line),
                          "frame=%u spp=%u render=%ux%u window=%ux%u scale=%u restarts=%u ms=%.1f mrays_per_s=%.2f\n", frames_,
                          renderer_->samples_done(), render.x, render.y, window.x, window.y, scale, restarts_, ms,
                          mrays_per_second_);
            out_ << line << std::flush;
        }
        if (renderer_->samples_done() != title_spp_ && seconds_between(title_time_, start) > 0.25) {
            title_spp_ = renderer_->samples_done();
            title_time_ = start;
            window_->set_title("raystack view: " + options_.scene.filename().string() + ", " + std::to_string(title_spp_) + " spp");
        }
    }
    vk_check(vkDeviceWaitIdle(context_->device()), "vkDeviceWaitIdle");
    if (context_->validation_messages() > 0) {
        err_ << "raystack: error: the Vulkan validation layers reported " << context_->validation_messages() << " message(s)\n";
        return 1;
    }
    return options_.quit_at_spp && screenshot_failed_ ? 1 : 0;
}

void Viewer::update_stats(Clock::time_point now)
{
    if (seconds_between(stats_time_, now) < 0.5)
        return;
    // Rays over the wall time of the dispatches that traced them: each dispatch is waited for, so this is
    // the device's rate including submission overhead (lavapipe's timestamps do not always bracket the
    // work they surround).
    RenderCounts counts = renderer_->counts();
    if (counts.rays > stats_rays_ && sample_seconds_ > stats_sample_seconds_)
        mrays_per_second_ = double(counts.rays - stats_rays_) / (sample_seconds_ - stats_sample_seconds_) * 1e-6;
    stats_rays_ = counts.rays;
    stats_sample_seconds_ = sample_seconds_;
    stats_time_ = now;
}

void Viewer::draw_frame(glm::uvec2 window, glm::uvec2 render)
{
    VkDevice device = context_->device();
    // One frame in flight: the previous frame's commands are done with the pixel buffer, the descriptor set
    // and the command buffer before they are touched again.
    vk_check(vkWaitForFences(device, 1, &sync_->fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
    display_->prepare(renderer_->accumulation(), window);
    bool suboptimal = false;
    std::optional<std::uint32_t> index = swapchain_->acquire(sync_->acquired, suboptimal);
    if (!index) {
        need_swapchain_ = true;
        return;
    }
    vk_check(vkResetFences(device, 1, &sync_->fence), "vkResetFences");
    VkCommandBuffer cmd = sync_->cmd;
    vk_check(vkResetCommandBuffer(cmd, 0), "vkResetCommandBuffer");
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    vk_check(vkBeginCommandBuffer(cmd, &begin), "vkBeginCommandBuffer");
    display_->record_encode(cmd, render, settings_.mapping, swapchain_->bgra());
    VkImage image = swapchain_->image(*index);
    // The first scope is the transfer stage that the acquire semaphore's wait unblocks (the submission's
    // wait stage), so the layout change waits for the presentation engine to release the image.
    record_image_barrier(cmd, image, 1, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                         VK_PIPELINE_STAGE_TRANSFER_BIT, 0, VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_ACCESS_TRANSFER_WRITE_BIT);
    display_->record_copy(cmd, image);
    record_image_barrier(cmd, image, 1, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                         VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                         VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                         VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);
    overlay_->record(cmd, *index, settings_.overlay);
    vk_check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");

    VkPipelineStageFlags wait_stage = VK_PIPELINE_STAGE_TRANSFER_BIT;
    VkSemaphore rendered = swapchain_->rendered(*index);
    VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.waitSemaphoreCount = 1;
    submit.pWaitSemaphores = &sync_->acquired;
    submit.pWaitDstStageMask = &wait_stage;
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &cmd;
    submit.signalSemaphoreCount = 1;
    submit.pSignalSemaphores = &rendered;
    vk_check(vkQueueSubmit(context_->queue(), 1, &submit, sync_->fence), "vkQueueSubmit");
    if (!swapchain_->present(*index) || suboptimal)
        need_swapchain_ = true;
}

void Viewer::screenshot()
{
    // A pass split across frames is finished first, so that every pixel holds samples_done() samples.
    renderer_->add_samples(0);
    Image mean = renderer_->mean();
    // A failed write is said and the viewer goes on; with --quit-at-spp it makes the exit code 1.
    try {
        std::filesystem::create_directories(options_.screenshot_dir);
        ScreenshotPaths p = save_screenshot(options_.screenshot_dir, options_.scene, applied_.integrator,
                                            renderer_->samples_done(), mean, settings_.mapping);
        out_ << "screenshot: " << p.png.string() << " " << p.exr.string() << std::endl;
    } catch (const std::exception& e) {
        err_ << "raystack: error: screenshot: " << e.what() << "\n";
        screenshot_failed_ = true;
    }
}

void Viewer::print_camera()
{
    std::string json = camera_json(view_, settings_.aperture_radius, settings_.focus_distance);
    out_ << json << std::endl;
    glfwSetClipboardString(window_->handle(), json.c_str());
}

} // namespace

int run_viewer(const ViewerOptions& options, std::ostream& out, std::ostream& err)
{
    try {
        if (options.integrator && !is_integrator(*options.integrator))
            throw GpuError("unknown integrator '" + *options.integrator + "'");
        if (!parse_tone_curve(options.tonemap))
            throw ImageError("unknown tone curve '" + options.tonemap + "'");
        Viewer viewer(options, out, err);
        return viewer.run();
    } catch (const std::exception& e) {
        err << "raystack: error: " << e.what() << "\n";
        return 1;
    }
}

} // namespace rs
