// Does raystack find what a reference tracer finds, ray by ray? Closest hits agree when both miss, or both
// hit the same primitive at distances within a float tolerance; any-hit queries agree when both say the
// same. Each disagreement is explained where the geometry explains it:
//   tie:   the same distance on a different primitive (coincident or overlapping triangles, or a hit on an
//          edge shared by two triangles, which a watertight test may give to either);
//   edge:  one tracer hit and the other missed, or they hit different primitives at different
//          distances, and the ray passes within a relative 1e-4 of an edge or vertex of a triangle involved
//          (the two tests decide such rays by different arithmetic; Embree's default test is not
//          watertight, so it can also let a ray slip between two triangles);
//   other: none of these: a real disagreement.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>

#include <glm/glm.hpp>

#include "shared/trace_layout.h"

namespace rs::bench {

struct Agreement {
    std::size_t rays = 0;
    std::size_t agree = 0;
    std::size_t ties = 0;
    std::size_t edges = 0;
    std::size_t other = 0;
    double agree_fraction() const { return rays ? double(agree) / double(rays) : 1.0; }
    // Ties have the same distance, and both primitives are at it: each answer is right. So the check asks
    // that agreeing rays and ties together make up this fraction, and reports the strict fraction too.
    double consistent_fraction() const { return rays ? double(agree + ties) / double(rays) : 1.0; }
    static constexpr double required = 0.9999;
    bool acceptable() const { return consistent_fraction() >= required; }
    std::string summary() const; // "99.9980% agree, 99.9990% with ties; 3 ties, 12 at edges, 0 other"
};

// positions: three per triangle in input order (the primitive ids of both results index them). Any-hit
// results name no triangle, so for a disagreement there `blocker(i)` is asked for the primitive nearest
// along ray i within its interval (or RS_TRACE_MISS), to judge whether the ray grazes an edge.
Agreement compare_hits(std::span<const gpu::TraceRay> rays, std::span<const gpu::TraceHit> ours,
                       std::span<const gpu::TraceHit> reference, std::span<const glm::vec3> positions, bool any_hit,
                       const std::function<std::uint32_t(std::size_t)>& blocker = {});

} // namespace rs::bench
