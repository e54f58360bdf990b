// The reference that CPU BVH traversal is checked against: every primitive tried in order with the same
// intersection routine the traversal runs (shared/intersect_shapes.h), keeping the nearest hit so far as the
// far bound, so that a correct traversal agrees with it exactly. Header-only so that every test binary can
// use it.
#pragma once

#include <optional>
#include <span>

#include "bvh/bvh_traversal.h"
#include "shared/intersect_shapes.h"

namespace rs::test {

// Hit::triangle is the index into `prims`; Hit::instance stays 0.
inline std::optional<Hit> brute_force_closest(std::span<const gpu::Triangle> prims, const Ray& ray)
{
    const gpu::WatertightRay wr = gpu::watertight_ray(ray.origin, ray.direction);
    std::optional<Hit> best;
    float t_max = ray.t_max;
    for (std::uint32_t i = 0; i < prims.size(); ++i) {
        float t;
        glm::vec3 bary;
        if (gpu::intersect_primitive(wr, ray.origin, ray.direction, prims[i], ray.t_min, t_max, t, bary)) {
            best = Hit{t, i, bary};
            t_max = t;
        }
    }
    return best;
}

} // namespace rs::test
