// How the viewer spends a frame on a slow device: while the camera moves it renders at a fraction of the
// window's resolution, chosen from the measured cost of a pixel-sample so that a whole pass fits in part
// of the frame; once the camera stands still it refines at full resolution, a pass split across as many
// frames as it needs (Renderer::add_samples_until), so that each frame stays near the budget.
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

namespace rs {

class Refinement {
public:
    // `frame_budget_seconds`: the time a frame may spend adding samples.
    explicit Refinement(double frame_budget_seconds) : budget_(frame_budget_seconds) {}

    // The divisor of the window's size for the render: 1 while still; while moving the smallest power of
    // two (up to 16) whose pass of `samples_per_frame` samples is estimated to take at most half the budget.
    std::uint32_t scale(bool moving, glm::uvec2 window, std::uint32_t samples_per_frame) const;
    // The side of the square tiles a pass is split into, at most `max_tile`: the largest multiple of 16
    // whose tile of `samples_per_frame` samples is estimated to take at most half the budget (16 at least,
    // 64 until a pass has been measured), so that even a slow integrator leaves every frame time to show.
    std::uint32_t tile(std::uint32_t samples_per_frame, std::uint32_t max_tile) const;
    // The render size for a scale: the window's size divided, rounded up.
    static glm::uvec2 render_size(glm::uvec2 window, std::uint32_t scale);

    // A complete pass took `seconds` for `pixel_samples`; updates the running estimate.
    void record_pass(double seconds, std::uint64_t pixel_samples);
    double seconds_per_pixel_sample() const { return seconds_per_pixel_sample_; }
    double budget() const { return budget_; }

    static constexpr std::uint32_t max_scale = 16;

private:
    double budget_;
    double seconds_per_pixel_sample_ = 0.0; // 0 until the first pass is measured
};

} // namespace rs
