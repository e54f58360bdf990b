// Full-sweep SAH construction: at every node the exact surface area heuristic (MacDonald and Booth,
// "Heuristics for ray tracing using space subdivision", The Visual Computer 6(3), 1990) over every split
// position of the centroids sorted along each of the three axes, instead of the binned builder's
// approximation. It is the yardstick the binned builder's SAH cost is measured against (docs/benchmarks.md).
//
// The centroids are sorted once per axis; a split keeps each axis' order by partitioning the three index
// arrays stably (Wald and Havran, "On building fast kd-trees for ray tracing, and on doing that in
// O(N log N)", 2006, section 4.3, applied to object splits), so the whole build is O(n log n): a sort, then
// per level three linear sweeps and two stable partitions.
#include "bvh/full_sweep_builder.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

namespace rs {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr std::uint32_t kNoParent = std::numeric_limits<std::uint32_t>::max();

struct Box {
    glm::vec3 lo{kInf};
    glm::vec3 hi{-kInf};
    void grow(const glm::vec3& l, const glm::vec3& h)
    {
        lo = glm::min(lo, l);
        hi = glm::max(hi, h);
    }
};

// In double, as the binned builder does: float extents of finite boxes can overflow when multiplied.
double area(const Box& b)
{
    const double dx = double(b.hi.x) - double(b.lo.x);
    const double dy = double(b.hi.y) - double(b.lo.y);
    const double dz = double(b.hi.z) - double(b.lo.z);
    return 2.0 * (dx * dy + dy * dz + dz * dx);
}

struct Ref {
    glm::vec3 lo;
    glm::vec3 hi;
    glm::vec3 centroid; // lo/2 + hi/2, the binned builder's centroid
    std::uint32_t id;
};

struct Task {
    std::uint32_t begin, end, depth, parent;
};

std::uint32_t levels_needed(std::uint32_t n, std::uint32_t max_leaf)
{
    if (n <= max_leaf)
        return 0;
    std::uint32_t k = 0;
    while ((std::uint64_t{1} << k) < (std::uint64_t{n} + max_leaf - 1) / max_leaf)
        ++k;
    return k;
}

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

} // namespace

Bvh build_bvh_full_sweep(std::span<const PrimitiveBox> boxes, const BvhBuildOptions& options)
{
    const std::uint32_t max_leaf = std::uint32_t(std::max(options.max_leaf_size, 1));
    const std::uint32_t max_depth = std::clamp<std::uint32_t>(options.max_depth, 1u, gpu::RS_BVH_STACK_SIZE);
    const double traversal_cost = options.traversal_cost;
    const double triangle_cost = options.triangle_cost;

    std::vector<Ref> refs;
    refs.reserve(boxes.size());
    for (std::size_t t = 0; t < boxes.size(); ++t)
        if (finite(boxes[t].lo) && finite(boxes[t].hi))
            refs.push_back({boxes[t].lo, boxes[t].hi, boxes[t].lo * 0.5f + boxes[t].hi * 0.5f, std::uint32_t(t)});
    Bvh bvh;
    if (refs.empty()) {
        bvh.nodes.push_back(gpu::BvhNode{glm::vec3(0.0f), 0u, glm::vec3(0.0f), 0u});
        return bvh;
    }
    const auto m = std::uint32_t(refs.size());
    if (1 + levels_needed(m, max_leaf) > max_depth)
        throw std::length_error(std::to_string(m) + " primitives need a BVH deeper than " + std::to_string(max_depth) +
                                " levels with leaves of at most " + std::to_string(max_leaf) +
                                " (the traversal stack's bound)");

    // order[a]: indices into refs sorted by centroid along axis a; ties by index, so the build is deterministic.
    std::vector<std::uint32_t> order[3];
    for (int a = 0; a < 3; ++a) {
        order[a].resize(m);
        std::iota(order[a].begin(), order[a].end(), 0u);
        std::sort(order[a].begin(), order[a].end(), [&](std::uint32_t x, std::uint32_t y) {
            const float cx = refs[x].centroid[a], cy = refs[y].centroid[a];
            return cx < cy || (cx == cy && x < y);
        });
    }
    std::vector<std::uint8_t> goes_left(m);
    std::vector<std::uint32_t> scratch(m);
    std::vector<double> right_area(m);

    std::vector<Task> stack{{0, m, 1, kNoParent}};
    while (!stack.empty()) {
        const Task task = stack.back();
        stack.pop_back();
        const std::uint32_t n = task.end - task.begin;
        Box bounds, centroids;
        for (std::uint32_t i = task.begin; i < task.end; ++i) {
            const Ref& r = refs[order[0][i]];
            bounds.grow(r.lo, r.hi);
            centroids.grow(r.centroid, r.centroid);
        }
        const auto index = std::uint32_t(bvh.nodes.size());
        bvh.nodes.push_back(gpu::BvhNode{bounds.lo, 0u, bounds.hi, 0u});
        if (task.parent != kNoParent)
            bvh.nodes[task.parent].first = index;
        auto make_leaf = [&] {
            bvh.nodes[index].first = task.begin;
            bvh.nodes[index].count = n;
        };
        if (n == 1 || task.depth >= max_depth) {
            make_leaf();
            continue;
        }

        // Sum of area(child) x count(child) for every split position on every axis; equal costs prefer the
        // more balanced split, as in the binned builder.
        int best_axis = -1;
        std::uint32_t best_left = 0;
        double best_cost = std::numeric_limits<double>::infinity();
        for (int a = 0; a < 3; ++a) {
            const std::uint32_t* o = order[a].data() + task.begin;
            Box acc;
            for (std::uint32_t i = n - 1; i > 0; --i) {
                acc.grow(refs[o[i]].lo, refs[o[i]].hi);
                right_area[i] = area(acc);
            }
            acc = Box{};
            for (std::uint32_t i = 0; i + 1 < n; ++i) {
                acc.grow(refs[o[i]].lo, refs[o[i]].hi);
                const double cost = area(acc) * (i + 1) + right_area[i + 1] * (n - i - 1);
                const auto imbalance = [n](std::uint32_t left) { return std::abs(2 * std::int64_t{left} - std::int64_t{n}); };
                if (cost < best_cost || (cost == best_cost && imbalance(i + 1) < imbalance(best_left))) {
                    best_cost = cost;
                    best_axis = a;
                    best_left = i + 1;
                }
            }
        }
        if (n <= max_leaf) {
            const double node_area = area(bounds);
            if (triangle_cost * n * node_area <= traversal_cost * node_area + triangle_cost * best_cost) {
                make_leaf();
                continue;
            }
        }
        // The depth rule of the binned builder: split so that the larger side can still be finished by halving.
        if (best_axis < 0 || task.depth + 1 + levels_needed(std::max(best_left, n - best_left), max_leaf) > max_depth) {
            const glm::vec3 e = centroids.hi - centroids.lo;
            best_axis = e.x >= e.y ? (e.x >= e.z ? 0 : 2) : (e.y >= e.z ? 1 : 2);
            best_left = n / 2;
        }

        // The winning axis' order is already split; the other two are partitioned stably to match it.
        for (std::uint32_t i = 0; i < n; ++i)
            goes_left[order[best_axis][task.begin + i]] = i < best_left;
        for (int a = 0; a < 3; ++a) {
            if (a == best_axis)
                continue;
            std::uint32_t* o = order[a].data() + task.begin;
            std::uint32_t left = 0, right = best_left;
            for (std::uint32_t i = 0; i < n; ++i)
                scratch[goes_left[o[i]] ? left++ : right++] = o[i];
            std::copy_n(scratch.begin(), n, o);
        }
        const std::uint32_t mid = task.begin + best_left;
        stack.push_back({mid, task.end, task.depth + 1, index});
        stack.push_back({task.begin, mid, task.depth + 1, kNoParent}); // popped next: node index + 1
    }

    bvh.prim_order.resize(m);
    for (std::uint32_t s = 0; s < m; ++s)
        bvh.prim_order[s] = refs[order[0][s]].id;
    return bvh;
}

} // namespace rs
