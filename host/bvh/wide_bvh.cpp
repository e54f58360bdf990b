#include "bvh/wide_bvh.h"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>

namespace rs {
namespace {

constexpr std::uint32_t kSlots = 4;
constexpr std::uint32_t kNone = 0xFFFFFFFFu;

// The binary nodes that fill a wide node's slots, in order.
struct Slots {
    std::array<std::uint32_t, kSlots> node{};
    std::uint32_t size = 0;
    void push_back(std::uint32_t n) { node[size++] = n; }
};

enum class Collapse {
    sah,        // the distribution of each subtree over the slots that minimises the SAH cost (below)
    two_levels, // every wide node takes exactly two binary levels: the bound of shared/layout.h
};

float area(const gpu::BvhNode& n)
{
    const glm::vec3 d = n.bounds_max - n.bounds_min;
    return d.x * d.y + d.y * d.z + d.z * d.x;
}

bool is_leaf(const gpu::BvhNode& n) { return n.count > 0; }

// The SAH-optimal collapse by dynamic programming over the binary tree (Ylitie, Karras, Laine, "Efficient
// Incoherent Ray Traversal on GPUs Through Compressed Wide BVHs", HPG 2017, section 4.1), bottom-up:
//   leaf(n)     = A(n) N(n) C_triangle, if n's primitives are contiguous and at most RS_WIDE_LEAF_MAX_COUNT
//   node(n)     = A(n) C_wide + split(n, 4)
//   one(n)      = min(leaf(n), node(n))                       n as one child slot
//   split(n, j) = min over j1 + j2 = j of dist(left, j1) + dist(right, j2)
//   dist(n, j)  = min(one(n), split(n, j)), dist(n, 1) = one(n)   n's subtree in at most j slots
// so that small subtrees whose every level would be a half-empty wide node become one leaf, and each wide
// node takes the grandchildren that pay most. Leaves of a top level over instances are never merged: the
// traversal enters one instance per leaf.
class SahCollapse {
public:
    SahCollapse(std::span<const gpu::BvhNode> nodes, float wide_cost, std::span<const std::uint32_t> roots, bool top_level)
        : nodes_(nodes), cost_(nodes.size()), range_(nodes.size())
    {
        std::vector<bool> no_merge(nodes.size(), false);
        if (top_level)
            mark(roots[0], no_merge);
        // Children follow their parent in the array (depth-first, bvh.h), so one reverse pass is bottom-up.
        for (std::size_t i = nodes.size(); i-- > 0;) {
            const gpu::BvhNode& n = nodes[i];
            Cost& c = cost_[i];
            Range& r = range_[i];
            const float a = area(n);
            if (is_leaf(n)) {
                r = {n.first, n.first + n.count, n.count};
                c.leaf = a * float(n.count);
                c.one = c.leaf;
                c.dist = {c.one, c.one, c.one, c.one};
                continue;
            }
            const std::uint32_t left = std::uint32_t(i) + 1, right = n.first;
            if (right <= i || right >= nodes.size()) // the empty tree's placeholder
                continue;
            const Range& rl = range_[left];
            const Range& rr = range_[right];
            r = {std::min(rl.begin, rr.begin), std::max(rl.end, rr.end), rl.count + rr.count};
            const bool contiguous = std::uint64_t(r.end) - r.begin == r.count;
            if (!no_merge[i] && contiguous && r.count <= gpu::RS_WIDE_LEAF_MAX_COUNT)
                c.leaf = a * float(r.count);
            for (int j = 2; j <= 4; ++j)
                for (int j1 = 1; j1 < j; ++j1) {
                    const float v = cost_[left].dist[j1 - 1] + cost_[right].dist[j - j1 - 1];
                    if (v < c.split[j - 1]) {
                        c.split[j - 1] = v;
                        c.split_left[j - 1] = std::uint8_t(j1);
                    }
                }
            c.node = a * wide_cost + c.split[3];
            c.one = std::min(c.leaf, c.node);
            c.dist[0] = c.one;
            for (int j = 2; j <= 4; ++j)
                c.dist[j - 1] = std::min(c.one, c.split[j - 1]);
        }
    }

    // The binary nodes that fill the slots of the wide node made from inner node `index`.
    Slots slots(std::uint32_t index) const
    {
        Slots out;
        split_into(index, 4, out);
        return out;
    }
    // Whether a slot holding binary node `index` is a leaf (possibly merged) rather than a wide node.
    bool slot_is_leaf(std::uint32_t index) const { return cost_[index].leaf <= cost_[index].node; }
    // The primitives of such a leaf.
    gpu::BvhNode leaf_of(std::uint32_t index) const
    {
        const Range& r = range_[index];
        gpu::BvhNode leaf = nodes_[index];
        leaf.first = r.begin;
        leaf.count = r.count;
        return leaf;
    }

private:
    static constexpr float kInfinity = 3.0e38f;
    struct Cost {
        float leaf = kInfinity, node = kInfinity, one = kInfinity;
        std::array<float, 4> split{kInfinity, kInfinity, kInfinity, kInfinity};
        std::array<std::uint8_t, 4> split_left{};
        std::array<float, 4> dist{kInfinity, kInfinity, kInfinity, kInfinity};
    };
    struct Range {
        std::uint32_t begin = 0, end = 0, count = 0; // the subtree's primitives: [begin, end), count of them
    };

    void mark(std::uint32_t root, std::vector<bool>& no_merge) const
    {
        std::vector<std::uint32_t> stack{root};
        while (!stack.empty()) {
            const std::uint32_t i = stack.back();
            stack.pop_back();
            no_merge[i] = true;
            if (!is_leaf(nodes_[i]) && nodes_[i].first > i && nodes_[i].first < nodes_.size()) {
                stack.push_back(i + 1);
                stack.push_back(nodes_[i].first);
            }
        }
    }

    // Node `index`'s subtree in at most j slots, as the costs chose (index's own wide node: always split).
    void split_into(std::uint32_t index, int j, Slots& out) const
    {
        const Cost& c = cost_[index];
        const int j1 = c.split_left[j - 1];
        distribute(index + 1, j1, out);
        distribute(nodes_[index].first, j - j1, out);
    }
    void distribute(std::uint32_t index, int j, Slots& out) const
    {
        const Cost& c = cost_[index];
        if (j == 1 || c.one <= c.split[j - 1])
            out.push_back(index);
        else
            split_into(index, j, out);
    }

    std::span<const gpu::BvhNode> nodes_;
    std::vector<Cost> cost_;
    std::vector<Range> range_;
};

std::uint32_t leaf_word(const gpu::BvhNode& leaf, std::uint32_t index)
{
    const std::uint64_t end = std::uint64_t(leaf.first) + leaf.count;
    if (leaf.count > gpu::RS_WIDE_LEAF_MAX_COUNT)
        throw std::length_error("BVH leaf " + std::to_string(index) + " holds " + std::to_string(leaf.count) +
                                " primitives, over the " + std::to_string(gpu::RS_WIDE_LEAF_MAX_COUNT) +
                                " a leaf of the GPU's 4-wide BVH can hold");
    if (end > std::uint64_t(gpu::RS_WIDE_LEAF_FIRST_MASK) + 1)
        throw std::length_error("BVH leaf " + std::to_string(index) + " reaches primitive " + std::to_string(end) +
                                ", past the " + std::to_string(std::uint64_t(gpu::RS_WIDE_LEAF_FIRST_MASK) + 1) +
                                " primitives the GPU's 4-wide BVH can address");
    return gpu::RS_WIDE_LEAF | ((leaf.count - 1) << gpu::RS_WIDE_LEAF_COUNT_SHIFT) | leaf.first;
}

class Collapser {
public:
    // sah: the costs that choose the slots; none: two binary levels per wide node.
    Collapser(std::span<const gpu::BvhNode> nodes, const SahCollapse* sah)
        : binary_(nodes), sah_(sah), made_(nodes.size(), kNone)
    {
    }

    // The wide node made from binary node `index` (collapsed once, however often it is asked for).
    std::uint32_t collapse(std::uint32_t index)
    {
        if (made_[index] != kNone)
            return made_[index];
        const std::uint32_t wide = std::uint32_t(wide_.size());
        made_[index] = wide;
        wide_.push_back(gpu::WideBvhNode{});
        need_.push_back(0);
        const gpu::BvhNode& n = binary_[index];
        Slots slots;
        // The placeholder of an empty tree is an inner node that names itself as its second child: no slots.
        if (is_leaf(n))
            slots.push_back(index); // a tree that is a single leaf: a root with that one child
        else if (n.first > index)
            slots = sah_ ? sah_->slots(index) : two_levels(index);

        gpu::WideBvhNode node{};
        node.child = glm::uvec4(gpu::RS_WIDE_EMPTY);
        std::uint32_t deepest_child = 0;
        for (std::uint32_t s = 0; s < kSlots; ++s) {
            const gpu::BvhNode* c = s < slots.size ? &binary_[slots.node[s]] : nullptr;
            // An empty slot keeps a zero box: intersect_child_boxes skips it by its child word.
            node.lo_x[s] = c ? c->bounds_min.x : 0.0f;
            node.lo_y[s] = c ? c->bounds_min.y : 0.0f;
            node.lo_z[s] = c ? c->bounds_min.z : 0.0f;
            node.hi_x[s] = c ? c->bounds_max.x : 0.0f;
            node.hi_y[s] = c ? c->bounds_max.y : 0.0f;
            node.hi_z[s] = c ? c->bounds_max.z : 0.0f;
            if (!c)
                continue;
            if (is_leaf(*c) || (sah_ && sah_->slot_is_leaf(slots.node[s]))) {
                node.child[s] = leaf_word(sah_ ? sah_->leaf_of(slots.node[s]) : *c, slots.node[s]);
            } else {
                const std::uint32_t w = collapse(slots.node[s]);
                node.child[s] = w;
                deepest_child = std::max(deepest_child, need_[w]);
            }
        }
        // A visit pushes every child hit but the nearest, and may go on into any of them.
        need_[wide] = (slots.size == 0 ? 0 : slots.size - 1) + deepest_child;
        wide_[wide] = node;
        return wide;
    }

    std::uint32_t need(std::uint32_t wide) const { return need_[wide]; }
    std::vector<gpu::WideBvhNode> take_nodes() { return std::move(wide_); }

private:
    // The children of inner node `index`, each inner one replaced by its own two children.
    Slots two_levels(std::uint32_t index) const
    {
        Slots opened;
        for (std::uint32_t s : {index + 1, binary_[index].first}) {
            if (is_leaf(binary_[s])) {
                opened.push_back(s);
            } else {
                opened.push_back(s + 1);
                opened.push_back(binary_[s].first);
            }
        }
        return opened;
    }

    std::span<const gpu::BvhNode> binary_;
    const SahCollapse* sah_;
    std::vector<gpu::WideBvhNode> wide_;
    std::vector<std::uint32_t> need_;
    std::vector<std::uint32_t> made_; // binary node -> the wide node made from it, kNone before
};

void check_roots(std::span<const gpu::BvhNode> nodes, std::span<const std::uint32_t> roots)
{
    for (std::uint32_t root : roots)
        if (root >= nodes.size())
            throw std::out_of_range("BVH root " + std::to_string(root) + " is past the " + std::to_string(nodes.size()) +
                                    " nodes");
}

WideBvh widen_with(std::span<const gpu::BvhNode> nodes, std::span<const std::uint32_t> roots, const SahCollapse* sah)
{
    Collapser collapser(nodes, sah);
    WideBvh wide;
    std::uint32_t deepest_blas = 0;
    for (std::size_t r = 0; r < roots.size(); ++r) {
        wide.roots.push_back(collapser.collapse(roots[r]));
        if (r > 0)
            deepest_blas = std::max(deepest_blas, collapser.need(wide.roots.back()));
    }
    if (!wide.roots.empty())
        wide.stack_need = collapser.need(wide.roots[0]) + deepest_blas;
    wide.nodes = collapser.take_nodes();
    return wide;
}

} // namespace

WideBvh widen_bvh(std::span<const gpu::BvhNode> nodes, std::span<const std::uint32_t> roots, float wide_node_cost)
{
    check_roots(nodes, roots);
    if (roots.empty())
        return {};
    const SahCollapse sah(nodes, wide_node_cost, roots, roots.size() > 1);
    WideBvh wide = widen_with(nodes, roots, &sah);
    if (wide.stack_need <= gpu::RS_WIDE_BVH_STACK_SIZE)
        return wide;
    return widen_bvh_two_levels(nodes, roots);
}

WideBvh widen_bvh_two_levels(std::span<const gpu::BvhNode> nodes, std::span<const std::uint32_t> roots)
{
    check_roots(nodes, roots);
    WideBvh wide = widen_with(nodes, roots, nullptr);
    if (wide.stack_need > gpu::RS_WIDE_BVH_STACK_SIZE)
        throw std::length_error("the 4-wide BVH needs a traversal stack of " + std::to_string(wide.stack_need) +
                                " entries, over the GPU's " + std::to_string(gpu::RS_WIDE_BVH_STACK_SIZE) +
                                " (is the binary tree deeper than RS_BVH_STACK_SIZE?)");
    return wide;
}

} // namespace rs
