// The GPU's traversal loop (shaders/lib/traverse.glsl) over a single-level 4-wide BVH of triangles
// (wide_bvh.h), on the CPU with the same per-node step (shaders/shared/wide_traversal.h): the bench counts the
// GPU's work per ray with it (bench/traversal_profile.h), and the tests check the collapse with it.
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "bvh/bvh_traversal.h"
#include "shared/layout.h"

namespace rs {

struct WideTraversalCounts {
    std::uint32_t nodes = 0;     // wide nodes visited
    std::uint32_t triangles = 0; // ray-triangle tests
    std::uint32_t steps = 0;     // iterations of the traversal loop and of its leaf loop
};

// The closest hit (any_hit: the first found) with Hit::triangle an index into `triangles`; adds the work
// done to *counts when given. Triangles only: no analytic shapes, hit filters or instances.
std::optional<Hit> trace_wide(std::span<const gpu::WideBvhNode> nodes, std::span<const gpu::Triangle> triangles,
                              const Ray& ray, bool any_hit, WideTraversalCounts* counts = nullptr);

} // namespace rs
