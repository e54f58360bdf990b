// CPU traversal of the flattened BVH, running the same ray-primitive arithmetic as the shaders
// (shaders/shared/intersect.h, intersect_shapes.h). Used by tests and by the CPU reference integrators.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <span>

#include <glm/glm.hpp>

#include "bvh/bvh.h"
#include "shared/layout.h"

namespace rs {

struct Ray {
    glm::vec3 origin;
    glm::vec3 direction; // need not be unit; t is in units of its length
    float t_min = 0.0f; // must be >= 0: the slab test reports a miss as a negative entry distance
    float t_max = std::numeric_limits<float>::infinity();
};

struct Hit {
    float t;
    std::uint32_t triangle; // index into the leaf-ordered triangle array
    glm::vec3 bary;         // weights of v0, v1, v2; for analytic primitives see shared/intersect_shapes.h
    std::uint32_t instance = 0; // index into the instances of a two-level BVH (0: the world BLAS, identity)
};

// triangles is in leaf order (triangles[i] is input triangle bvh.prim_order[i]).
std::optional<Hit> trace_closest(const Bvh& bvh, std::span<const gpu::Triangle> triangles, const Ray& ray);
bool trace_any(const Bvh& bvh, std::span<const gpu::Triangle> triangles, const Ray& ray);

// The node, primitive and instance arrays exactly as the shaders read them (shared/layout.h, Instance;
// docs/instancing.md). With `instances` empty, nodes[0] is the root of a single-level BVH over primitives;
// otherwise nodes[0] is the root of the top level, whose leaves each hold one instance, and every BLAS is a
// subtree of `nodes` whose primitives are in its instance's object space.
// Whether an intersection with primitive `primitive` (bary: its Hit::bary; origin, direction: the ray as the
// traversal holds it at that primitive) is a hit: the CPU side of shaders/lib/hit_filter.glsl (alpha modes),
// made by host/packed/hit_filter.h. Asked only for primitives flagged RS_TRIANGLE_HIT_FILTERED; the
// traversal culls primitives flagged RS_TRIANGLE_CULL_BACK_FACES itself, as lib/traverse.glsl does.
using HitFilter = std::function<bool(const gpu::Triangle& primitive_record, std::uint32_t primitive, glm::vec3 bary,
                                     glm::vec3 origin, glm::vec3 direction)>;

struct SceneBvh {
    std::span<const gpu::BvhNode> nodes;
    std::span<const gpu::Triangle> primitives;
    std::span<const gpu::Instance> instances;
    HitFilter filter = {}; // empty: every intersection is a hit
};

// Both levels, as lib/traverse.glsl walks them: at a top-level leaf the ray is taken into the instance's
// object space (not renormalised, so t stays comparable) and its BLAS is walked on the same stack.
std::optional<Hit> trace_closest(const SceneBvh& bvh, const Ray& ray);
bool trace_any(const SceneBvh& bvh, const Ray& ray);

// The reciprocal direction the slab test uses, with zero components replaced by a tiny value of the same
// sign so that 0 * inf never yields NaN. Every component below 1e-30 in magnitude becomes +-1e-30, so a
// direction must not be tiny as a whole (keep it near unit length) or the boxes it sees are misplaced.
glm::vec3 safe_inverse(glm::vec3 direction);

} // namespace rs
