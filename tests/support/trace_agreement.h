// The GPU trace kernels' hits against raystack's C++ traversal of the same BVH (host/bvh/bvh_traversal.h),
// with the disagreements classified by bench/agreement.h (ties, shared edges, interval ends, other), for the
// tests of every GPU trace backend and of storage windows. Header-only so that every test binary can use it.
#pragma once

#include <cstddef>
#include <vector>

#include <gtest/gtest.h>

#include "bench/agreement.h"
#include "bench/cpu_tracer.h"
#include "bench/traced_scene.h"
#include "bvh/bvh_traversal.h"

namespace rs::test {

// Expects the batch to have both hits and misses on the CPU (else the comparison says little), then compares
// the GPU's hits ray by ray; the CPU's closest hit stands in for what blocks a shadow ray.
inline bench::Agreement agreement_with_cpu(const bench::TracedScene& traced, const std::vector<glm::vec3>& positions,
                                           const std::vector<gpu::TraceRay>& rays,
                                           const std::vector<gpu::TraceHit>& gpu_hits, bool any_hit)
{
    const std::vector<gpu::TraceHit> cpu_hits = bench::trace_on_cpu(traced, rays, any_hit);
    std::size_t hits = 0;
    for (const gpu::TraceHit& h : cpu_hits)
        hits += h.primitive != gpu::RS_TRACE_MISS;
    EXPECT_GT(hits, rays.size() / 10) << "too few hits for the comparison to mean much";
    EXPECT_LT(hits, rays.size()) << "every ray hit: misses are untested";
    auto blockers = [&](std::size_t i) {
        std::vector<gpu::TraceHit> found;
        const gpu::TraceRay& r = rays[i];
        if (const auto h = trace_closest(traced.bvh, traced.triangles, Ray{r.origin, r.direction, r.t_min, r.t_max}))
            found.push_back({h->t, traced.triangles[h->triangle].source});
        return found;
    };
    return bench::compare_hits(rays, gpu_hits, cpu_hits, positions, any_hit, blockers);
}

} // namespace rs::test
