#include "bench/agreement.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace rs::bench {
namespace {

bool is_hit(const gpu::TraceHit& h) { return h.primitive != gpu::RS_TRACE_MISS; }

// Distances from two float implementations of the ray-triangle test differ by a few ulps of the hit
// point's coordinates, so the tolerance is relative to the distance and to the ray origin's magnitude.
bool same_distance(float a, float b, const gpu::TraceRay& ray)
{
    const double scale = std::max({std::abs(double(a)), std::abs(double(b)), double(glm::length(ray.origin)), 1e-3});
    return std::abs(double(a) - double(b)) <= 1e-4 * scale;
}

// The smallest barycentric coordinate, in double, of the point where the ray's line meets the triangle's
// plane: near 0 (or below) means near an edge or outside; a parallel ray counts as grazing, an edge case.
double edge_closeness(const gpu::TraceRay& ray, std::span<const glm::vec3> positions, std::uint32_t primitive)
{
    if (primitive == gpu::RS_TRACE_MISS || 3 * std::size_t(primitive) + 2 >= positions.size())
        return 1.0;
    const glm::dvec3 o(ray.origin), d(ray.direction);
    const glm::dvec3 v0(positions[3 * std::size_t(primitive)]), v1(positions[3 * std::size_t(primitive) + 1]),
        v2(positions[3 * std::size_t(primitive) + 2]);
    const glm::dvec3 e1 = v1 - v0, e2 = v2 - v0;
    const glm::dvec3 p = glm::cross(d, e2);
    const double det = glm::dot(e1, p);
    if (std::abs(det) < 1e-300)
        return 0.0;
    const glm::dvec3 s = o - v0;
    const double u = glm::dot(s, p) / det;
    const double v = glm::dot(d, glm::cross(s, e1)) / det;
    return std::abs(std::min({1.0 - u - v, u, v}));
}

} // namespace

std::string Agreement::summary() const
{
    char text[160];
    std::snprintf(text, sizeof(text),
                  "%.4f%% agree, %.4f%% with ties (%zu rays): %zu ties, %zu at edges, %zu at interval ends, %zu other",
                  100.0 * agree_fraction(), 100.0 * consistent_fraction(), rays, ties, edges, ends, other);
    return text;
}

Agreement compare_hits(std::span<const gpu::TraceRay> rays, std::span<const gpu::TraceHit> ours,
                       std::span<const gpu::TraceHit> reference, std::span<const glm::vec3> positions, bool any_hit,
                       const std::function<std::vector<gpu::TraceHit>(std::size_t)>& blockers)
{
    Agreement a;
    const std::size_t n = std::min({rays.size(), ours.size(), reference.size()});
    a.rays = n;
    // An edge case: the ray meets a triangle involved within this relative distance of its boundary.
    constexpr double edge = 1e-4;
    for (std::size_t i = 0; i < n; ++i) {
        const gpu::TraceHit& x = ours[i];
        const gpu::TraceHit& y = reference[i];
        if (is_hit(x) != is_hit(y)) {
            // The one that missed gives no triangle; the one that hit is judged by its triangle.
            std::vector<gpu::TraceHit> candidates{is_hit(x) ? x : y};
            if (any_hit)
                candidates = blockers ? blockers(i) : std::vector<gpu::TraceHit>{};
            bool at_end = false, at_edge = false;
            for (const gpu::TraceHit& h : candidates) {
                if (!is_hit(h))
                    continue;
                at_end = at_end || same_distance(h.t, rays[i].t_min, rays[i]) ||
                         (std::isfinite(rays[i].t_max) && same_distance(h.t, rays[i].t_max, rays[i]));
                at_edge = at_edge || edge_closeness(rays[i], positions, h.primitive) < edge;
            }
            if (at_end)
                ++a.ends;
            else if (at_edge)
                ++a.edges;
            else
                ++a.other;
            continue;
        }
        if (!is_hit(x) || any_hit) {
            ++a.agree;
            continue;
        }
        const bool distance = same_distance(x.t, y.t, rays[i]);
        auto at_end = [&](float t) {
            return same_distance(t, rays[i].t_min, rays[i]) ||
                   (std::isfinite(rays[i].t_max) && same_distance(t, rays[i].t_max, rays[i]));
        };
        if (x.primitive == y.primitive && distance)
            ++a.agree;
        else if (distance)
            ++a.ties;
        else if (at_end(x.t) || at_end(y.t)) // e.g. an origin on a surface: a hit at t ~ 0 for one of them
            ++a.ends;
        else if (std::min(edge_closeness(rays[i], positions, x.primitive), edge_closeness(rays[i], positions, y.primitive)) < edge)
            ++a.edges;
        else
            ++a.other;
    }
    return a;
}

} // namespace rs::bench
