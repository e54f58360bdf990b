#include "bench/traversal_profile.h"

#include <algorithm>
#include <vector>

#include "bench/cpu_tracer.h"
#include "bvh/bvh_traversal.h"
#include "shared/intersect.h"

namespace rs::bench {
namespace {

struct Counts {
    std::uint32_t nodes = 0;
    std::uint32_t triangles = 0;
    std::uint32_t steps = 0; // iterations of the loop: one node visit, or one triangle test
};

// The loop of bvh_traversal.cpp with counters. It must stay the same loop as the one it measures.
Counts count(const TracedScene& scene, const gpu::TraceRay& ray, bool any_hit)
{
    Counts c;
    const auto& nodes = scene.bvh.nodes;
    if (nodes.empty() || (nodes.size() == 1 && nodes[0].count == 0))
        return c;
    const gpu::WatertightRay wray = gpu::watertight_ray(ray.origin, ray.direction);
    const glm::vec3 inv = safe_inverse(ray.direction);
    float t_max = ray.t_max;
    if (gpu::intersect_box(ray.origin, inv, nodes[0].bounds_min, nodes[0].bounds_max, ray.t_min, t_max) < 0.0f)
        return c;
    std::uint32_t stack[gpu::RS_BVH_STACK_SIZE];
    std::uint32_t size = 0, node = 0;
    for (;;) {
        ++c.nodes;
        ++c.steps;
        const gpu::BvhNode& n = nodes[node];
        if (n.count > 0) {
            for (std::uint32_t i = n.first; i < n.first + n.count; ++i) {
                ++c.triangles;
                ++c.steps;
                const gpu::Triangle& tri = scene.triangles[i];
                float t;
                glm::vec3 bary;
                if (gpu::intersect_triangle(wray, tri.v0, tri.v1, tri.v2, ray.t_min, t_max, t, bary)) {
                    if (any_hit)
                        return c;
                    t_max = t;
                }
            }
            if (size == 0)
                return c;
            node = stack[--size];
            continue;
        }
        std::uint32_t a = node + 1, b = n.first;
        const float ta = gpu::intersect_box(ray.origin, inv, nodes[a].bounds_min, nodes[a].bounds_max, ray.t_min, t_max);
        const float tb = gpu::intersect_box(ray.origin, inv, nodes[b].bounds_min, nodes[b].bounds_max, ray.t_min, t_max);
        if (ta >= 0.0f && tb >= 0.0f) {
            if (tb < ta)
                std::swap(a, b);
            stack[size++] = b;
            node = a;
        } else if (ta >= 0.0f) {
            node = a;
        } else if (tb >= 0.0f) {
            node = b;
        } else {
            if (size == 0)
                return c;
            node = stack[--size];
        }
    }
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
