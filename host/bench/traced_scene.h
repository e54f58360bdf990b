// A benchmark scene prepared for tracing: its BVH (built with the options given), the same tree in the 4-wide
// layout the GPU walks, and the triangles in leaf order as the GPU reads them, each carrying its input index
// in Triangle::source.
#pragma once

#include <span>
#include <vector>

#include "bvh/bvh.h"
#include "bvh/wide_bvh.h"
#include "shared/layout.h"

namespace rs::bench {

struct TracedScene {
    Bvh bvh;                                  // binary: the host's traversal and statistics
    std::vector<gpu::WideBvhNode> wide_nodes; // bvh collapsed (bvh/wide_bvh.h): the GPU's nodes
    std::vector<gpu::Triangle> triangles; // leaf order
};

// Builds the BVH, collapses it with options.wide_node_cost (bvh/wide_bvh.h) and orders the triangles; `seconds`
// receives the build time of build_bvh alone.
TracedScene prepare_scene(std::span<const glm::vec3> positions, const BvhBuildOptions& options, double* seconds = nullptr);

} // namespace rs::bench
