// A CPU implementation of the `raycast` integrator (shaders/raycast.comp), written independently of the
// shader from the same equations, for testing the GPU output pixel by pixel. It shares with the GPU only
// what must be bit-identical for that comparison: the random numbers (shared/random.h), the ray-triangle
// arithmetic (shared/intersect.h) and the ray-origin offset (shared/ray_offset.h).
#pragma once

#include <cstdint>

#include "image/image.h"
#include "packed/packed_scene.h"

namespace rs {

// Mean radiance over samples [0, spp) of every pixel, as the GPU accumulates it.
Image render_raycast_reference(const PackedScene& scene, const gpu::FrameParams& frame, std::uint32_t spp);

} // namespace rs
