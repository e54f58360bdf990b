// The overlay's panel (Dear ImGui widgets): what the render has reached, and the settings a user changes
// while looking. Settings that change the image restart the accumulation (the viewer compares them each
// frame); exposure and the tone curve only change how the same accumulation is displayed.
#pragma once

#include <cstdint>
#include <string>

#include <glm/glm.hpp>

#include "image/tonemap.h"

namespace rs {

struct ViewSettings {
    std::string integrator = "raycast";
    std::uint32_t samples_per_frame = 1;
    std::uint32_t max_depth = 5;    // FrameParams::tracing.x: bounces after the camera ray (whitted)
    float aperture_radius = 0.0f;   // thin lens, metres; 0 = pinhole
    float focus_distance = 1.0f;    // metres along the view direction
    ToneMapping mapping;
    bool vsync = true;
    bool overlay = true;

    // Whether switching from `before` to this needs a restart of the accumulation.
    bool changes_image(const ViewSettings& before) const
    {
        return integrator != before.integrator || max_depth != before.max_depth ||
               aperture_radius != before.aperture_radius || focus_distance != before.focus_distance;
    }
};

struct PanelStats {
    std::string device;
    std::uint32_t spp = 0;            // complete passes
    std::uint32_t max_spp = 0;        // 0: no limit
    double ms_per_frame = 0.0;
    double mrays_per_second = 0.0;
    glm::uvec2 render_size{0};
    glm::uvec2 window_size{0};
    std::uint32_t preview_scale = 1;
};

struct PanelActions {
    bool screenshot = false;
    bool print_camera = false;
    bool frame_scene = false;
    bool file_camera = false;
};

// Builds the panel for this frame (between Overlay::begin_frame and end_frame).
PanelActions draw_control_panel(ViewSettings& settings, const PanelStats& stats);

} // namespace rs
