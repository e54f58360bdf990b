// A CPU implementation of the `whitted` integrator (shaders/whitted.comp), written independently of the
// shader from the same equations, for testing the GPU output pixel by pixel. It shares with the GPU only
// what must be bit-identical for that comparison: the random numbers (shared/random.h), the ray-primitive
// arithmetic (shared/intersect.h, intersect_shapes.h), the ray-origin offset (shared/ray_offset.h) and the
// stack capacities (shared/ray_tree.h); it draws its random numbers in the shader's order. Reflection,
// refraction, Fresnel, the light terms and the sampling maps are its own code.
//
// Pinhole cameras only (FrameParams::lens.x must be 0).
#pragma once

#include <cstdint>

#include "image/image.h"
#include "packed/packed_scene.h"

namespace rs {

struct WhittedReferenceCounts {
    std::uint64_t rays = 0;    // camera, secondary and shadow rays traced
    std::uint64_t dropped = 0; // branches dropped from a full ray stack
};

// Mean radiance over samples [0, spp) of every pixel, as the GPU accumulates it.
Image render_whitted_reference(const PackedScene& scene, const gpu::FrameParams& frame, std::uint32_t spp,
                               WhittedReferenceCounts* counts = nullptr);

} // namespace rs
