// Does raystack find what a reference tracer finds, ray by ray? Closest hits agree when both miss, or both
// hit the same primitive at distances within a float tolerance; any-hit queries agree when both say the
// same. Each disagreement is explained where the geometry explains it:
//   tie:   the same distance on a different primitive (coincident or overlapping triangles, or a hit on an
//          edge shared by two triangles, which a watertight test may give to either);
//   edge:  one tracer hit and the other missed, or they hit different primitives at different
//          distances, and the ray passes within a relative 1e-4 of an edge or vertex of a triangle involved
//          (the two tests decide such rays by different arithmetic; Embree's default test is not
//          watertight, so it can also let a ray slip between two triangles);
//   ends:  a hit that only one tracer found, at a distance within float tolerance of t_min or t_max
//          (raystack's interval is open, Embree's closed: a shadow ray that ends on a surface, or starts on
//          one where two surfaces meet);
//   other: none of these: a real disagreement.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "shared/trace_layout.h"

namespace rs::bench {

struct Agreement {
    std::size_t rays = 0;
    std::size_t agree = 0;
    std::size_t ties = 0;
    std::size_t edges = 0;
    std::size_t ends = 0;
    std::size_t other = 0;
    double agree_fraction() const { return rays ? double(agree) / double(rays) : 1.0; }
    // Ties have the same distance, and both primitives are at it: each answer is right. So the check asks
    // that agreeing rays and ties together make up this fraction, and reports the strict fraction too.
    double consistent_fraction() const { return rays ? double(agree + ties) / double(rays) : 1.0; }
    static constexpr double required = 0.9999;
    bool acceptable() const { return consistent_fraction() >= required; }
    std::string summary() const; // "99.9980% agree, 99.9990% with ties (N rays): 3 ties, 12 at edges, ..."

};

// positions: three per triangle in input order (the primitive ids of both results index them). Any-hit
// results name no triangle, so for a disagreement there `blockers(i)` is asked for the nearest hits along
// ray i within its interval (each tracer's closest hit, say), to judge whether the ray grazes an edge or
// an end of its interval.
Agreement compare_hits(std::span<const gpu::TraceRay> rays, std::span<const gpu::TraceHit> ours,
                       std::span<const gpu::TraceHit> reference, std::span<const glm::vec3> positions, bool any_hit,
                       const std::function<std::vector<gpu::TraceHit>(std::size_t)>& blockers = {});

} // namespace rs::bench
