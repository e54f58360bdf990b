// CPU traversal of the flattened BVH, running the same ray-primitive arithmetic as the shaders
// (shaders/shared/intersect.h, intersect_shapes.h). Used by tests and by the CPU reference integrators.
#pragma once

#include <cstdint>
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
};

// triangles is in leaf order (triangles[i] is input triangle bvh.prim_order[i]).
std::optional<Hit> trace_closest(const Bvh& bvh, std::span<const gpu::Triangle> triangles, const Ray& ray);
bool trace_any(const Bvh& bvh, std::span<const gpu::Triangle> triangles, const Ray& ray);

// The reciprocal direction the slab test uses, with zero components replaced by a tiny value of the same
// sign so that 0 * inf never yields NaN. Every component below 1e-30 in magnitude becomes +-1e-30, so a
// direction must not be tiny as a whole (keep it near unit length) or the boxes it sees are misplaced.
glm::vec3 safe_inverse(glm::vec3 direction);

} // namespace rs
