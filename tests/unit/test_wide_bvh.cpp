// The 4-wide BVH the GPU walks (bvh/wide_bvh.h, shaders/shared/layout.h WideBvhNode): that collapsing the
// binary tree keeps every leaf once with its box, that the stack bound it reports is the real one and holds,
// and that the GPU's loop run on the CPU (bvh/wide_traversal.h) finds exactly the hits of a brute-force loop.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/bench_scenes.h"
#include "bvh/bvh.h"
#include "bvh/wide_bvh.h"
#include "bvh/wide_traversal.h"
#include "packed/device_bvh.h"
#include "support/brute_force_trace.h"
#include "support/instanced_scene.h"

namespace rs {
namespace {

const std::uint32_t kRoot = 0;

WideBvh widen_one(const Bvh& bvh) { return widen_bvh(bvh.nodes, std::span<const std::uint32_t>(&kRoot, 1)); }
WideBvh one_thread_collapse(const Bvh& bvh)
{
    return widen_bvh(bvh.nodes, std::span<const std::uint32_t>(&kRoot, 1), BvhBuildOptions{}.wide_node_cost, 1);
}

bool is_leaf_word(std::uint32_t word) { return word != gpu::RS_WIDE_EMPTY && (word & gpu::RS_WIDE_LEAF) != 0; }
std::uint32_t leaf_first(std::uint32_t word) { return word & gpu::RS_WIDE_LEAF_FIRST_MASK; }
std::uint32_t leaf_count(std::uint32_t word) { return ((word & ~gpu::RS_WIDE_LEAF) >> gpu::RS_WIDE_LEAF_COUNT_SHIFT) + 1; }

struct Box {
    glm::vec3 lo, hi;
};
Box child_box(const gpu::WideBvhNode& n, int s)
{
    return {{n.lo_x[s], n.lo_y[s], n.lo_z[s]}, {n.hi_x[s], n.hi_y[s], n.hi_z[s]}};
}
bool inside(const Box& inner, const Box& outer)
{
    return glm::all(glm::greaterThanEqual(inner.lo, outer.lo)) && glm::all(glm::lessThanEqual(inner.hi, outer.hi));
}

// Walks the wide tree below `root` (an explicit stack), recording each leaf word with the box its parent
// gives it, and checking that every inner child's box holds its own children's boxes.
struct Walk {
    std::vector<std::pair<std::uint32_t, Box>> leaves;
    std::size_t inner_nodes = 0;
    std::size_t children = 0;
    std::uint32_t max_pushes = 0; // the most entries any root-to-node path pushes: sum of (children - 1)
};
Walk walk(const std::vector<gpu::WideBvhNode>& nodes, std::uint32_t root)
{
    Walk w;
    struct Item {
        std::uint32_t node;
        Box box;
        std::uint32_t pushes;
        bool has_box;
    };
    std::vector<Item> stack{{root, {}, 0, false}};
    while (!stack.empty()) {
        const Item item = stack.back();
        stack.pop_back();
        const gpu::WideBvhNode& n = nodes.at(item.node);
        ++w.inner_nodes;
        std::uint32_t used = 0;
        for (int s = 0; s < 4; ++s)
            used += n.child[s] != gpu::RS_WIDE_EMPTY;
        w.children += used;
        const std::uint32_t pushes = item.pushes + (used > 0 ? used - 1 : 0);
        w.max_pushes = std::max(w.max_pushes, pushes);
        for (int s = 0; s < 4; ++s) {
            const std::uint32_t c = n.child[s];
            if (c == gpu::RS_WIDE_EMPTY)
                continue;
            const Box box = child_box(n, s);
            if (item.has_box) {
                EXPECT_TRUE(inside(box, item.box)) << "child " << s << " of wide node " << item.node;
            }
            if (is_leaf_word(c))
                w.leaves.push_back({c, box});
            else
                stack.push_back({c, box, pushes, true});
        }
    }
    return w;
}

// Every binary leaf ends up in exactly one wide leaf: itself, or merged with its neighbours into one run of
// at most RS_WIDE_LEAF_MAX_COUNT primitives whose box holds theirs.
TEST(WideBvh, EveryBinaryLeafInOneWideLeafAndFullNodes)
{
    for (const bench::Generator g : {bench::Generator::displaced_sphere, bench::Generator::random_triangles, bench::Generator::box_city}) {
        SCOPED_TRACE(bench::generator_name(g));
        const bench::BenchScene scene = bench::generate_scene(g, 20000, 7);
        const Bvh bvh = build_bvh(scene.positions);
        const WideBvh wide = widen_one(bvh);
        ASSERT_EQ(wide.roots, std::vector<std::uint32_t>{0});

        std::map<std::uint32_t, const gpu::BvhNode*> binary_leaves; // by first primitive
        for (const gpu::BvhNode& n : bvh.nodes)
            if (n.count > 0)
                binary_leaves[n.first] = &n;
        const Walk w = walk(wide.nodes, 0);
        EXPECT_EQ(w.inner_nodes, wide.nodes.size()); // every node reachable, none twice
        std::size_t primitives = 0, merged = 0;
        for (const auto& [word, box] : w.leaves) {
            const std::uint32_t first = leaf_first(word), end = first + leaf_count(word);
            EXPECT_LE(leaf_count(word), gpu::RS_WIDE_LEAF_MAX_COUNT);
            std::uint32_t at = first, parts = 0;
            while (at < end) {
                ++parts;
                const auto found = binary_leaves.find(at);
                ASSERT_NE(found, binary_leaves.end()) << "wide leaf [" << first << ", " << end << ") does not start a binary leaf at " << at;
                EXPECT_TRUE(inside({found->second->bounds_min, found->second->bounds_max}, box));
                at += found->second->count;
                binary_leaves.erase(found); // so that a leaf given twice fails above
            }
            EXPECT_EQ(at, end) << "wide leaf [" << first << ", " << end << ") ends inside a binary leaf";
            primitives += leaf_count(word);
            merged += parts > 1;
        }
        EXPECT_TRUE(binary_leaves.empty()) << binary_leaves.size() << " binary leaves in no wide leaf";
        EXPECT_GT(merged, w.leaves.size() / 20); // the 3-5-triangle binary leaves pair up often
        EXPECT_EQ(primitives, bvh.prim_order.size());
        // The SAH collapse merges small subtrees into leaves rather than leave them half-empty wide nodes:
        // well over three and a half children per node on average, against the binary tree's two.
        EXPECT_GT(double(w.children) / double(w.inner_nodes), 3.5);
        EXPECT_EQ(wide.stack_need, w.max_pushes);
        EXPECT_LE(wide.stack_need, gpu::RS_WIDE_BVH_STACK_SIZE);
    }
}

TEST(WideBvh, TraversalOnTheCpuMatchesBruteForce)
{
    const bench::BenchScene scene = bench::generate_scene(bench::Generator::random_triangles, 5000, 3);
    const Bvh bvh = build_bvh(scene.positions);
    const WideBvh wide = widen_one(bvh);
    std::vector<gpu::Triangle> triangles;
    for (std::uint32_t source : bvh.prim_order) {
        gpu::Triangle t{};
        t.v0 = scene.positions[3 * source];
        t.v1 = scene.positions[3 * source + 1];
        t.v2 = scene.positions[3 * source + 2];
        triangles.push_back(t);
    }
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    const glm::vec3 lo = bvh.nodes[0].bounds_min, hi = bvh.nodes[0].bounds_max;
    int hits = 0;
    for (int i = 0; i < 3000; ++i) {
        const glm::vec3 origin = glm::mix(lo, hi, glm::vec3(u(rng), u(rng), u(rng)) * 0.5f + 0.5f);
        const glm::vec3 direction = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(0.0f, 0.0f, 1e-3f));
        Ray ray{origin, direction, 0.0f, i % 3 == 0 ? 0.3f : std::numeric_limits<float>::infinity()};
        const std::optional<Hit> expected = test::brute_force_closest(triangles, ray);
        WideTraversalCounts counts;
        const std::optional<Hit> got = trace_wide(wide.nodes, triangles, ray, false, &counts);
        ASSERT_EQ(got.has_value(), expected.has_value()) << "ray " << i;
        EXPECT_EQ(trace_wide(wide.nodes, triangles, ray, true).has_value(), expected.has_value()) << "any-hit, ray " << i;
        if (!expected)
            continue;
        ++hits;
        EXPECT_EQ(got->t, expected->t) << "ray " << i;
        EXPECT_EQ(got->triangle, expected->triangle) << "ray " << i;
        EXPECT_LT(counts.triangles, triangles.size() / 10) << "ray " << i << " tested most triangles";
    }
    EXPECT_GT(hits, 500); // both outcomes well represented
    EXPECT_LT(hits, 2900);
}

// A binary chain 60 levels deep whose every step has a sibling two levels deep: the SAH collapse needs a
// stack of about one entry per level; the two-level collapse (widen_bvh's fallback) makes every wide node
// of exactly two binary levels and needs 3 per 2 levels, within the bound of shared/layout.h.
TEST(WideBvh, DeepChainWithinTheStackEitherWay)
{
    std::vector<gpu::BvhNode> nodes;
    std::uint32_t primitives = 0;
    const std::uint32_t per_leaf = 9; // two leaves together exceed RS_WIDE_LEAF_MAX_COUNT
    auto add = [&](float size, std::uint32_t count) {
        nodes.push_back({glm::vec3(0.0f), count > 0 ? primitives : 0u, glm::vec3(size), count});
        primitives += count;
        return std::uint32_t(nodes.size() - 1);
    };
    const int chain = 60; // binary depth 60 + 3, within RS_BVH_STACK_SIZE
    std::uint32_t previous = 0;
    float size = 1.0f;
    for (int level = 0; level < chain; ++level, size *= 0.5f) {
        if (level == chain - 1) {
            nodes[previous].first = add(size, per_leaf); // the chain ends in a leaf
            break;
        }
        const std::uint32_t self = add(size, 0); // first child: the sibling; second: the next chain node
        if (level > 0)
            nodes[previous].first = self;
        const std::uint32_t sibling = add(size, 0);
        for (int half = 0; half < 2; ++half) {
            const std::uint32_t inner = add(size, 0);
            if (half == 1)
                nodes[sibling].first = inner;
            add(size * 0.5f, per_leaf);
            nodes[inner].first = add(size * 0.5f, per_leaf);
        }
        previous = self;
    }
    for (const bool two_levels : {false, true}) {
        SCOPED_TRACE(two_levels ? "two levels" : "SAH");
        const std::span<const std::uint32_t> root(&kRoot, 1);
        const WideBvh wide = two_levels ? widen_bvh_two_levels(nodes, root) : widen_bvh(nodes, root);
        const Walk w = walk(wide.nodes, 0);
        EXPECT_EQ(wide.stack_need, w.max_pushes);
        EXPECT_LE(wide.stack_need, gpu::RS_WIDE_BVH_STACK_SIZE);
        EXPECT_GE(wide.stack_need, two_levels ? 87u : 59u); // the chain alone: 3 per 2 levels, or 1 per level
        std::uint32_t leaves = 0;
        for (const auto& [word, box] : w.leaves) {
            EXPECT_EQ(leaf_count(word), per_leaf); // nothing to merge here
            leaves += leaf_count(word);
        }
        EXPECT_EQ(leaves, primitives);
    }
}

TEST(WideBvh, EmptyTreeAndSingleLeaf)
{
    const Bvh empty = build_bvh(std::span<const glm::vec3>());
    const WideBvh e = widen_one(empty);
    ASSERT_EQ(e.nodes.size(), 1u);
    EXPECT_EQ(e.nodes[0].child, glm::uvec4(gpu::RS_WIDE_EMPTY));
    EXPECT_EQ(e.stack_need, 0u);

    const std::vector<glm::vec3> one{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    const WideBvh w = widen_one(build_bvh(one));
    ASSERT_EQ(w.nodes.size(), 1u); // a root with the single leaf as its one child
    EXPECT_TRUE(is_leaf_word(w.nodes[0].child.x));
    EXPECT_EQ(leaf_first(w.nodes[0].child.x), 0u);
    EXPECT_EQ(leaf_count(w.nodes[0].child.x), 1u);
    EXPECT_EQ(w.nodes[0].child.y, gpu::RS_WIDE_EMPTY);
}

TEST(WideBvh, LeavesOverTheWordsFieldsAreRefused)
{
    std::vector<gpu::BvhNode> big{{glm::vec3(0.0f), 0u, glm::vec3(1.0f), gpu::RS_WIDE_LEAF_MAX_COUNT + 1}};
    try {
        widen_bvh(big, std::span<const std::uint32_t>(&kRoot, 1));
        FAIL() << "a leaf of 17 primitives was accepted";
    } catch (const std::length_error& e) {
        EXPECT_NE(std::string(e.what()).find("17 primitives"), std::string::npos) << e.what();
    }
    std::vector<gpu::BvhNode> far{{glm::vec3(0.0f), gpu::RS_WIDE_LEAF_FIRST_MASK, glm::vec3(1.0f), 2u}};
    EXPECT_THROW(widen_bvh(far, std::span<const std::uint32_t>(&kRoot, 1)), std::length_error);
    std::vector<gpu::BvhNode> last{{glm::vec3(0.0f), gpu::RS_WIDE_LEAF_FIRST_MASK, glm::vec3(1.0f), 1u}};
    EXPECT_NO_THROW(widen_bvh(last, std::span<const std::uint32_t>(&kRoot, 1)));
}

// The collapse of a tree large enough to be shared out to threads (wide_bvh.h) is the one-thread collapse,
// byte for byte: the GPU's trees do not depend on the machine.
void expect_same_for_any_thread_count(std::span<const gpu::BvhNode> nodes)
{
    const WideBvh one = widen_bvh(nodes, std::span<const std::uint32_t>(&kRoot, 1), BvhBuildOptions{}.wide_node_cost, 1);
    ASSERT_FALSE(one.nodes.empty());
    for (const int threads : {2, 3, 8, 0}) {
        SCOPED_TRACE("threads " + std::to_string(threads));
        const WideBvh many = widen_bvh(nodes, std::span<const std::uint32_t>(&kRoot, 1), BvhBuildOptions{}.wide_node_cost, threads);
        EXPECT_EQ(many.roots, one.roots);
        EXPECT_EQ(many.stack_need, one.stack_need);
        ASSERT_EQ(many.nodes.size(), one.nodes.size());
        EXPECT_EQ(std::memcmp(many.nodes.data(), one.nodes.data(), one.nodes.size() * sizeof(gpu::WideBvhNode)), 0);
    }
}

TEST(WideBvh, SameForAnyThreadCount)
{
    for (const bench::Generator g : {bench::Generator::displaced_sphere, bench::Generator::random_triangles, bench::Generator::box_city}) {
        SCOPED_TRACE(bench::generator_name(g));
        const bench::BenchScene scene = bench::generate_scene(g, 200000, 3);
        const Bvh bvh = build_bvh(scene.positions);
        ASSERT_GT(bvh.nodes.size(), std::size_t(1) << 16); // well over the parallel collapse's 2^14 nodes
        expect_same_for_any_thread_count(bvh.nodes);
        const WideBvh one = one_thread_collapse(bvh);
        EXPECT_EQ(walk(one.nodes, 0).max_pushes, one.stack_need);
    }
}

// A large tree that is not laid out depth-first (a node's right child in another node's subtree, so that
// one subtree is reached twice) is collapsed as on one thread: shared once, whichever part of the tree.
TEST(WideBvh, SameForAnyThreadCountOffTheDepthFirstLayout)
{
    const bench::BenchScene scene = bench::generate_scene(bench::Generator::displaced_sphere, 200000, 5);
    const Bvh bvh = build_bvh(scene.positions);
    const auto inner = [&](std::size_t i) { return bvh.nodes[i].count == 0; };
    {
        SCOPED_TRACE("near the root");
        std::vector<gpu::BvhNode> nodes = bvh.nodes;
        ASSERT_TRUE(inner(0) && inner(1));
        nodes[1].first = nodes[0].first;
        expect_same_for_any_thread_count(nodes);
    }
    {
        SCOPED_TRACE("deep in the tree");
        // A subtree of a few hundred nodes, far below the pieces the threads take, so that the shared one
        // is a wide node of its own rather than a merged leaf.
        const auto subtree_nodes = [&](std::size_t i) {
            std::size_t last = i;
            while (inner(last))
                last = bvh.nodes[last].first;
            return last + 1 - i;
        };
        std::vector<gpu::BvhNode> nodes = bvh.nodes;
        std::size_t x = nodes.size() / 2;
        while (!(inner(x) && inner(x + 1) && subtree_nodes(x) >= 256 && subtree_nodes(x) <= nodes.size() / 64))
            ++x;
        nodes[x + 1].first = nodes[x].first;
        expect_same_for_any_thread_count(nodes);
    }
}

// device_bvh renumbers each instance's BLAS root into the wide array: the leaves under it are exactly the
// instance's primitives, and the top level's leaves are the instances.
TEST(WideBvh, InstancedSceneRootsPointAtTheirBlas)
{
    const PackedScene packed = pack_scene(test::instanced_scene());
    ASSERT_GT(packed.instancing.instances, 1u);
    const DeviceBvh device = device_bvh(packed);
    ASSERT_EQ(device.instances.size(), packed.instances.size());
    const Walk top = walk(device.nodes, 0);
    std::vector<std::uint32_t> placed;
    for (const auto& [word, box] : top.leaves) {
        EXPECT_EQ(leaf_count(word), 1u);
        placed.push_back(leaf_first(word));
    }
    std::sort(placed.begin(), placed.end());
    std::vector<std::uint32_t> all(packed.instances.size());
    for (std::uint32_t i = 0; i < all.size(); ++i)
        all[i] = i;
    EXPECT_EQ(placed, all);
    for (std::size_t i = 0; i < device.instances.size(); ++i) {
        const glm::uvec4 blas = device.instances[i].blas;
        EXPECT_EQ(glm::uvec3(blas.y, blas.z, blas.w), glm::uvec3(packed.instances[i].blas.y, packed.instances[i].blas.z,
                                                                   packed.instances[i].blas.w));
        std::vector<std::uint32_t> prims;
        for (const auto& [word, box] : walk(device.nodes, blas.x).leaves)
            for (std::uint32_t p = 0; p < leaf_count(word); ++p)
                prims.push_back(leaf_first(word) + p);
        std::sort(prims.begin(), prims.end());
        ASSERT_EQ(prims.size(), blas.z) << "instance " << i;
        EXPECT_EQ(prims.front(), blas.y) << "instance " << i;
        EXPECT_EQ(prims.back(), blas.y + blas.z - 1) << "instance " << i;
    }
}

} // namespace
} // namespace rs
