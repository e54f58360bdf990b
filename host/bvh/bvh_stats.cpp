// Shape statistics of a flattened BVH. The SAH cost is the expected cost of a random ray that hits the root
// (MacDonald and Booth, "Heuristics for ray tracing using space subdivision", The Visual Computer 6(3),
// 1990): the probability of visiting a node is area(node) / area(root).
#include "bvh/bvh.h"

#include <algorithm>
#include <limits>
#include <utility>
#include <vector>

namespace rs {
namespace {

double area(const gpu::BvhNode& n)
{
    const double dx = double(n.bounds_max.x) - double(n.bounds_min.x);
    const double dy = double(n.bounds_max.y) - double(n.bounds_min.y);
    const double dz = double(n.bounds_max.z) - double(n.bounds_min.z);
    return 2.0 * (dx * dy + dy * dz + dz * dx);
}

} // namespace

BvhStats bvh_stats(const Bvh& bvh, const BvhBuildOptions& options)
{
    BvhStats stats;
    if (bvh.nodes.empty())
        return stats;

    // A root of zero area (every triangle degenerate at one point, or the empty tree) makes every node
    // equally likely to be visited, so each counts with weight 1.
    const double root_area = area(bvh.nodes[0]);
    auto weight = [&](const gpu::BvhNode& n) { return root_area > 0.0 ? area(n) / root_area : 1.0; };

    std::size_t leaf_total = 0;
    std::size_t nonempty_leaves = 0;
    stats.min_leaf_size = std::numeric_limits<std::size_t>::max();
    // The walk follows child links rather than scanning the array, because depth is a property of the links.
    std::vector<std::pair<std::uint32_t, std::size_t>> stack{{0u, 1u}};
    while (!stack.empty()) {
        const auto [index, depth] = stack.back();
        stack.pop_back();
        const gpu::BvhNode& n = bvh.nodes[index];
        ++stats.node_count;
        stats.depth = std::max(stats.depth, depth);
        if (n.count > 0 || bvh.nodes.size() == 1) {
            ++stats.leaf_count;
            stats.sah_cost += weight(n) * n.count * options.triangle_cost;
            if (n.count > 0) {
                ++nonempty_leaves;
                leaf_total += n.count;
                stats.min_leaf_size = std::min<std::size_t>(stats.min_leaf_size, n.count);
                stats.max_leaf_size = std::max<std::size_t>(stats.max_leaf_size, n.count);
            }
            continue;
        }
        stats.sah_cost += weight(n) * options.traversal_cost;
        stack.push_back({n.first, depth + 1});
        stack.push_back({index + 1, depth + 1});
    }
    if (nonempty_leaves == 0)
        stats.min_leaf_size = 0;
    else
        stats.mean_leaf_size = double(leaf_total) / double(nonempty_leaves);
    return stats;
}

} // namespace rs
