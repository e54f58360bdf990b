// The binned builder against the full-sweep reference (BvhBuilder::full_sweep): the reference really finds
// the exact SAH split, the binned build's SAH cost stays within 5% of it on generated meshes, both give valid
// trees, and a multi-threaded binned build gives exactly the single-threaded tree.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "bench/bench_scenes.h"
#include "bvh/bvh.h"

namespace rs {
namespace {

using Soup = std::vector<glm::vec3>; // three vertices per triangle

double area(glm::vec3 lo, glm::vec3 hi)
{
    const glm::dvec3 d = glm::dvec3(hi) - glm::dvec3(lo);
    return 2.0 * (d.x * d.y + d.y * d.z + d.z * d.x);
}

// Every finite triangle in exactly one leaf slot, depth-first order with the first child adjacent, children
// inside their parent, leaf boxes equal to their triangles' bounds, leaf sizes and depth within bounds.
void expect_valid(const Bvh& bvh, const Soup& soup, std::uint32_t max_leaf, std::uint32_t max_depth)
{
    const std::size_t n = soup.size() / 3;
    std::vector<int> seen(n, 0);
    for (std::uint32_t id : bvh.prim_order) {
        ASSERT_LT(id, n);
        ++seen[id];
    }
    for (std::size_t t = 0; t < n; ++t) {
        bool finite = true;
        for (int k = 0; k < 3; ++k)
            finite = finite && std::isfinite(soup[3 * t + k].x) && std::isfinite(soup[3 * t + k].y) && std::isfinite(soup[3 * t + k].z);
        ASSERT_EQ(seen[t], finite ? 1 : 0) << "triangle " << t;
    }
    ASSERT_FALSE(bvh.nodes.empty());
    if (bvh.prim_order.empty())
        return;
    std::vector<int> slot_uses(bvh.prim_order.size(), 0);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> stack{{0u, 1u}};
    std::uint32_t expected = 0;
    while (!stack.empty()) {
        const auto [index, depth] = stack.back();
        stack.pop_back();
        ASSERT_EQ(index, expected++) << "not depth-first";
        ASSERT_LE(depth, max_depth);
        const gpu::BvhNode& node = bvh.nodes[index];
        if (node.count > 0) {
            ASSERT_LE(node.count, max_leaf);
            ASSERT_LE(std::size_t{node.first} + node.count, bvh.prim_order.size());
            glm::vec3 lo(std::numeric_limits<float>::infinity()), hi(-std::numeric_limits<float>::infinity());
            for (std::uint32_t s = node.first; s < node.first + node.count; ++s) {
                ++slot_uses[s];
                for (int k = 0; k < 3; ++k) {
                    lo = glm::min(lo, soup[3 * bvh.prim_order[s] + k]);
                    hi = glm::max(hi, soup[3 * bvh.prim_order[s] + k]);
                }
            }
            ASSERT_EQ(lo, node.bounds_min) << "leaf " << index;
            ASSERT_EQ(hi, node.bounds_max) << "leaf " << index;
            continue;
        }
        ASSERT_GT(node.first, index + 1);
        ASSERT_LT(node.first, bvh.nodes.size());
        for (std::uint32_t child : {index + 1, node.first}) {
            const gpu::BvhNode& c = bvh.nodes[child];
            ASSERT_TRUE(glm::all(glm::greaterThanEqual(c.bounds_min, node.bounds_min)));
            ASSERT_TRUE(glm::all(glm::lessThanEqual(c.bounds_max, node.bounds_max)));
        }
        stack.push_back({node.first, depth + 1});
        stack.push_back({index + 1, depth + 1});
    }
    EXPECT_EQ(expected, bvh.nodes.size()) << "unreachable nodes";
    for (std::size_t s = 0; s < slot_uses.size(); ++s)
        ASSERT_EQ(slot_uses[s], 1) << "leaf slot " << s;
}

// Small random triangles (sizes spread over two orders of magnitude) plus long slivers, in a box.
Soup random_soup(std::size_t n, std::uint32_t seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> pos(-1.0f, 1.0f), unit(0.0f, 1.0f);
    Soup soup;
    for (std::size_t i = 0; i < n; ++i) {
        const glm::vec3 c(pos(rng), 0.3f * pos(rng), pos(rng));
        const float size = unit(rng) < 0.1f ? 0.5f : 0.005f + 0.05f * unit(rng);
        for (int k = 0; k < 3; ++k)
            soup.push_back(c + size * glm::vec3(pos(rng), pos(rng), pos(rng)));
    }
    return soup;
}

BvhBuildOptions full_sweep()
{
    BvhBuildOptions o;
    o.builder = BvhBuilder::full_sweep;
    return o;
}

TEST(BvhQuality, FullSweepFindsTheExactBestRootSplit)
{
    // Brute force over every axis and every split of the centroids sorted along it must not beat the
    // reference's root split (same cost formula: area(child) x count(child)).
    const Soup soup = random_soup(300, 5);
    const Bvh bvh = build_bvh(soup, full_sweep());
    const std::vector<PrimitiveBox> boxes = triangle_boxes(soup);
    double best = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        std::vector<PrimitiveBox> sorted = boxes;
        std::sort(sorted.begin(), sorted.end(), [a](const PrimitiveBox& x, const PrimitiveBox& y) {
            return (x.lo[a] * 0.5f + x.hi[a] * 0.5f) < (y.lo[a] * 0.5f + y.hi[a] * 0.5f);
        });
        for (std::size_t k = 1; k < sorted.size(); ++k) {
            glm::vec3 llo(INFINITY), lhi(-INFINITY), rlo(INFINITY), rhi(-INFINITY);
            for (std::size_t i = 0; i < sorted.size(); ++i) {
                glm::vec3& lo = i < k ? llo : rlo;
                glm::vec3& hi = i < k ? lhi : rhi;
                lo = glm::min(lo, sorted[i].lo);
                hi = glm::max(hi, sorted[i].hi);
            }
            best = std::min(best, area(llo, lhi) * double(k) + area(rlo, rhi) * double(sorted.size() - k));
        }
    }
    ASSERT_EQ(bvh.nodes[0].count, 0u);
    const gpu::BvhNode& left = bvh.nodes[1];
    const gpu::BvhNode& right = bvh.nodes[bvh.nodes[0].first];
    auto size = [&](std::uint32_t node) { // primitives under a node
        std::uint32_t total = 0;
        std::vector<std::uint32_t> stack{node};
        while (!stack.empty()) {
            const gpu::BvhNode& n = bvh.nodes[stack.back()];
            const std::uint32_t i = stack.back();
            stack.pop_back();
            if (n.count > 0)
                total += n.count;
            else
                stack.insert(stack.end(), {i + 1, n.first});
        }
        return total;
    };
    const double root_split = area(left.bounds_min, left.bounds_max) * size(1) +
                              area(right.bounds_min, right.bounds_max) * size(bvh.nodes[0].first);
    EXPECT_NEAR(root_split, best, 1e-9 * best);
    // And a binned build with two bins cannot do better than the exact sweep at its root.
    BvhBuildOptions two_bins;
    two_bins.bins = 2;
    const Bvh coarse = build_bvh(soup, two_bins);
    EXPECT_GE(bvh_stats(coarse).sah_cost, bvh_stats(bvh).sah_cost * 0.999);
}

// The lowest SAH cost, area(left) x count(left) + area(right) x count(right), over every axis and every
// split of the triangles' centroids sorted along it: the splits an exact sweep considers, by brute force.
double best_centroid_split_cost(const Soup& soup)
{
    const std::vector<PrimitiveBox> boxes = triangle_boxes(soup);
    const std::size_t n = boxes.size();
    double best = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        std::vector<PrimitiveBox> sorted = boxes;
        std::stable_sort(sorted.begin(), sorted.end(), [a](const PrimitiveBox& x, const PrimitiveBox& y) {
            return (x.lo[a] * 0.5f + x.hi[a] * 0.5f) < (y.lo[a] * 0.5f + y.hi[a] * 0.5f);
        });
        for (std::size_t k = 1; k < n; ++k) {
            glm::vec3 llo(INFINITY), lhi(-INFINITY), rlo(INFINITY), rhi(-INFINITY);
            for (std::size_t i = 0; i < n; ++i) {
                (i < k ? llo : rlo) = glm::min(i < k ? llo : rlo, sorted[i].lo);
                (i < k ? lhi : rhi) = glm::max(i < k ? lhi : rhi, sorted[i].hi);
            }
            best = std::min(best, area(llo, lhi) * double(k) + area(rlo, rhi) * double(n - k));
        }
    }
    return best;
}

TEST(BvhQuality, SmallNodesTakeTheExactBestSplit)
{
    // Nodes of at most 16 triangles are split by an exact sweep over centroids sorted along each axis
    // (build_small): at a root of 9-16 triangles (more than a leaf holds, so it must split) the binned
    // build's split costs what brute force over every axis and every split of the sorted centroids finds
    // (float areas there, hence the tolerance). Some soups repeat triangles, so that centroids tie.
    std::mt19937 rng(21);
    std::uniform_real_distribution<float> pos(-1.0f, 1.0f);
    for (int round = 0; round < 40; ++round) {
        const std::size_t n = 9 + round % 8;
        Soup soup;
        for (std::size_t t = 0; t < n; ++t) {
            if (round % 3 == 0 && t % 3 == 2) { // a copy of the previous triangle
                soup.insert(soup.end(), soup.end() - 3, soup.end());
                continue;
            }
            const glm::vec3 c(pos(rng), pos(rng), pos(rng));
            for (int k = 0; k < 3; ++k)
                soup.push_back(c + 0.2f * glm::vec3(pos(rng), pos(rng), pos(rng)));
        }
        SCOPED_TRACE(round);
        const double best = best_centroid_split_cost(soup);
        const Bvh bvh = build_bvh(soup);
        expect_valid(bvh, soup, 8, gpu::RS_BVH_STACK_SIZE);
        ASSERT_EQ(bvh.nodes[0].count, 0u);
        auto count_under = [&](std::uint32_t node) {
            std::uint32_t total = 0;
            std::vector<std::uint32_t> stack{node};
            while (!stack.empty()) {
                const std::uint32_t i = stack.back();
                stack.pop_back();
                if (bvh.nodes[i].count > 0)
                    total += bvh.nodes[i].count;
                else
                    stack.insert(stack.end(), {i + 1, bvh.nodes[i].first});
            }
            return total;
        };
        const gpu::BvhNode& left = bvh.nodes[1];
        const gpu::BvhNode& right = bvh.nodes[bvh.nodes[0].first];
        const double root_split = area(left.bounds_min, left.bounds_max) * count_under(1) +
                                  area(right.bounds_min, right.bounds_max) * count_under(bvh.nodes[0].first);
        EXPECT_NEAR(root_split, best, 1e-5 * best);
    }
}

// A node that a leaf may hold (at most max_leaf_size triangles) becomes a leaf exactly when the leaf's
// cost, count x area, is at most traversal_cost x area plus the best split's cost (MacDonald and Booth
// 1990), whether the builder sweeps it or sees without a sweep that the leaf must win. Clusters of 2-8
// triangles from overlapping to far apart take both sides; the margin leaves out near-ties, where float and
// double areas may decide differently.
TEST(BvhQuality, SmallNodesBecomeLeavesExactlyWhenTheLeafCostsLess)
{
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> pos(-1.0f, 1.0f);
    const BvhBuildOptions options;
    int leaves = 0, splits = 0;
    for (int round = 0; round < 400; ++round) {
        const std::size_t n = 2 + round % 7;
        const float spread = 0.02f + 0.1f * float(round % 23); // of the triangles' centres, against size 0.2
        Soup soup;
        for (std::size_t t = 0; t < n; ++t) {
            const glm::vec3 c = spread * glm::vec3(pos(rng), pos(rng), pos(rng));
            for (int k = 0; k < 3; ++k)
                soup.push_back(c + 0.1f * glm::vec3(pos(rng), pos(rng), pos(rng)));
        }
        const std::vector<PrimitiveBox> boxes = triangle_boxes(soup);
        glm::vec3 lo(INFINITY), hi(-INFINITY);
        for (const PrimitiveBox& b : boxes)
            lo = glm::min(lo, b.lo), hi = glm::max(hi, b.hi);
        const double node = area(lo, hi);
        const double leaf = options.triangle_cost * double(n) * node;
        const double inner = options.traversal_cost * node + options.triangle_cost * best_centroid_split_cost(soup);
        if (std::abs(leaf - inner) < 1e-4 * leaf)
            continue;
        SCOPED_TRACE(::testing::Message() << "round " << round << ", " << n << " triangles, leaf " << leaf
                                          << ", split " << inner);
        const Bvh bvh = build_bvh(soup, options);
        expect_valid(bvh, soup, std::uint32_t(options.max_leaf_size), gpu::RS_BVH_STACK_SIZE);
        EXPECT_EQ(bvh.nodes[0].count > 0, leaf < inner);
        (leaf < inner ? leaves : splits) += 1;
    }
    // Both outcomes were checked, many times each.
    EXPECT_GT(leaves, 50);
    EXPECT_GT(splits, 50);
}

TEST(BvhQuality, BinnedSahIsWithinFivePercentOfFullSweep)
{
    for (bench::Generator g : {bench::Generator::displaced_sphere, bench::Generator::random_triangles, bench::Generator::box_city}) {
        const bench::BenchScene scene = bench::generate_scene(g, 30000, 3);
        SCOPED_TRACE(scene.name);
        const Bvh binned = build_bvh(scene.positions);
        const Bvh reference = build_bvh(scene.positions, full_sweep());
        expect_valid(reference, scene.positions, 8, gpu::RS_BVH_STACK_SIZE);
        const double binned_cost = bvh_stats(binned).sah_cost;
        const double reference_cost = bvh_stats(reference).sah_cost;
        EXPECT_LE(binned_cost, 1.05 * reference_cost);
        // Both greedy top-down builds; the binned one is not expected to beat the exact sweep by much.
        EXPECT_GE(binned_cost, 0.97 * reference_cost);
    }
    const Soup soup = random_soup(30000, 9);
    EXPECT_LE(bvh_stats(build_bvh(soup)).sah_cost, 1.05 * bvh_stats(build_bvh(soup, full_sweep())).sah_cost);
}

TEST(BvhQuality, FullSweepKeepsTheContract)
{
    // Non-finite triangles left out, max_leaf_size and max_depth respected, the empty placeholder tree.
    Soup soup = random_soup(5000, 11);
    for (std::size_t t = 7; t < soup.size() / 3; t += 101)
        soup[3 * t + 1].y = std::numeric_limits<float>::quiet_NaN();
    for (int max_leaf : {1, 4, 16}) {
        BvhBuildOptions o = full_sweep();
        o.max_leaf_size = max_leaf;
        o.max_depth = 16;
        SCOPED_TRACE(max_leaf);
        expect_valid(build_bvh(soup, o), soup, std::uint32_t(max_leaf), 16);
    }
    const Bvh empty = build_bvh(Soup{}, full_sweep());
    ASSERT_EQ(empty.nodes.size(), 1u);
    EXPECT_EQ(empty.nodes[0].count, 0u);
    EXPECT_TRUE(empty.prim_order.empty());
    BvhBuildOptions too_shallow = full_sweep();
    too_shallow.max_leaf_size = 1;
    too_shallow.max_depth = 4; // 5000 triangles need 14 levels of leaves of one
    EXPECT_THROW(build_bvh(soup, too_shallow), std::length_error);
}

TEST(BvhQuality, MultiThreadedBuildIsTheSingleThreadedTree)
{
    // Large enough for the parallel paths: primitive records made in chunks, the top nodes partitioned in
    // chunks and binned on all threads, subtrees in parallel. `holes` leaves out non-finite triangles
    // unevenly (scattered, and one run of 20000 inside one chunk), so that the chunks of records are closed
    // up by different amounts.
    const bench::BenchScene city = bench::generate_scene(bench::Generator::box_city, 150000, 2);
    const Soup soup = random_soup(150000, 13);
    Soup holes = random_soup(150000, 17);
    for (std::size_t t = 7; t < holes.size() / 3; t += 101)
        holes[3 * t + 2].z = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t t = 30000; t < 50000; ++t)
        holes[3 * t].x = std::numeric_limits<float>::infinity();
    for (const Soup* input : {&city.positions, &soup, static_cast<const Soup*>(&holes)}) {
        BvhBuildOptions one;
        one.threads = 1;
        const Bvh reference = build_bvh(*input, one);
        expect_valid(reference, *input, 8, gpu::RS_BVH_STACK_SIZE);
        for (int threads : {2, 3, 8}) {
            SCOPED_TRACE(threads);
            BvhBuildOptions o;
            o.threads = threads;
            const Bvh bvh = build_bvh(*input, o);
            expect_valid(bvh, *input, 8, gpu::RS_BVH_STACK_SIZE);
            ASSERT_EQ(bvh.nodes.size(), reference.nodes.size());
            EXPECT_EQ(std::memcmp(bvh.nodes.data(), reference.nodes.data(), bvh.nodes.size() * sizeof(gpu::BvhNode)), 0);
            EXPECT_EQ(bvh.prim_order, reference.prim_order);
        }
    }
}

TEST(BvhQuality, BinnedSweepKeepsTheTieRuleAcrossEmptyBins)
{
    // Three equal clusters of 20 triangles at x = 0, 16 and 32, all centroids sharing y and z, so that the
    // root (60 triangles: binned, 24 bins) splits along x and 21 of its 24 bins are empty. All coordinates
    // are multiples of 1/256, so the clusters are exact translates and the splits {A | B C} and {A B | C}
    // cost exactly the same and are equally balanced: the tie rule takes the first found, {A | B C}, as a
    // sweep over every bin boundary would (the sweep skips the boundaries after empty bins).
    Soup soup;
    for (int k = 0; k < 3; ++k)
        for (int t = 0; t < 20; ++t) {
            const float x = 16.0f * float(k) + float(t) / 256.0f;
            soup.push_back({x, 0.0f, 0.0f});
            soup.push_back({x + 1.0f / 64.0f, 1.0f / 64.0f, 0.0f});
            soup.push_back({x, 0.0f, 1.0f / 64.0f});
        }
    for (int threads : {1, 2}) {
        BvhBuildOptions o;
        o.threads = threads;
        const Bvh bvh = build_bvh(soup, o);
        expect_valid(bvh, soup, 8, gpu::RS_BVH_STACK_SIZE);
        ASSERT_EQ(bvh.nodes[0].count, 0u);
        const gpu::BvhNode& left = bvh.nodes[1];
        const gpu::BvhNode& right = bvh.nodes[bvh.nodes[0].first];
        EXPECT_EQ(left.bounds_min.x, 0.0f);
        EXPECT_LT(left.bounds_max.x, 1.0f);   // cluster A alone
        EXPECT_EQ(right.bounds_min.x, 16.0f); // clusters B and C
        EXPECT_GT(right.bounds_max.x, 32.0f);
    }
}

} // namespace
} // namespace rs
