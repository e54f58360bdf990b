// The work a ray batch makes the GPU traversal do, counted on the CPU with the loop of lib/traverse.glsl over
// the 4-wide nodes (box-test the four children, descend into the nearest, push the others): node visits and
// triangle tests per ray, and how much of it a SIMD machine running `lanes` consecutive rays in lockstep wastes. A subgroup
// runs until its slowest lane is done, so its efficiency is mean(steps) / mean(max steps in the group):
// 8 lanes for lavapipe on AVX2, 32 for an NVIDIA warp.
#pragma once

#include <span>

#include "bench/traced_scene.h"
#include "shared/trace_layout.h"

namespace rs::bench {

struct TraversalProfile {
    double nodes_per_ray = 0.0;     // wide nodes visited (each tests four boxes)
    double triangles_per_ray = 0.0; // ray-triangle tests
    double efficiency8 = 0.0;       // lockstep efficiency of 8 consecutive rays, over loop iterations
    double efficiency32 = 0.0;
};

TraversalProfile profile_traversal(const TracedScene& scene, std::span<const gpu::TraceRay> rays, bool any_hit);

} // namespace rs::bench
