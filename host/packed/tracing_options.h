// The ray-tree settings of a render (FrameParams::tracing, tracing_limits): how deep and how wide the whitted
// integrator's tree of rays grows; and where the path tracer's numbers come from (FrameParams::options.y).
// Scene files and the command line set them; these are the defaults.
#pragma once

#include <cstdint>

namespace rs {

struct TracingOptions {
    std::uint32_t max_depth = 5;      // reflection / refraction bounces after the camera ray (0: local shading only)
    float min_contribution = 1e-3f;   // a branch whose weight has a lower luminance is not traced
    std::uint32_t shadow_rays = 4;    // stratified shadow rays per area light at every hit
    std::uint32_t glossy_rays = 4;    // rays around the mirror direction at a camera ray's glossy hit
    // path: draw the path's numbers from the Owen-scrambled Sobol sampler (shaders/lib/sampler.glsl), else
    // independently (shared/random.h)
    bool low_discrepancy = true;
};

} // namespace rs
