#include "view/refinement.h"

#include <algorithm>
#include <cmath>

namespace rs {

std::uint32_t Refinement::scale(bool moving, glm::uvec2 window, std::uint32_t samples_per_frame) const
{
    if (!moving)
        return 1;
    // Unmeasured yet: assume the worst, so that the first move stays responsive.
    if (seconds_per_pixel_sample_ <= 0.0)
        return max_scale / 2;
    std::uint32_t s = 1;
    for (; s < max_scale; s *= 2) {
        glm::uvec2 size = render_size(window, s);
        double seconds = seconds_per_pixel_sample_ * double(size.x) * double(size.y) * double(samples_per_frame);
        if (seconds <= 0.5 * budget_)
            break;
    }
    return s;
}

std::uint32_t Refinement::tile(std::uint32_t samples_per_frame, std::uint32_t max_tile) const
{
    if (seconds_per_pixel_sample_ <= 0.0)
        return std::min(64u, max_tile);
    double pixels = 0.5 * budget_ / (seconds_per_pixel_sample_ * double(std::max(samples_per_frame, 1u)));
    std::uint32_t side = std::uint32_t(std::sqrt(pixels)) / 16 * 16;
    return std::clamp(side, 16u, max_tile);
}

glm::uvec2 Refinement::render_size(glm::uvec2 window, std::uint32_t scale)
{
    return glm::max((window + glm::uvec2(scale - 1)) / scale, glm::uvec2(1));
}

void Refinement::record_pass(double seconds, std::uint64_t pixel_samples)
{
    if (pixel_samples == 0 || seconds <= 0.0)
        return;
    double measured = seconds / double(pixel_samples);
    // An exponential average: recent passes count most, one odd pass (a page fault, a busy CPU) does not
    // swing the choice.
    seconds_per_pixel_sample_ = seconds_per_pixel_sample_ > 0.0 ? 0.5 * (seconds_per_pixel_sample_ + measured) : measured;
}

} // namespace rs
