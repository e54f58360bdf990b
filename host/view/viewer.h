// raystack's interactive viewer: a window whose image refines while the camera stands still. Each frame
// adds samples to the renderer's accumulation (a pass split across frames where one does not fit the
// frame's budget), encodes the mean for the display on the device, copies it into the swapchain image and
// draws the overlay on top. Any change of camera, setting or window size restarts the accumulation; while
// the camera moves the render runs at a reduced resolution (view/refinement.h).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>

namespace rs {

// Options left unset take the scene file's render settings (Scene::render), as `raystack render` does,
// else the defaults noted.
struct ViewerOptions {
    std::filesystem::path scene;
    std::optional<std::uint32_t> gltf_scene; // --scene N: which of a glTF file's scenes (default: its own)
    std::optional<std::uint32_t> width;  // the window's size; the missing side from the camera's aspect
    std::optional<std::uint32_t> height;
    std::optional<std::string> integrator; // default raycast
    std::optional<std::uint32_t> seed;     // default 0
    std::optional<std::uint32_t> device;
    bool validate = false;
    std::optional<std::uint32_t> max_depth; // default: TracingOptions's
    std::optional<bool> low_discrepancy;    // path's sampler (--sampler); default: the scene file's, else Sobol
    float exposure = 0.0f;
    std::string tonemap = "none";
    std::uint32_t samples_per_frame = 1;
    std::uint32_t max_spp = 0;     // stop adding samples here; 0: never stop
    std::uint32_t quit_at_spp = 0; // save a screenshot at this many spp, then quit; 0: run until closed
    bool vsync = true;
    bool overlay = true;
    double frame_budget_ms = 30.0; // time a frame may spend adding samples
    std::filesystem::path screenshot_dir = ".";
    bool log_frames = false;       // one line per frame on `out`, for scripts and tests
};

// Runs the viewer until the window closes (or quit_at_spp). Camera JSON, screenshot paths and frame lines
// go to `out`; errors are one line on `err`. Returns the exit code: 0, or 1 on a failure (no display,
// a bad scene, a device error, validation messages).
int run_viewer(const ViewerOptions& options, std::ostream& out, std::ostream& err);

} // namespace rs
