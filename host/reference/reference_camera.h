// The camera rays of the CPU reference integrators: the pinhole of shaders/lib/camera.glsl, with the same
// box-filter jitter drawn from the same random stream, so that the references sample what the GPU samples.
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

#include "shared/layout.h"
#include "shared/random.h"

namespace rs {

// Unit direction of sample `rng` starts through pixel (x, y); consumes the jitter's two numbers.
inline glm::vec3 reference_camera_direction(const gpu::FrameParams& frame, std::uint32_t x, std::uint32_t y,
                                            std::uint32_t& rng)
{
    glm::vec2 jitter(0.5f);
    if (frame.options.y & gpu::RS_FRAME_JITTER) {
        jitter.x = gpu::rng_next(rng);
        jitter.y = gpu::rng_next(rng);
    }
    float sx = 2.0f * (float(x) + jitter.x) / float(frame.image.x) - 1.0f;
    float sy = 1.0f - 2.0f * (float(y) + jitter.y) / float(frame.image.y);
    return glm::normalize(glm::vec3(frame.camera_forward) + sx * glm::vec3(frame.camera_right) + sy * glm::vec3(frame.camera_up));
}

} // namespace rs
