#include "bench/traversal_profile.h"

#include <algorithm>
#include <vector>

#include "bench/cpu_tracer.h"
#include "bvh/wide_traversal.h"

namespace rs::bench {
namespace {

using Counts = WideTraversalCounts;

Counts count(const TracedScene& scene, const gpu::TraceRay& ray, bool any_hit)
{
    Counts c;
    (void)trace_wide(scene.wide_nodes, scene.triangles, Ray{ray.origin, ray.direction, ray.t_min, ray.t_max}, any_hit, &c);
    return c;
}

double lockstep_efficiency(const std::vector<Counts>& counts, std::size_t lanes)
{
    double useful = 0.0, spent = 0.0;
    for (std::size_t first = 0; first < counts.size(); first += lanes) {
        std::uint32_t longest = 0;
        for (std::size_t i = first; i < std::min(counts.size(), first + lanes); ++i) {
            useful += counts[i].steps;
            longest = std::max(longest, counts[i].steps);
        }
        spent += double(longest) * double(std::min(lanes, counts.size() - first));
    }
    return spent > 0.0 ? useful / spent : 1.0;
}

} // namespace

TraversalProfile profile_traversal(const TracedScene& scene, std::span<const gpu::TraceRay> rays, bool any_hit)
{
    std::vector<Counts> counts(rays.size());
    parallel_chunks(rays.size(), 0, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i)
            counts[i] = count(scene, rays[i], any_hit);
    });
    TraversalProfile p;
    if (rays.empty())
        return p;
    double nodes = 0.0, triangles = 0.0;
    for (const Counts& c : counts) {
        nodes += c.nodes;
        triangles += c.triangles;
    }
    p.nodes_per_ray = nodes / double(rays.size());
    p.triangles_per_ray = triangles / double(rays.size());
    p.efficiency8 = lockstep_efficiency(counts, 8);
    p.efficiency32 = lockstep_efficiency(counts, 32);
    return p;
}

} // namespace rs::bench
