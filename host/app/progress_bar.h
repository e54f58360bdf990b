// Progressive rendering for `raystack render`: samples are added in chunks until the requested samples per
// pixel or the time limit, whichever comes first, with a progress bar on stderr (spp done, ETA, Mrays/s)
// when stderr is a terminal.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>

#include "render/renderer.h"

namespace rs::app {

struct ProgressiveResult {
    std::uint32_t spp = 0;       // samples per pixel in the image (every pixel has the same count)
    bool stopped_by_time = false;
};

// start: when the command started (the time limit counts from there, scene loading included).
ProgressiveResult render_progressively(Renderer& renderer, std::uint32_t spp, std::optional<double> time_limit_seconds,
                                       std::chrono::steady_clock::time_point start, bool show_bar);

} // namespace rs::app
