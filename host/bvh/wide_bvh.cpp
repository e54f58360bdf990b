#include "bvh/wide_bvh.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include "bvh/thread_pool.h"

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
    // The costs of every node, in one reverse pass on the calling thread.
    SahCollapse(std::span<const gpu::BvhNode> nodes, float wide_cost, std::span<const std::uint32_t> roots, bool top_level)
        : SahCollapse(nodes, wide_cost)
    {
        std::vector<bool> no_merge(nodes.size(), false);
        if (top_level)
            mark(roots[0], no_merge);
        // Children follow their parent in the array (depth-first, bvh.h), so one reverse pass is bottom-up.
        for (std::size_t i = nodes.size(); i-- > 0;)
            cost_node(std::uint32_t(i), !no_merge[i]);
    }

    // The costs of the nodes of the single tree at `root` (no top level over instances), or nullopt where
    // the tree is not laid out depth-first as bvh.h says (or memory runs out). Each node's costs read only
    // its children's, so the disjoint subtrees of at most `max_nodes` nodes below the top of the tree
    // (`cut`) are costed on `pool` and the top nodes after them, in reverse order: the same values as the
    // one reverse pass.
    static std::optional<SahCollapse> of_tree(std::span<const gpu::BvhNode> nodes, float wide_cost,
                                              std::uint32_t root, std::uint32_t max_nodes, ThreadPool* pool)
    {
        std::optional<SahCollapse> sah(SahCollapse(nodes, wide_cost));
        std::vector<std::uint32_t> top;
        std::vector<NodeRange> cuts;
        if (!cut(nodes, root, max_nodes, top, cuts))
            return std::nullopt;
        // Largest first, so that no thread is left with a large one at the end.
        std::sort(cuts.begin(), cuts.end(), [](const NodeRange& a, const NodeRange& b) {
            return a.end - a.begin > b.end - b.begin || (a.end - a.begin == b.end - b.begin && a.begin < b.begin);
        });
        // Any failure (a refused leaf, out of memory) sends the caller to the serial pass, which raises it
        // with the message it would have had without threads.
        std::atomic<bool> done{true};
        for_each_index(pool, std::uint32_t(cuts.size()), [&](std::uint32_t k) {
            try {
                if (!sah->cost_subtree(cuts[k]))
                    done = false;
            } catch (...) {
                done = false;
            }
        });
        if (!done)
            return std::nullopt;
        std::sort(top.begin(), top.end(), std::greater<>());
        for (std::uint32_t i : top)
            sah->cost_node(i, true);
        return sah;
    }

    // The binary nodes that fill the slots of the wide node made from inner node `index`.
    Slots slots(std::uint32_t index) const
    {
        Slots out;
        split_into(index, 4, out);
        return out;
    }
    // Whether a slot holding binary node `index` is a leaf (possibly merged) rather than a wide node.
    bool slot_is_leaf(std::uint32_t index) const { return (cost_[index].flags & kSlotLeaf) != 0; }
    // The primitives of such a leaf.
    gpu::BvhNode leaf_of(std::uint32_t index) const
    {
        const Cost& c = cost_[index];
        gpu::BvhNode leaf = nodes_[index];
        leaf.first = c.begin;
        leaf.count = c.count;
        return leaf;
    }

    // The primitives below binary node `index`.
    std::uint32_t primitives(std::uint32_t index) const { return cost_[index].count; }

private:
    static constexpr float kInfinity = 3.0e38f;
    static constexpr std::uint8_t kSlotLeaf = 1;   // leaf(n) <= node(n): n as a slot is a leaf
    static constexpr std::uint8_t kBinaryLeaf = 2; // n is a leaf of the binary tree: dist(n, j) = one(n)
    // Half a cache line per node: the DP's reads of the two children are two lines at most. split and
    // split_left are kept for j = 2..4 (index j - 2); dist(n, j) is min(one(n), split(n, j)) (dist below).
    // A trivial type, so that make_unique_for_overwrite leaves the array uninitialised (the constructor).
    struct Cost {
        float one;
        std::array<float, 3> split;
        std::uint32_t begin, end, count; // the subtree's primitives: [begin, end), count of them
        std::array<std::uint8_t, 3> split_left;
        std::uint8_t flags;
    };
    static_assert(sizeof(Cost) == 32);
    static constexpr Cost kUnknown{kInfinity, {kInfinity, kInfinity, kInfinity}, 0, 0, 0, {}, kSlotLeaf};
    static float dist(const Cost& c, int j)
    {
        return j == 1 || (c.flags & kBinaryLeaf) ? c.one : std::min(c.one, c.split[j - 2]);
    }
    struct NodeRange {
        std::uint32_t begin = 0, end = 0; // a subtree's nodes, [begin, end)
    };

    // Every node's costs are written before they are read (cost_node), so the arrays start uninitialised:
    // filling them would be a serial pass as long as the parallel one.
    SahCollapse(std::span<const gpu::BvhNode> nodes, float wide_cost)
        : nodes_(nodes), wide_cost_(wide_cost), cost_(std::make_unique_for_overwrite<Cost[]>(nodes.size()))
    {
    }

    // The DP step of node i from its children's costs; `merge`: whether its subtree may become one leaf.
    void cost_node(std::uint32_t i, bool merge)
    {
        const gpu::BvhNode& n = nodes_[i];
        // Written in place: a Cost assembled on the stack field by field and then copied was reloaded with
        // 16-byte loads that the narrower stores could not forward to, half of this function's time.
        Cost& c = cost_[i];
        c = kUnknown;
        const float a = area(n);
        if (is_leaf(n)) {
            c.begin = n.first;
            c.end = n.first + n.count;
            c.count = n.count;
            c.one = a * float(n.count);
            c.flags = (c.one <= kInfinity ? kSlotLeaf : 0) | kBinaryLeaf;
        } else if (const std::uint32_t left = i + 1, right = n.first; right > i && right < nodes_.size()) {
            // (otherwise the empty tree's placeholder, which keeps the infinite costs)
            const Cost& cl = cost_[left];
            const Cost& cr = cost_[right];
            c.begin = std::min(cl.begin, cr.begin);
            c.end = std::max(cl.end, cr.end);
            c.count = cl.count + cr.count;
            const bool contiguous = std::uint64_t(c.end) - c.begin == c.count;
            float leaf = kInfinity;
            if (merge && contiguous && c.count <= gpu::RS_WIDE_LEAF_MAX_COUNT)
                leaf = a * float(c.count);
            for (int j = 2; j <= 4; ++j)
                for (int j1 = 1; j1 < j; ++j1) {
                    const float v = dist(cl, j1) + dist(cr, j - j1);
                    if (v < c.split[j - 2]) {
                        c.split[j - 2] = v;
                        c.split_left[j - 2] = std::uint8_t(j1);
                    }
                }
            const float node = a * wide_cost_ + c.split[2];
            c.one = std::min(leaf, node);
            c.flags = leaf <= node ? kSlotLeaf : 0;
        }
    }

    // The top of the tree at `root`, walked by node ranges (an inner node i of subtree [i, end) has its
    // left child's subtree at [i + 1, first) and its right child's at [first, end), bvh.h): `top` gets the
    // subtrees of more than `max_nodes` nodes, `cuts` those of at most max_nodes below them. False where
    // the ranges contradict the child indices.
    static bool cut(std::span<const gpu::BvhNode> nodes, std::uint32_t root, std::uint32_t max_nodes,
                    std::vector<std::uint32_t>& top, std::vector<NodeRange>& cuts)
    {
        // A subtree ends after the last node of its rightmost path.
        std::uint32_t last = root;
        while (!is_leaf(nodes[last]) && nodes[last].first > last && nodes[last].first < nodes.size())
            last = nodes[last].first;
        std::vector<NodeRange> stack{{root, last + 1}};
        while (!stack.empty()) {
            const NodeRange t = stack.back();
            stack.pop_back();
            if (t.end - t.begin <= max_nodes) {
                cuts.push_back(t);
                continue;
            }
            const gpu::BvhNode& n = nodes[t.begin];
            if (is_leaf(n) || !(n.first > t.begin + 1 && n.first < t.end))
                return false;
            top.push_back(t.begin);
            stack.push_back({t.begin + 1, n.first});
            stack.push_back({n.first, t.end});
        }
        return true;
    }

    // The costs of the subtree at `range.begin`, which must be exactly `range` (children inside, each
    // child's subtree ending where the next begins); false where it is not.
    bool cost_subtree(NodeRange range)
    {
        std::vector<std::uint32_t> end(range.end - range.begin); // of each node's subtree, relative
        for (std::uint32_t i = range.end; i-- > range.begin;) {
            const gpu::BvhNode& n = nodes_[i];
            const std::uint32_t k = i - range.begin;
            if (is_leaf(n) || n.first <= i || n.first >= nodes_.size()) {
                end[k] = k + 1;
            } else {
                const std::uint32_t right = n.first;
                if (right <= i + 1 || right >= range.end || end[k + 1] != right - range.begin)
                    return false;
                end[k] = end[right - range.begin];
            }
            cost_node(i, true);
        }
        return end[0] == range.end - range.begin;
    }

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
        const int j1 = c.split_left[j - 2];
        distribute(index + 1, j1, out);
        distribute(nodes_[index].first, j - j1, out);
    }
    void distribute(std::uint32_t index, int j, Slots& out) const
    {
        const Cost& c = cost_[index];
        if (j == 1 || c.one <= c.split[j - 2])
            out.push_back(index);
        else
            split_into(index, j, out);
    }

    std::span<const gpu::BvhNode> nodes_;
    float wide_cost_;
    std::unique_ptr<Cost[]> cost_;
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
    // sah: the costs that choose the slots; none: two binary levels per wide node. made: the wide node made
    // from each binary node, so that one reached twice (a root shared or given twice) is collapsed once;
    // null where every node is reached once (a single tree checked to be one, SahCollapse::of_tree).
    Collapser(std::span<const gpu::BvhNode> nodes, const SahCollapse* sah, std::vector<std::uint32_t>* made)
        : binary_(nodes), sah_(sah), made_(made)
    {
    }

    // Leaves a placeholder wide node, to be filled by a collapse of its own (widen_split), for every wide
    // child of at most `max_primitives` primitives, in the order they are met.
    void defer(std::uint32_t max_primitives, std::vector<std::pair<std::uint32_t, std::uint32_t>>* deferred)
    {
        defer_primitives_ = max_primitives;
        deferred_ = deferred;
    }

    // The wide node made from binary node `index`: it, then the wide nodes below it in slot order (depth
    // first, so that a node's children follow it).
    std::uint32_t collapse(std::uint32_t index)
    {
        if (made_ && (*made_)[index] != kNone)
            return (*made_)[index];
        const std::uint32_t wide = std::uint32_t(wide_.size());
        if (made_)
            (*made_)[index] = wide;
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
            } else if (deferred_ && sah_->primitives(slots.node[s]) <= defer_primitives_) {
                node.child[s] = std::uint32_t(wide_.size());
                deferred_->emplace_back(slots.node[s], node.child[s]);
                wide_.push_back(gpu::WideBvhNode{});
                need_.push_back(0); // the placeholder's own need is not known here (widen_split)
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
    // Room for the wide nodes of trees of `primitives`, so that the arrays are not copied as they grow: the
    // bench scenes make one per 10 to 20 primitives (a hint; more still fit).
    void reserve(std::uint64_t primitives)
    {
        wide_.reserve(primitives / 8 + 1);
        need_.reserve(primitives / 8 + 1);
    }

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
    std::vector<std::uint32_t>* made_;
    std::vector<gpu::WideBvhNode> wide_;
    std::vector<std::uint32_t> need_;
    std::uint32_t defer_primitives_ = 0;
    std::vector<std::pair<std::uint32_t, std::uint32_t>>* deferred_ = nullptr; // (binary node, placeholder)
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
    std::vector<std::uint32_t> made(nodes.size(), kNone);
    Collapser collapser(nodes, sah, &made);
    if (sah) {
        std::uint64_t primitives = 0;
        for (std::uint32_t root : roots)
            primitives += sah->primitives(root);
        collapser.reserve(std::min<std::uint64_t>(primitives, nodes.size()));
    }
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

// widen_with for the single tree at `root`, checked to be one (SahCollapse::of_tree), shared out to `pool`:
// the top wide nodes are made in order with a placeholder for each small subtree (Collapser::defer), the
// subtrees are collapsed on their own, and the arrays are spliced so that each subtree's nodes stand where
// its placeholder did, their indices offset. Every collapse is a depth-first preorder, so the result is
// widen_with's node for node. Nullopt where a leaf is refused or memory runs out, so that the caller's
// serial widen_with throws what it would have thrown, naming the same leaf.
std::optional<WideBvh> widen_split(std::span<const gpu::BvhNode> nodes, std::uint32_t root, const SahCollapse& sah,
                                   std::uint32_t max_primitives, ThreadPool* pool)
{
    std::vector<std::pair<std::uint32_t, std::uint32_t>> deferred;
    std::vector<gpu::WideBvhNode> top;
    try {
        Collapser collapser(nodes, &sah, nullptr);
        collapser.defer(max_primitives, &deferred);
        collapser.collapse(root);
        top = collapser.take_nodes();
    } catch (const std::length_error&) {
        return std::nullopt;
    }
    std::vector<std::vector<gpu::WideBvhNode>> parts(deferred.size());
    std::vector<std::uint32_t> part_need(deferred.size());
    // Largest first, so that no thread is left with a large one at the end.
    std::vector<std::uint32_t> order(deferred.size());
    for (std::uint32_t k = 0; k < order.size(); ++k)
        order[k] = k;
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
        return sah.primitives(deferred[a].first) > sah.primitives(deferred[b].first);
    });
    std::atomic<bool> refused{false};
    for_each_index(pool, std::uint32_t(deferred.size()), [&](std::uint32_t i) {
        const std::uint32_t k = order[i];
        try {
            Collapser collapser(nodes, &sah, nullptr);
            collapser.reserve(sah.primitives(deferred[k].first));
            collapser.collapse(deferred[k].first);
            part_need[k] = collapser.need(0);
            parts[k] = collapser.take_nodes();
        } catch (...) {
            refused = true;
        }
    });
    if (refused)
        return std::nullopt;

    // Where each top node lands: after the parts of the placeholders before it, less the placeholders.
    std::vector<std::uint32_t> moved(top.size());
    std::vector<std::uint32_t> part_at(parts.size());
    std::uint32_t shift = 0;
    for (std::size_t t = 0, k = 0; t < top.size(); ++t) {
        moved[t] = std::uint32_t(t) + shift;
        if (k < deferred.size() && deferred[k].second == t) {
            part_at[k] = moved[t];
            shift += std::uint32_t(parts[k].size()) - 1;
            ++k;
        }
    }
    WideBvh wide;
    wide.nodes.resize(top.size() + shift);
    auto place = [&](const gpu::WideBvhNode& from, gpu::WideBvhNode& to, auto&& index) {
        to = from;
        for (int s = 0; s < int(kSlots); ++s)
            if (to.child[s] != gpu::RS_WIDE_EMPTY && !(to.child[s] & gpu::RS_WIDE_LEAF))
                to.child[s] = index(to.child[s]);
    };
    for (std::size_t t = 0; t < top.size(); ++t)
        place(top[t], wide.nodes[moved[t]], [&](std::uint32_t w) { return moved[w]; });
    for_each_index(pool, std::uint32_t(parts.size()), [&](std::uint32_t k) {
        const std::uint32_t at = part_at[k];
        for (std::size_t j = 0; j < parts[k].size(); ++j)
            place(parts[k][j], wide.nodes[at + j], [&](std::uint32_t w) { return at + w; });
    });
    wide.roots = {0};

    // The top nodes' stack needs as Collapser::collapse counts them, each placeholder's its part's.
    std::vector<std::uint32_t> need(top.size(), kNone);
    for (std::size_t k = 0; k < deferred.size(); ++k)
        need[deferred[k].second] = part_need[k];
    for (std::size_t t = top.size(); t-- > 0;) {
        if (need[t] != kNone)
            continue;
        std::uint32_t slots = 0, deepest_child = 0;
        for (int s = 0; s < int(kSlots); ++s) {
            const std::uint32_t word = top[t].child[s];
            slots += word != gpu::RS_WIDE_EMPTY;
            if (word != gpu::RS_WIDE_EMPTY && !(word & gpu::RS_WIDE_LEAF))
                deepest_child = std::max(deepest_child, need[word]);
        }
        need[t] = (slots == 0 ? 0 : slots - 1) + deepest_child;
    }
    wide.stack_need = need[0];
    return wide;
}

// Below this many binary nodes the collapse stays on the calling thread: starting threads costs more.
constexpr std::size_t kParallelNodes = std::size_t(1) << 14;

} // namespace

WideBvh widen_bvh(std::span<const gpu::BvhNode> nodes, std::span<const std::uint32_t> roots, float wide_node_cost,
                  int threads)
{
    check_roots(nodes, roots);
    if (roots.empty())
        return {};
    const unsigned workers = build_threads(threads);
    std::optional<WideBvh> wide;
    if (workers > 1 && roots.size() == 1 && nodes.size() >= kParallelNodes) {
        // Pieces of a 32nd of the tree: enough for the threads to even out, few enough to cost nothing.
        ThreadPool pool(workers);
        const std::uint32_t max_nodes = std::uint32_t(nodes.size() / 32);
        if (std::optional<SahCollapse> sah = SahCollapse::of_tree(nodes, wide_node_cost, roots[0], max_nodes, &pool)) {
            wide = widen_split(nodes, roots[0], *sah, std::max(sah->primitives(roots[0]) / 32, 1u), &pool);
            if (!wide)
                wide = widen_with(nodes, roots, &*sah);
        }
    }
    if (!wide) {
        const SahCollapse sah(nodes, wide_node_cost, roots, roots.size() > 1);
        wide = widen_with(nodes, roots, &sah);
    }
    if (wide->stack_need <= gpu::RS_WIDE_BVH_STACK_SIZE)
        return std::move(*wide);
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
