// Binned SAH construction (Wald, "On fast Construction of SAH-based Bounding Volume Hierarchies", IEEE
// Symposium on Interactive Ray Tracing 2007) with the surface area heuristic of MacDonald and Booth,
// "Heuristics for ray tracing using space subdivision", The Visual Computer 6(3), 1990.
//
// Nodes are emitted directly in depth-first order: a task stack always pops the first child right after its
// parent, so the first child lands at parent + 1 and only the second child's index has to be patched into
// the parent later. This needs no temporary pointer tree and no recursion, so degenerate inputs that give
// long chains cannot overflow the call stack. Large inputs build their top levels first and the subtrees
// below them on several threads, each into its own array, spliced together afterwards; the tree is the same
// as a single-threaded build's.
#include "bvh/bvh.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

namespace rs {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr std::uint32_t kNoParent = std::numeric_limits<std::uint32_t>::max();
constexpr int kMaxBins = 256;
constexpr std::uint32_t kMaxDepth = gpu::RS_BVH_STACK_SIZE;
constexpr std::uint32_t kParallelMin = 1u << 16; // below this, starting threads costs more than it saves

struct Box {
    glm::vec3 lo{kInf};
    glm::vec3 hi{-kInf};

    void grow(const glm::vec3& p)
    {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    void grow(const Box& b)
    {
        lo = glm::min(lo, b.lo);
        hi = glm::max(hi, b.hi);
    }
};

// Surface area in double: float extents of finite boxes can overflow when multiplied.
double area(const Box& b)
{
    const double dx = double(b.hi.x) - double(b.lo.x);
    const double dy = double(b.hi.y) - double(b.lo.y);
    const double dz = double(b.hi.z) - double(b.lo.z);
    return 2.0 * (dx * dy + dy * dz + dz * dx);
}

// Per-primitive data moved together during partitioning, so every pass over a node streams one contiguous
// array instead of gathering through an index array (the main cost of a naive build at 1M triangles).
struct PrimRef {
    glm::vec3 lo;
    std::uint32_t id;
    glm::vec3 hi;
    glm::vec3 centroid; // of the bounding box: lo/2 + hi/2 cannot overflow for finite coordinates
};

struct Task {
    std::uint32_t begin;
    std::uint32_t end;
    std::uint32_t depth;  // of the node this task creates; the root has depth 1
    std::uint32_t parent; // node whose `first` must point here (second children only)
    Box bounds;
    Box centroids;
};

struct Bin {
    Box bounds;
    std::uint32_t count = 0;
};

struct Split {
    int axis = -1; // -1: no split with primitives on both sides exists
    int bin = 0;   // primitives in bins [0, bin) go left
    double cost = std::numeric_limits<double>::infinity(); // sum of area(child) * count(child)
    std::uint32_t left_count = 0;
};

// Maps centroids to bins along one axis (Wald 2007, section 3.1). Double arithmetic: the reciprocal
// extent of a tiny (denormal) extent overflows float, and a NaN bin index would be undefined behaviour.
struct Binner {
    double origin[3];
    double scale[3]; // 0 marks an axis with zero centroid extent
    int bins;

    Binner(const Box& centroids, int bin_count) : bins(bin_count)
    {
        for (int a = 0; a < 3; ++a) {
            origin[a] = centroids.lo[a];
            const double extent = double(centroids.hi[a]) - origin[a];
            scale[a] = extent > 0.0 ? double(bins) / extent : 0.0;
        }
    }
    int bin(const glm::vec3& c, int axis) const
    {
        const int b = int((double(c[axis]) - origin[axis]) * scale[axis]);
        return std::min(b, bins - 1);
    }
};

// Equal costs (identical or zero-area boxes) prefer the more balanced split, which keeps such trees shallow.
bool better(double cost, std::uint32_t left_count, std::uint32_t n, const Split& best)
{
    if (cost != best.cost)
        return cost < best.cost;
    const auto imbalance = [n](std::uint32_t left) { return std::abs(2 * std::int64_t{left} - std::int64_t{n}); };
    return imbalance(left_count) < imbalance(best.left_count);
}

std::uint32_t ceil_log2(std::uint64_t x)
{
    std::uint32_t k = 0;
    while ((std::uint64_t{1} << k) < x)
        ++k;
    return k;
}

// Levels of halving splits below a node of n primitives until every leaf fits: the depth a median split
// subtree adds. A split at depth d is allowed only if d + 1 + levels(larger child) <= kMaxDepth; halving
// reduces levels by exactly one, so a node created under this rule can always be finished by halving.
std::uint32_t levels_needed(std::uint32_t n, std::uint32_t max_leaf)
{
    if (n <= max_leaf)
        return 0;
    return ceil_log2((std::uint64_t{n} + max_leaf - 1) / max_leaf);
}

Split find_sah_split(const PrimRef* refs, std::uint32_t n, const Binner& binner)
{
    const int bins = binner.bins;
    std::array<std::array<Bin, kMaxBins>, 3> bin_data;
    for (int a = 0; a < 3; ++a)
        std::fill_n(bin_data[a].begin(), bins, Bin{});

    const bool active[3] = {binner.scale[0] > 0.0, binner.scale[1] > 0.0, binner.scale[2] > 0.0};
    for (std::uint32_t i = 0; i < n; ++i) {
        const PrimRef& r = refs[i];
        for (int a = 0; a < 3; ++a) {
            if (!active[a])
                continue;
            Bin& b = bin_data[a][binner.bin(r.centroid, a)];
            b.bounds.lo = glm::min(b.bounds.lo, r.lo);
            b.bounds.hi = glm::max(b.bounds.hi, r.hi);
            ++b.count;
        }
    }

    Split best;
    std::array<double, kMaxBins> right_area;
    std::array<std::uint32_t, kMaxBins> right_count;
    for (int a = 0; a < 3; ++a) {
        if (!active[a])
            continue;
        const auto& bd = bin_data[a];
        Box acc;
        std::uint32_t count = 0;
        for (int i = bins - 1; i > 0; --i) {
            acc.grow(bd[i].bounds);
            count += bd[i].count;
            right_area[i] = count ? area(acc) : 0.0;
            right_count[i] = count;
        }
        acc = Box{};
        count = 0;
        for (int i = 0; i < bins - 1; ++i) {
            acc.grow(bd[i].bounds);
            count += bd[i].count;
            if (count == 0 || right_count[i + 1] == 0)
                continue;
            const double cost = area(acc) * count + right_area[i + 1] * right_count[i + 1];
            if (better(cost, count, n, best))
                best = Split{a, i + 1, cost, count};
        }
    }
    return best;
}

// Nodes this small are split by a full sweep over the sorted centroids instead of by bins: exact SAH costs
// less here than clearing and sweeping 3 x bins empty bins, and most nodes of a tree are this small.
constexpr std::uint32_t kSweepMax = 16;

// Exact SAH sweep (MacDonald and Booth 1990) along each axis. On success, order receives the winning axis'
// sorted order (positions relative to refs), whose first split.left_count entries go left.
Split find_sweep_split(const PrimRef* refs, std::uint32_t n, std::array<std::uint32_t, kSweepMax>& order)
{
    Split best;
    std::array<std::uint32_t, kSweepMax> sorted;
    std::array<double, kSweepMax> right_area;
    for (int a = 0; a < 3; ++a) {
        for (std::uint32_t i = 0; i < n; ++i) { // insertion sort: n is tiny
            std::uint32_t j = i;
            while (j > 0 && refs[sorted[j - 1]].centroid[a] > refs[i].centroid[a]) {
                sorted[j] = sorted[j - 1];
                --j;
            }
            sorted[j] = i;
        }
        Box acc;
        for (std::uint32_t i = n - 1; i > 0; --i) {
            acc.grow(Box{refs[sorted[i]].lo, refs[sorted[i]].hi});
            right_area[i] = area(acc);
        }
        acc = Box{};
        for (std::uint32_t i = 0; i + 1 < n; ++i) {
            acc.grow(Box{refs[sorted[i]].lo, refs[sorted[i]].hi});
            const double cost = area(acc) * (i + 1) + right_area[i + 1] * (n - i - 1);
            if (better(cost, i + 1, n, best)) {
                best = Split{a, int(i + 1), cost, i + 1};
                order = sorted;
            }
        }
    }
    return best;
}

// Partitions refs[begin, end) in place and accumulates both children's bounds on the way, so that
// children need no separate bounding pass.
template <class GoesLeft>
std::uint32_t partition(std::vector<PrimRef>& refs, std::uint32_t begin, std::uint32_t end, GoesLeft goes_left,
                        Task& left, Task& right)
{
    std::uint32_t i = begin;
    std::uint32_t j = end;
    for (;;) {
        while (i < j && goes_left(refs[i])) {
            left.bounds.lo = glm::min(left.bounds.lo, refs[i].lo);
            left.bounds.hi = glm::max(left.bounds.hi, refs[i].hi);
            left.centroids.grow(refs[i].centroid);
            ++i;
        }
        while (i < j && !goes_left(refs[j - 1])) {
            --j;
            right.bounds.lo = glm::min(right.bounds.lo, refs[j].lo);
            right.bounds.hi = glm::max(right.bounds.hi, refs[j].hi);
            right.centroids.grow(refs[j].centroid);
        }
        if (i >= j)
            break;
        std::swap(refs[i], refs[j - 1]); // now refs[i] goes left and refs[j - 1] right; the loops take them
    }
    return i;
}

void bound_range(const std::vector<PrimRef>& refs, Task& t)
{
    for (std::uint32_t i = t.begin; i < t.end; ++i) {
        t.bounds.lo = glm::min(t.bounds.lo, refs[i].lo);
        t.bounds.hi = glm::max(t.bounds.hi, refs[i].hi);
        t.centroids.grow(refs[i].centroid);
    }
}

bool finite(const glm::vec3& v)
{
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

struct Settings {
    int bins;
    std::uint32_t max_leaf;
    double traversal_cost;
    double triangle_cost;
    unsigned threads; // >= 1
};

// A subtree left for later: the placeholder node standing for it, and the task that builds it.
struct Deferred {
    std::uint32_t node;
    Task task;
    std::vector<gpu::BvhNode> nodes; // the subtree, with indices relative to its own root
};

// Builds the subtree of `root` into nodes (indices relative to nodes' start). With `deferred` given, tasks
// of at most defer_size primitives become placeholder nodes recorded there instead of being expanded.
void build_subtree(std::vector<PrimRef>& refs, const Task& root, const Settings& settings,
                   std::vector<gpu::BvhNode>& nodes, std::uint32_t defer_size, std::vector<Deferred>* deferred)
{
    const std::uint32_t max_leaf = settings.max_leaf;
    std::vector<Task> stack;
    stack.push_back(root);
    while (!stack.empty()) {
        Task task = stack.back();
        stack.pop_back();

        const std::uint32_t index = std::uint32_t(nodes.size());
        nodes.push_back(gpu::BvhNode{task.bounds.lo, 0u, task.bounds.hi, 0u});
        if (task.parent != kNoParent)
            nodes[task.parent].first = index;

        const std::uint32_t n = task.end - task.begin;
        if (deferred && n <= defer_size) {
            Deferred later{index, task, {}};
            later.task.parent = kNoParent; // its root is node 0 of its own array; splice links it
            deferred->push_back(std::move(later));
            continue;
        }
        auto make_leaf = [&] {
            nodes[index].first = task.begin;
            nodes[index].count = n;
        };
        if (n == 1 || task.depth >= kMaxDepth) { // the depth rule guarantees n <= max_leaf here
            make_leaf();
            continue;
        }

        const bool sweep = n <= kSweepMax;
        const Binner binner(task.centroids, settings.bins);
        std::array<std::uint32_t, kSweepMax> sweep_order;
        Split split;
        if (sweep)
            split = find_sweep_split(refs.data() + task.begin, n, sweep_order);
        else if (binner.scale[0] > 0.0 || binner.scale[1] > 0.0 || binner.scale[2] > 0.0)
            split = find_sah_split(refs.data() + task.begin, n, binner);

        if (n <= max_leaf) {
            // Leaf versus split, both in units of area(node) x cost (MacDonald and Booth 1990).
            const double node_area = area(task.bounds);
            const double leaf = settings.triangle_cost * n * node_area;
            const double inner = settings.traversal_cost * node_area + settings.triangle_cost * split.cost;
            if (split.axis < 0 || leaf <= inner) {
                make_leaf();
                continue;
            }
        }

        Task left{task.begin, 0, task.depth + 1, kNoParent, Box{}, Box{}};
        Task right{0, task.end, task.depth + 1, index, Box{}, Box{}};
        bool use_sah = split.axis >= 0;
        if (use_sah) {
            const std::uint32_t larger = std::max(split.left_count, n - split.left_count);
            use_sah = task.depth + 1 + levels_needed(larger, max_leaf) <= kMaxDepth;
        }
        if (use_sah && sweep) {
            std::array<PrimRef, kSweepMax> sorted;
            for (std::uint32_t i = 0; i < n; ++i)
                sorted[i] = refs[task.begin + sweep_order[i]];
            std::copy_n(sorted.begin(), n, refs.begin() + task.begin);
            left.end = task.begin + split.left_count;
            right.begin = left.end;
            bound_range(refs, left);
            bound_range(refs, right);
        } else if (use_sah) {
            const int axis = split.axis;
            const int bin = split.bin;
            const std::uint32_t mid = partition(
                refs, task.begin, task.end, [&](const PrimRef& r) { return binner.bin(r.centroid, axis) < bin; },
                left, right);
            left.end = mid;
            right.begin = mid;
        } else {
            // Object median on the longest centroid axis; with all centroids equal any halving is as good.
            const std::uint32_t mid = task.begin + n / 2;
            const glm::vec3 extent = task.centroids.hi - task.centroids.lo;
            if (extent.x > 0.0f || extent.y > 0.0f || extent.z > 0.0f) {
                const int axis = extent.x >= extent.y ? (extent.x >= extent.z ? 0 : 2) : (extent.y >= extent.z ? 1 : 2);
                std::nth_element(refs.begin() + task.begin, refs.begin() + mid, refs.begin() + task.end,
                                 [axis](const PrimRef& a, const PrimRef& b) { return a.centroid[axis] < b.centroid[axis]; });
            }
            left.end = mid;
            right.begin = mid;
            bound_range(refs, left);
            bound_range(refs, right);
        }
        stack.push_back(right);
        stack.push_back(left); // popped next, so it becomes node index + 1
    }
}

// Builds the deferred subtrees on settings.threads threads. They own disjoint ranges of refs, so they partition
// it concurrently without locks; the result does not depend on the thread count or scheduling.
void build_deferred(std::vector<PrimRef>& refs, const Settings& settings, std::vector<Deferred>& deferred)
{
    std::atomic<std::size_t> next{0};
    auto work = [&] {
        for (std::size_t i; (i = next.fetch_add(1)) < deferred.size();)
            build_subtree(refs, deferred[i].task, settings, deferred[i].nodes, 0, nullptr);
    };
    const unsigned helpers = settings.threads - 1;
    std::vector<std::thread> threads;
    try {
        for (unsigned t = 0; t < helpers; ++t)
            threads.emplace_back(work);
    } catch (const std::system_error&) {
        // Fewer threads than asked for: the ones running, this one included, share all the work.
    }
    work();
    for (std::thread& t : threads)
        t.join();
}

// Replaces each placeholder of the top tree by its subtree. Both are depth first and a placeholder is a
// single node, so splicing the subtrees in place keeps the whole array depth first; only indices shift.
std::vector<gpu::BvhNode> splice(const std::vector<gpu::BvhNode>& top, std::vector<Deferred>& deferred)
{
    std::sort(deferred.begin(), deferred.end(), [](const Deferred& a, const Deferred& b) { return a.node < b.node; });
    std::vector<std::uint32_t> final_index(top.size());
    std::uint32_t shift = 0;
    std::size_t d = 0;
    for (std::uint32_t i = 0; i < top.size(); ++i) {
        final_index[i] = i + shift;
        if (d < deferred.size() && deferred[d].node == i)
            shift += std::uint32_t(deferred[d++].nodes.size()) - 1;
    }
    std::vector<gpu::BvhNode> nodes(top.size() + shift);
    d = 0;
    for (std::uint32_t i = 0; i < top.size(); ++i) {
        const std::uint32_t base = final_index[i];
        if (d < deferred.size() && deferred[d].node == i) {
            for (std::size_t k = 0; k < deferred[d].nodes.size(); ++k) {
                gpu::BvhNode node = deferred[d].nodes[k];
                if (node.count == 0)
                    node.first += base;
                nodes[base + k] = node;
            }
            std::vector<gpu::BvhNode>().swap(deferred[d++].nodes);
        } else {
            gpu::BvhNode node = top[i];
            if (node.count == 0) // a leaf (possible with a very large max_leaf_size) keeps its slot offset
                node.first = final_index[node.first];
            nodes[base] = node;
        }
    }
    return nodes;
}

} // namespace

std::vector<PrimitiveBox> triangle_boxes(std::span<const glm::vec3> positions)
{
    const std::size_t triangle_count = positions.size() / 3;
    std::vector<PrimitiveBox> boxes(triangle_count);
    for (std::size_t t = 0; t < triangle_count; ++t) {
        const glm::vec3& a = positions[3 * t];
        const glm::vec3& b = positions[3 * t + 1];
        const glm::vec3& c = positions[3 * t + 2];
        // glm::min and max can drop a NaN, so the check comes first.
        if (!finite(a) || !finite(b) || !finite(c))
            boxes[t] = PrimitiveBox{glm::vec3(kInf), glm::vec3(kInf)};
        else
            boxes[t] = PrimitiveBox{glm::min(a, glm::min(b, c)), glm::max(a, glm::max(b, c))};
    }
    return boxes;
}

Bvh build_bvh(std::span<const glm::vec3> positions, const BvhBuildOptions& options)
{
    const std::vector<PrimitiveBox> boxes = triangle_boxes(positions);
    return build_bvh(std::span<const PrimitiveBox>(boxes), options);
}

Bvh build_bvh(std::span<const PrimitiveBox> boxes, const BvhBuildOptions& options)
{
    const unsigned all_threads = std::min(std::max(std::thread::hardware_concurrency(), 1u), 16u);
    const Settings settings{std::clamp(options.bins, 2, kMaxBins), std::uint32_t(std::max(options.max_leaf_size, 1)),
                            options.traversal_cost, options.triangle_cost,
                            options.threads > 0 ? std::min(unsigned(options.threads), 16u) : all_threads};

    // Primitives with a non-finite bound are left out: they cannot be hit (the watertight test yields NaN
    // or no hit) and their bounds would poison every box above them.
    std::vector<PrimRef> refs;
    refs.reserve(boxes.size());
    Task root{0, 0, 1, kNoParent, Box{}, Box{}};
    for (std::size_t t = 0; t < boxes.size(); ++t) {
        if (!finite(boxes[t].lo) || !finite(boxes[t].hi))
            continue;
        PrimRef r;
        r.lo = boxes[t].lo;
        r.hi = boxes[t].hi;
        r.id = std::uint32_t(t);
        r.centroid = r.lo * 0.5f + r.hi * 0.5f;
        root.bounds.grow(Box{r.lo, r.hi});
        root.centroids.grow(r.centroid);
        refs.push_back(r);
    }

    Bvh bvh;
    if (refs.empty()) {
        bvh.nodes.push_back(gpu::BvhNode{glm::vec3(0.0f), 0u, glm::vec3(0.0f), 0u});
        return bvh;
    }
    root.end = std::uint32_t(refs.size());

    // Large inputs: build the top levels here, then the subtrees below them in parallel. Subtrees of at
    // most 1/32 of the input give enough pieces to balance uneven SAH splits across threads.
    const std::uint32_t n = root.end;
    if (n >= kParallelMin && settings.threads > 1) {
        std::vector<gpu::BvhNode> top;
        std::vector<Deferred> deferred;
        build_subtree(refs, root, settings, top, n / 32, &deferred);
        build_deferred(refs, settings, deferred);
        bvh.nodes = splice(top, deferred);
    } else {
        bvh.nodes.reserve(n);
        build_subtree(refs, root, settings, bvh.nodes, 0, nullptr);
    }

    bvh.prim_order.resize(refs.size());
    for (std::size_t i = 0; i < refs.size(); ++i)
        bvh.prim_order[i] = refs[i].id;
    return bvh;
}

} // namespace rs
