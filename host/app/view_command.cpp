// raystack view: the interactive viewer (host/view/viewer.h), a window whose image refines while the
// camera stands still.
#include <iostream>

#include "app/commands.h"
#include "app/scene_options.h"
#include "render/integrators.h"
#include "view/viewer.h"

namespace rs::app {

Command add_view_command(CLI::App& app)
{
    auto o = std::make_shared<ViewerOptions>();
    auto vsync = std::make_shared<std::string>("on");
    auto no_overlay = std::make_shared<bool>(false);
    CLI::App* sub = app.add_subcommand("view", "Open a window whose image refines while the camera stands still");
    sub->add_option("scene", o->scene, "Scene file (.gltf, .glb, or .json: docs/scene-format.md)")->required();
    add_gltf_scene_option(*sub, o->gltf_scene);
    sub->add_option("--width", o->width, "Window width in pixels (default 512, or from --height and the camera's aspect)")
        ->check(CLI::Range(1u, 16384u));
    sub->add_option("--height", o->height, "Window height in pixels (default from the width and the camera's aspect)")
        ->check(CLI::Range(1u, 16384u));
    std::vector<std::string> names;
    for (const IntegratorInfo& i : integrators())
        names.push_back(i.name);
    sub->add_option("--integrator", o->integrator, "Integrator (default: the scene file's, else raycast; the overlay switches it)")
        ->check(CLI::IsMember(names));
    sub->add_option("--seed", o->seed, "Seed of the random numbers (default: the scene file's, else 0; same seed, same image as render)");
    auto sampler = std::make_shared<std::string>();
    sub->add_option("--sampler", *sampler,
                    "path: Owen-scrambled Sobol points (sobol) or independent numbers (default: the scene file's, else sobol)")
        ->check(CLI::IsMember({"sobol", "independent"}));
    sub->add_option("--device", o->device, "Index of the Vulkan device to use (see raystack info)");
    sub->add_flag("--validate", o->validate, "Enable the Vulkan validation layers; any message makes the exit code 1");
    sub->add_option("--max-depth", o->max_depth, "whitted: bounces after the camera ray (default: the scene file's, else 5)")
        ->check(CLI::Range(0u, 64u));
    sub->add_option("--exposure", o->exposure, "Exposure in stops, of the display and PNG screenshots")
        ->check(CLI::Range(-20.0f, 20.0f));
    sub->add_option("--tonemap", o->tonemap, "Tone curve of the display and PNG screenshots")
        ->check(CLI::IsMember({"none", "reinhard", "aces"}))
        ->capture_default_str();
    sub->add_option("--spp-per-frame", o->samples_per_frame, "Samples per pixel each frame adds")
        ->check(CLI::Range(1u, 1024u))
        ->capture_default_str();
    sub->add_option("--max-spp", o->max_spp, "Stop adding samples at this many per pixel (0: never)")->capture_default_str();
    sub->add_option("--quit-at-spp", o->quit_at_spp,
                    "For scripts: at this many samples per pixel save a screenshot (as P does), then quit")
        ->check(CLI::Range(1u, 1u << 20));
    sub->add_option("--vsync", *vsync, "Wait for the display's refresh (FIFO) or not (mailbox / immediate)")
        ->check(CLI::IsMember({"on", "off"}))
        ->capture_default_str();
    sub->add_flag("--no-overlay", *no_overlay, "Start with the overlay hidden (Tab shows it)");
    sub->add_option("--frame-budget-ms", o->frame_budget_ms, "Time a frame may spend adding samples")
        ->check(CLI::Range(1.0, 1000.0))
        ->capture_default_str();
    sub->add_option("--screenshot-dir", o->screenshot_dir, "Folder for screenshots (P)")->capture_default_str();
    sub->add_flag("--log-frames", o->log_frames, "For scripts: one line per frame on stdout (spp, sizes, restarts)");
    return {sub, [o, vsync, no_overlay, sampler]() {
        if (!sampler->empty())
            o->low_discrepancy = *sampler == "sobol";
        o->vsync = *vsync == "on";
        o->overlay = !*no_overlay;
        return run_viewer(*o, std::cout, std::cerr);
    }};
}

} // namespace rs::app
