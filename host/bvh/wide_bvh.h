// The 4-wide BVH that the GPU walks (WideBvhNode, shaders/shared/layout.h), collapsed from the binary BVH that
// the builder makes (bvh.h). The host keeps the binary tree for its own traversal, statistics and tests;
// the wide one exists only to be uploaded. A 4-wide node tests four boxes per visit with one 112-byte load,
// where the binary tree needs two visits of two 32-byte loads each (Dammertz, Hanika, Keller, "Shallow
// Bounding Volume Hierarchies for Fast SIMD Ray Tracing of Incoherent Rays", EGSR 2008), and with small
// subtrees merged into leaves it has a sixth to an eighth as many nodes (docs/benchmarks.md, "4-wide nodes").
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "bvh/bvh.h"
#include "shared/layout.h"

namespace rs {

struct WideBvh {
    std::vector<gpu::WideBvhNode> nodes;
    std::vector<std::uint32_t> roots; // the wide node of each binary root asked for, in that order; roots[0] == 0
    // The most child words the GPU traversal can hold on its stack at once: roots[0]'s tree, plus, when
    // there are more roots (the BLASes of an instanced scene, entered from roots[0]'s leaves), the deepest
    // of theirs. At most RS_WIDE_BVH_STACK_SIZE.
    std::uint32_t stack_need = 0;
};

// Collapses the binary trees rooted at `roots` (indices into `nodes`, which may hold several trees with
// absolute child indices, as instancing.h packs them) into one array of wide nodes. A root that is shared
// or given twice is collapsed once. Which binary nodes become a wide node's children, and which subtrees
// become one leaf (contiguous primitives, at most RS_WIDE_LEAF_MAX_COUNT), minimises the SAH cost of the
// wide tree (wide_bvh.cpp) with `wide_node_cost` per wide-node visit, in units of a triangle test. With
// more than one root, roots[0]'s tree is a top level over instances, whose leaves are never merged.
// Should the result need a deeper stack than RS_WIDE_BVH_STACK_SIZE, it returns widen_bvh_two_levels instead.
// The binary placeholder of an empty tree (one node with count 0) becomes a node without children.
// threads: how many to share the work out to (build_threads, thread_pool.h; 0: all hardware threads). The
// result is the same for any count. A single tree of 2^14 binary nodes or more, laid out depth-first as
// bvh.h says, is costed and collapsed in disjoint subtrees on that many threads; smaller trees, and several
// roots, stay on the calling thread.
// Throws std::length_error for a leaf of more than RS_WIDE_LEAF_MAX_COUNT primitives or one past primitive
// 2^27 (the fields of a leaf's child word), naming the leaf; std::out_of_range for a root past the nodes.

WideBvh widen_bvh(std::span<const gpu::BvhNode> nodes, std::span<const std::uint32_t> roots,
                  float wide_node_cost = BvhBuildOptions{}.wide_node_cost, int threads = 0);

// The collapse whose stack need shared/layout.h bounds: every wide node takes exactly two binary levels
// (an inner child is replaced by its two children, a leaf stays), and no leaf is merged. Throws
// std::length_error when even that needs more than RS_WIDE_BVH_STACK_SIZE (a binary tree deeper than the
// builder makes).
WideBvh widen_bvh_two_levels(std::span<const gpu::BvhNode> nodes, std::span<const std::uint32_t> roots);

} // namespace rs
