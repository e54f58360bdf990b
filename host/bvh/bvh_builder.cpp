// Binned SAH construction (Wald, "On fast Construction of SAH-based Bounding Volume Hierarchies", IEEE
// Symposium on Interactive Ray Tracing 2007) with the surface area heuristic of MacDonald and Booth,
// "Heuristics for ray tracing using space subdivision", The Visual Computer 6(3), 1990.
//
// Nodes are emitted directly in depth-first order: a task stack always pops the first child right after its
// parent, so the first child lands at parent + 1 and only the second child's index has to be patched into
// the parent later. This needs no temporary pointer tree and no recursion, so degenerate inputs that give
// long chains cannot overflow the call stack. Large inputs build their top levels first (binning each large
// node on all threads) and the subtrees below them on several threads, each into its own array, spliced
// together afterwards; the tree is the same as a single-threaded build's.
//
// What makes it fast (docs/benchmarks.md, "Then make it fast", has the measurements): one 32-byte record
// per primitive, partitioned in place, so every pass streams one array; bounds and bin updates as 4-wide
// SSE vectors; the bin count falls with the node size, and nodes of at most kSweepMax primitives take an
// exact sweep, which is cheaper there than clearing and sweeping empty bins.
#include "bvh/bvh.h"
#include "bvh/full_sweep_builder.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace rs {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr std::uint32_t kNoParent = std::numeric_limits<std::uint32_t>::max();
constexpr int kMaxBins = 256;
constexpr std::uint32_t kParallelMin = 1u << 16;    // below this, starting threads costs more than it saves
constexpr std::uint32_t kParallelBinMin = 1u << 14; // top-level nodes this large are binned by all threads

// Four floats, lane 3 unused (kept 0 in every value that enters arithmetic). SSE2 where available (every
// x86-64), else plain loops with the same results: min and max follow SSE's rule (the second operand when
// either is NaN, which only the clamping of bin positions relies on).
#if defined(__SSE2__)
struct V4 {
    __m128 v;
    static V4 load(const float* p) { return {_mm_load_ps(p)}; }
    static V4 splat(float x) { return {_mm_set1_ps(x)}; }
    void store(float* p) const { _mm_store_ps(p, v); }
};
inline V4 operator+(V4 a, V4 b) { return {_mm_add_ps(a.v, b.v)}; }
inline V4 operator-(V4 a, V4 b) { return {_mm_sub_ps(a.v, b.v)}; }
inline V4 operator*(V4 a, V4 b) { return {_mm_mul_ps(a.v, b.v)}; }
inline V4 vmin(V4 a, V4 b) { return {_mm_min_ps(a.v, b.v)}; }
inline V4 vmax(V4 a, V4 b) { return {_mm_max_ps(a.v, b.v)}; }
inline V4 xyz(V4 a) { return {_mm_and_ps(a.v, _mm_castsi128_ps(_mm_set_epi32(0, -1, -1, -1)))}; }
inline void truncate(V4 a, std::int32_t* out) { _mm_storeu_si128(reinterpret_cast<__m128i*>(out), _mm_cvttps_epi32(a.v)); }
#else
struct V4 {
    float v[4];
    static V4 load(const float* p) { return {{p[0], p[1], p[2], p[3]}}; }
    static V4 splat(float x) { return {{x, x, x, x}}; }
    void store(float* p) const { std::memcpy(p, v, sizeof(v)); }
};
template <class F>
V4 lanes(V4 a, V4 b, F f)
{
    return {{f(a.v[0], b.v[0]), f(a.v[1], b.v[1]), f(a.v[2], b.v[2]), f(a.v[3], b.v[3])}};
}
inline V4 operator+(V4 a, V4 b) { return lanes(a, b, [](float x, float y) { return x + y; }); }
inline V4 operator-(V4 a, V4 b) { return lanes(a, b, [](float x, float y) { return x - y; }); }
inline V4 operator*(V4 a, V4 b) { return lanes(a, b, [](float x, float y) { return x * y; }); }
inline V4 vmin(V4 a, V4 b) { return lanes(a, b, [](float x, float y) { return x < y ? x : y; }); }
inline V4 vmax(V4 a, V4 b) { return lanes(a, b, [](float x, float y) { return x > y ? x : y; }); }
inline V4 xyz(V4 a) { return {{a.v[0], a.v[1], a.v[2], 0.0f}}; }
inline void truncate(V4 a, std::int32_t* out)
{
    for (int i = 0; i < 4; ++i)
        out[i] = std::int32_t(a.v[i]);
}
#endif

struct alignas(16) Box {
    V4 lo = V4::splat(kInf);
    V4 hi = V4::splat(-kInf);

    void grow(V4 l, V4 h)
    {
        lo = vmin(lo, l);
        hi = vmax(hi, h);
    }
    void grow(const Box& b) { grow(b.lo, b.hi); }
    glm::vec3 lo3() const
    {
        alignas(16) float f[4];
        lo.store(f);
        return {f[0], f[1], f[2]};
    }
    glm::vec3 hi3() const
    {
        alignas(16) float f[4];
        hi.store(f);
        return {f[0], f[1], f[2]};
    }
};

// Surface area in double: float extents of finite boxes can overflow when multiplied.
double area(const Box& b)
{
    alignas(16) float lo[4], hi[4];
    b.lo.store(lo);
    b.hi.store(hi);
    const double dx = double(hi[0]) - double(lo[0]);
    const double dy = double(hi[1]) - double(lo[1]);
    const double dz = double(hi[2]) - double(lo[2]);
    return 2.0 * (dx * dy + dy * dz + dz * dx);
}

// The same in float, for the small nodes' sweeps where it is most of the arithmetic; callers use it only
// where the node's area is far from float's range.
#if defined(__SSE2__)
float area_float(const Box& b)
{
    const __m128 d = _mm_sub_ps(b.hi.v, b.lo.v);                      // (dx, dy, dz, 0)
    const __m128 p = _mm_mul_ps(d, _mm_shuffle_ps(d, d, _MM_SHUFFLE(3, 0, 2, 1))); // (dx dy, dy dz, dz dx, 0)
    const __m128 s = _mm_add_ps(p, _mm_movehl_ps(p, p));             // (dx dy + dz dx, dy dz, ...)
    return 2.0f * _mm_cvtss_f32(_mm_add_ss(s, _mm_shuffle_ps(s, s, _MM_SHUFFLE(1, 1, 1, 1))));
}
#else
float area_float(const Box& b)
{
    const float dx = b.hi.v[0] - b.lo.v[0], dy = b.hi.v[1] - b.lo.v[1], dz = b.hi.v[2] - b.lo.v[2];
    return 2.0f * ((dx * dy + dz * dx) + dy * dz);
}
#endif

// Per primitive, 32 bytes, moved together during partitioning so that every pass over a node streams one
// contiguous array instead of gathering through an index array.
struct alignas(16) PrimRef {
    float lo[4]; // lo[3] holds the primitive's index (its bits), masked off before any arithmetic
    float hi[4]; // hi[3] = 0

    V4 vlo() const { return xyz(V4::load(lo)); }
    V4 vhi() const { return V4::load(hi); }
    // The centre of the bounding box: lo/2 + hi/2 cannot overflow for finite coordinates.
    V4 centroid() const { return vlo() * V4::splat(0.5f) + vhi() * V4::splat(0.5f); }
    std::uint32_t id() const
    {
        std::uint32_t i;
        std::memcpy(&i, &lo[3], sizeof(i));
        return i;
    }
};

// Maps centroids to bins along each axis (Wald 2007, section 3.1), all three at once. The scale is computed
// in double and capped at the largest float, so a tiny (denormal) extent still maps monotonically; bin
// positions are clamped to [0, bins - 1] before truncation.
struct BinMap {
    V4 origin;
    V4 scale;
    V4 top; // bins - 1
    int bins;
    bool active[3]; // the axis has a non-zero centroid extent

    BinMap() : bins(0), active{false, false, false} {}
    BinMap(const Box& centroids, int bin_count) : bins(bin_count)
    {
        alignas(16) float lo[4], hi[4], s[4] = {0.0f, 0.0f, 0.0f, 0.0f};
        centroids.lo.store(lo);
        centroids.hi.store(hi);
        for (int a = 0; a < 3; ++a) {
            const double extent = double(hi[a]) - double(lo[a]);
            active[a] = extent > 0.0;
            if (active[a])
                s[a] = float(std::min(double(bins) / extent, double(std::numeric_limits<float>::max())));
        }
        origin = xyz(centroids.lo);
        scale = V4::load(s);
        top = V4::splat(float(bins - 1));
    }
    bool any_active() const { return active[0] || active[1] || active[2]; }
    void bins_of(V4 centroid, std::int32_t* out) const
    {
        truncate(vmin(vmax((centroid - origin) * scale, V4::splat(0.0f)), top), out);
    }
};

struct alignas(16) Task {
    Box bounds;
    Box centroids;
    std::uint32_t begin;
    std::uint32_t end;
    std::uint32_t depth;  // of the node this task creates; the root has depth 1
    std::uint32_t parent; // node whose `first` must point here (second children only)
    bool binned = false;  // the parent binned it with `map` while partitioning (build_subtree's bin slots)
    BinMap map;
};

struct Split {
    int axis = -1; // -1: no split with primitives on both sides exists
    int bin = 0;   // primitives in bins [0, bin) go left
    double cost = std::numeric_limits<double>::infinity(); // sum of area(child) * count(child)
    std::uint32_t left_count = 0;
};

// Equal costs (identical or zero-area boxes) prefer the more balanced split, which keeps such trees shallow.
bool better(double cost, std::uint32_t left_count, std::uint32_t n, const Split& best)
{
    if (cost != best.cost)
        return cost < best.cost;
    const auto imbalance = [n](std::uint32_t left) { return std::abs(2 * std::int64_t{left} - std::int64_t{n}); };
    return imbalance(left_count) < imbalance(best.left_count);
}

// The bins of one node, axis-major: per bin the bounds of its primitives' boxes and of their centroids, and
// their count. All exact (min, max, integer sums), so binning a node in chunks on several threads and
// merging, or binning it while its parent is partitioned, gives the same bins as one pass. The children's
// bounds are unions of the parent's bins. Plain arrays (no initialisers): a set is cleared as far as a
// node uses it.
struct Bins {
    V4 lo[3 * kMaxBins], hi[3 * kMaxBins], centroid_lo[3 * kMaxBins], centroid_hi[3 * kMaxBins];
    std::uint32_t count[3 * kMaxBins];

    void clear(int bins)
    {
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < bins; ++b) {
                const int k = a * kMaxBins + b;
                lo[k] = centroid_lo[k] = V4::splat(kInf);
                hi[k] = centroid_hi[k] = V4::splat(-kInf);
                count[k] = 0;
            }
    }
    void add(const PrimRef& r, const BinMap& map)
    {
        const V4 l = r.vlo(), h = r.vhi();
        const V4 c = l * V4::splat(0.5f) + h * V4::splat(0.5f); // PrimRef::centroid
        alignas(16) std::int32_t b[4];
        map.bins_of(c, b);
        for (int a = 0; a < 3; ++a) {
            const int k = a * kMaxBins + b[a];
            lo[k] = vmin(lo[k], l);
            hi[k] = vmax(hi[k], h);
            centroid_lo[k] = vmin(centroid_lo[k], c);
            centroid_hi[k] = vmax(centroid_hi[k], c);
            ++count[k];
        }
    }
    void add(const PrimRef* refs, std::uint32_t n, const BinMap& map)
    {
        for (std::uint32_t i = 0; i < n; ++i)
            add(refs[i], map);
    }
    // Alternate primitives go to `odd`: neighbours in the array usually fall into the same bin, and one set
    // of bins would chain every update to the previous one through memory.
    void add_alternating(const PrimRef* refs, std::uint32_t n, const BinMap& map, Bins& odd)
    {
        std::uint32_t i = 0;
        for (; i + 1 < n; i += 2) {
            add(refs[i], map);
            odd.add(refs[i + 1], map);
        }
        if (i < n)
            add(refs[i], map);
    }
    void merge(const Bins& other, int bins)
    {
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < bins; ++b) {
                const int k = a * kMaxBins + b;
                lo[k] = vmin(lo[k], other.lo[k]);
                hi[k] = vmax(hi[k], other.hi[k]);
                centroid_lo[k] = vmin(centroid_lo[k], other.centroid_lo[k]);
                centroid_hi[k] = vmax(centroid_hi[k], other.centroid_hi[k]);
                count[k] += other.count[k];
            }
    }
    // The bounds and centroid bounds of bins [first, last) along axis a.
    void bounds(int a, int first, int last, Box& bounds, Box& centroids) const
    {
        for (int b = first; b < last; ++b) {
            const int k = a * kMaxBins + b;
            bounds.grow(lo[k], hi[k]);
            centroids.grow(centroid_lo[k], centroid_hi[k]);
        }
    }
    template <class Area>
    Split best_split(const BinMap& map, std::uint32_t n, Area area) const
    {
        const int bins = map.bins;
        Split best;
        std::array<double, kMaxBins> right_area;
        std::array<std::uint32_t, kMaxBins> right_count;
        for (int a = 0; a < 3; ++a) {
            if (!map.active[a])
                continue;
            const V4* bl = &lo[a * kMaxBins];
            const V4* bh = &hi[a * kMaxBins];
            const std::uint32_t* ct = &count[a * kMaxBins];
            Box acc;
            std::uint32_t c = 0;
            for (int i = bins - 1; i > 0; --i) {
                acc.grow(bl[i], bh[i]);
                c += ct[i];
                right_area[i] = c ? area(acc) : 0.0;
                right_count[i] = c;
            }
            acc = Box{};
            c = 0;
            for (int i = 0; i < bins - 1; ++i) {
                acc.grow(bl[i], bh[i]);
                c += ct[i];
                if (c == 0 || right_count[i + 1] == 0)
                    continue;
                const double cost = area(acc) * c + right_area[i + 1] * right_count[i + 1];
                if (better(cost, c, n, best))
                    best = Split{a, i + 1, cost, c};
            }
        }
        return best;
    }
};

// Nodes of at most kSweepBelow primitives are split by a full sweep over the sorted centroids instead of by
// bins: exact SAH costs less there than clearing and sweeping 3 x 16 bins, and most nodes of a tree are
// that small. kSweepMax is the capacity of the sweep's arrays (on the stack).
constexpr std::uint32_t kSweepMax = 64;
constexpr std::uint32_t kSweepBelow = 16;
static_assert(kSweepBelow <= kSweepMax);

// Bins for a node of n primitives. The large nodes near the root dominate the SAH cost, and there a bin
// boundary misplaced by 1/bins of the extent costs most (a city's streets fall between 32 bins); their
// binning pass costs the same for any bin count, so they get many. Small nodes get fewer, which saves the
// clearing and sweeping of bins that would mostly stay empty (measured: docs/benchmarks.md).
int bins_for(std::uint32_t n, int bins)
{
    return std::clamp(int(n / 32), std::min(bins, 16), bins);
}

// Exact SAH sweep (MacDonald and Booth 1990) along each axis. On success, order receives the winning axis'
// sorted order (positions relative to refs), whose first split.left_count entries go left.
template <class Area>
Split find_sweep_split(const PrimRef* refs, std::uint32_t n, std::array<std::uint32_t, kSweepMax>& order, Area area)
{
    alignas(16) float centroid[kSweepMax][4];
    for (std::uint32_t i = 0; i < n; ++i)
        refs[i].centroid().store(centroid[i]);
    std::array<std::array<std::uint32_t, kSweepMax>, 3> sorted;
    std::array<double, kSweepMax> right_area;
    // The choice is made without branches (the costs compare unpredictably); ties go to the more balanced
    // split, as better() decides.
    double best_cost = std::numeric_limits<double>::infinity();
    std::int64_t best_imbalance = std::numeric_limits<std::int64_t>::max();
    int best_axis = -1;
    std::uint32_t best_left = 0;
    for (int a = 0; a < 3; ++a) {
        std::uint32_t* s = sorted[a].data();
        float key[kSweepMax];
        for (std::uint32_t i = 0; i < n; ++i) { // insertion sort: n is tiny
            const float k = centroid[i][a];
            std::uint32_t j = i;
            for (; j > 0 && key[j - 1] > k; --j) {
                key[j] = key[j - 1];
                s[j] = s[j - 1];
            }
            key[j] = k;
            s[j] = i;
        }
        Box acc;
        for (std::uint32_t i = n - 1; i > 0; --i) {
            acc.grow(refs[s[i]].vlo(), refs[s[i]].vhi());
            right_area[i] = area(acc);
        }
        acc = Box{};
        for (std::uint32_t i = 0; i + 1 < n; ++i) {
            acc.grow(refs[s[i]].vlo(), refs[s[i]].vhi());
            const double cost = area(acc) * (i + 1) + right_area[i + 1] * (n - i - 1);
            const std::int64_t imbalance = std::abs(2 * std::int64_t{i + 1} - std::int64_t{n});
            const bool take = (cost < best_cost) | ((cost == best_cost) & (imbalance < best_imbalance));
            best_cost = take ? cost : best_cost;
            best_imbalance = take ? imbalance : best_imbalance;
            best_axis = take ? a : best_axis;
            best_left = take ? i + 1 : best_left;
        }
    }
    Split best;
    if (best_axis >= 0) {
        best = Split{best_axis, int(best_left), best_cost, best_left};
        order = sorted[best_axis];
    }
    return best;
}

void add_to(Task& t, const PrimRef& r)
{
    t.bounds.grow(r.vlo(), r.vhi());
    const V4 c = r.centroid();
    t.centroids.grow(c, c);
}

// Partitions refs[begin, end) in place by the bin of each centroid along `axis` (below `bin`: left), and
// bins each primitive into its side's bins on the way (null: that side is not binned here).
std::uint32_t partition_and_bin(PrimRef* refs, std::uint32_t begin, std::uint32_t end, const BinMap& map, int axis, int bin,
                                Bins* left_bins, const BinMap& left_map, Bins* right_bins, const BinMap& right_map)
{
    auto goes_left = [&](const PrimRef& r) {
        alignas(16) std::int32_t b[4];
        map.bins_of(r.centroid(), b);
        return b[axis] < bin;
    };
    std::uint32_t i = begin;
    std::uint32_t j = end;
    for (;;) {
        for (; i < j && goes_left(refs[i]); ++i)
            if (left_bins)
                left_bins->add(refs[i], left_map);
        for (; i < j && !goes_left(refs[j - 1]); --j)
            if (right_bins)
                right_bins->add(refs[j - 1], right_map);
        if (i >= j)
            break;
        std::swap(refs[i], refs[j - 1]); // now refs[i] goes left and refs[j - 1] right; the loops take them
    }
    return i;
}

void bound_range(const PrimRef* refs, Task& t)
{
    for (std::uint32_t i = t.begin; i < t.end; ++i)
        add_to(t, refs[i]);
}

bool finite(const glm::vec3& v)
{
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

std::uint32_t ceil_log2(std::uint64_t x)
{
    std::uint32_t k = 0;
    while ((std::uint64_t{1} << k) < x)
        ++k;
    return k;
}

// Levels of halving splits below a node of n primitives until every leaf fits: the depth a median split
// subtree adds. A split at depth d is allowed only if d + 1 + levels(larger child) <= max_depth; halving
// reduces levels by exactly one, so a node created under this rule can always be finished by halving.
std::uint32_t levels_needed(std::uint32_t n, std::uint32_t max_leaf)
{
    if (n <= max_leaf)
        return 0;
    return ceil_log2((std::uint64_t{n} + max_leaf - 1) / max_leaf);
}

// A fixed set of helper threads for one build. run(count, job) calls job(i) for every i in [0, count) on
// the helpers and the calling thread and returns when all calls are done; which thread takes which i does
// not matter to the result.
class ThreadPool {
public:
    explicit ThreadPool(unsigned threads)
    {
        try {
            for (unsigned t = 1; t < threads; ++t)
                helpers_.emplace_back([this] { serve(); });
        } catch (const std::system_error&) {
            // Fewer threads than asked for: the ones running, the caller included, share all the work.
        }
    }
    ~ThreadPool()
    {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            stop_ = true;
        }
        wake_.notify_all();
        for (std::thread& t : helpers_)
            t.join();
    }
    unsigned size() const { return unsigned(helpers_.size()) + 1; }

    void run(std::uint32_t count, const std::function<void(std::uint32_t)>& job)
    {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            job_ = &job;
            count_ = count;
            next_ = 0;
            working_ = unsigned(helpers_.size());
            ++generation_;
        }
        wake_.notify_all();
        work(job, count);
        std::unique_lock<std::mutex> lock(mutex_);
        done_.wait(lock, [this] { return working_ == 0; });
        job_ = nullptr;
    }

private:
    void work(const std::function<void(std::uint32_t)>& job, std::uint32_t count)
    {
        for (std::uint32_t i; (i = next_.fetch_add(1)) < count;)
            job(i);
    }
    void serve()
    {
        std::uint64_t seen = 0;
        for (;;) {
            std::unique_lock<std::mutex> lock(mutex_);
            wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
            if (stop_)
                return;
            seen = generation_;
            const std::function<void(std::uint32_t)>* job = job_;
            const std::uint32_t count = count_;
            lock.unlock();
            work(*job, count);
            lock.lock();
            if (--working_ == 0)
                done_.notify_one();
        }
    }

    std::vector<std::thread> helpers_;
    std::mutex mutex_;
    std::condition_variable wake_, done_;
    const std::function<void(std::uint32_t)>* job_ = nullptr;
    std::uint32_t count_ = 0;
    std::atomic<std::uint32_t> next_{0};
    unsigned working_ = 0;
    std::uint64_t generation_ = 0;
    bool stop_ = false;
};

struct Settings {
    int bins;
    std::uint32_t max_leaf;
    double traversal_cost;
    double triangle_cost;
    unsigned threads; // >= 1
    std::uint32_t max_depth; // 1..RS_BVH_STACK_SIZE
};

// A subtree left for later: the placeholder node standing for it, and the task that builds it.
struct Deferred {
    std::uint32_t node;
    Task task;
    std::vector<gpu::BvhNode> nodes; // the subtree, with indices relative to its own root
};

// Bins refs[0, n) into `bins`, on all of the pool's threads when n is large.
void bin_node(const PrimRef* refs, std::uint32_t n, const BinMap& map, Bins& bins, Bins& odd, ThreadPool* pool,
              std::vector<std::unique_ptr<Bins>>& partial)
{
    if (!pool || n < kParallelBinMin) {
        bins.clear(map.bins);
        if (n < 256) {
            bins.add(refs, n, map);
        } else {
            odd.clear(map.bins);
            bins.add_alternating(refs, n, map, odd);
            bins.merge(odd, map.bins);
        }
        return;
    }
    const std::uint32_t chunks = pool->size();
    while (partial.size() < chunks)
        partial.push_back(std::make_unique<Bins>());
    const std::uint32_t step = (n + chunks - 1) / chunks;
    pool->run(chunks, [&](std::uint32_t c) {
        const std::uint32_t begin = std::min(n, c * step), end = std::min(n, begin + step);
        partial[c]->clear(map.bins);
        partial[c]->add(refs + begin, end - begin, map);
    });
    bins.clear(map.bins);
    for (std::uint32_t c = 0; c < chunks; ++c)
        bins.merge(*partial[c], map.bins);
}

// Builds the subtree of `root` into nodes (indices relative to nodes' start). With `deferred` given, tasks
// of at most defer_size primitives become placeholder nodes recorded there instead of being expanded; with
// `pool` given, large nodes are binned on its threads.
void build_subtree(PrimRef* refs, const Task& root, const Settings& settings, std::vector<gpu::BvhNode>& nodes,
                   std::uint32_t defer_size, std::vector<Deferred>* deferred, ThreadPool* pool)
{
    const std::uint32_t max_leaf = settings.max_leaf;
    // Bin slots: a task's bins live in the slot of its place on the stack. A node's children are pushed at
    // its own place (the second child) and the one above (the first), and the node's own bins are no
    // longer needed once the children's bounds are taken from them, so the children can be binned into
    // those two slots while the node is partitioned: one pass over the primitives per level instead of two.
    std::vector<std::unique_ptr<Bins>> slots;
    auto slot = [&](std::size_t i) -> Bins& {
        while (slots.size() <= i)
            slots.push_back(std::unique_ptr<Bins>(new Bins)); // not value-initialised: cleared as used
        return *slots[i];
    };
    std::unique_ptr<Bins> odd_bins(new Bins);
    std::vector<std::unique_ptr<Bins>> partial;
    std::vector<Task> stack;
    stack.push_back(root);
    stack.back().binned = false;
    while (!stack.empty()) {
        Task task = stack.back();
        stack.pop_back();
        const std::size_t place = stack.size();

        const std::uint32_t index = std::uint32_t(nodes.size());
        nodes.push_back(gpu::BvhNode{task.bounds.lo3(), 0u, task.bounds.hi3(), 0u});
        if (task.parent != kNoParent)
            nodes[task.parent].first = index;

        const std::uint32_t n = task.end - task.begin;
        if (deferred && n <= defer_size) {
            Deferred later{index, task, {}};
            later.task.parent = kNoParent; // its root is node 0 of its own array; splice links it
            later.task.binned = false;     // its bins, if any, are in this call's slots
            deferred->push_back(std::move(later));
            continue;
        }
        auto make_leaf = [&] {
            nodes[index].first = task.begin;
            nodes[index].count = n;
        };
        if (n == 1 || task.depth >= settings.max_depth) { // the depth rule guarantees n <= max_leaf here
            make_leaf();
            continue;
        }

        const bool sweep = n <= kSweepBelow;
        if (!sweep && !task.binned)
            task.map = BinMap(task.centroids, bins_for(n, settings.bins));
        const BinMap& map = task.map; // the sweep needs none
        std::array<std::uint32_t, kSweepMax> sweep_order;
        Split split;
        if (sweep) {
            // Float areas unless the node is large enough for their products to approach float's range.
            if (area(task.bounds) < 1e30)
                split = find_sweep_split(refs + task.begin, n, sweep_order, [](const Box& b) { return double(area_float(b)); });
            else
                split = find_sweep_split(refs + task.begin, n, sweep_order, [](const Box& b) { return area(b); });
        } else if (map.any_active()) {
            Bins& bins = slot(place);
            if (!task.binned)
                bin_node(refs + task.begin, n, map, bins, *odd_bins, pool, partial);
            if (area(task.bounds) < 1e30)
                split = bins.best_split(map, n, [](const Box& b) { return double(area_float(b)); });
            else
                split = bins.best_split(map, n, [](const Box& b) { return area(b); });
        }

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

        Task left{Box{}, Box{}, task.begin, 0, task.depth + 1, kNoParent};
        Task right{Box{}, Box{}, 0, task.end, task.depth + 1, index};
        bool use_sah = split.axis >= 0;
        if (use_sah) {
            const std::uint32_t larger = std::max(split.left_count, n - split.left_count);
            use_sah = task.depth + 1 + levels_needed(larger, max_leaf) <= settings.max_depth;
        }
        if (use_sah && sweep) {
            std::array<PrimRef, kSweepMax> sorted;
            for (std::uint32_t i = 0; i < n; ++i)
                sorted[i] = refs[task.begin + sweep_order[i]];
            std::copy_n(sorted.begin(), n, refs + task.begin);
            left.end = task.begin + split.left_count;
            right.begin = left.end;
            bound_range(refs, left);
            bound_range(refs, right);
        } else if (use_sah) {
            const int axis = split.axis;
            const int bin = split.bin;
            const Bins& own = slot(place);
            own.bounds(axis, 0, bin, left.bounds, left.centroids);
            own.bounds(axis, bin, map.bins, right.bounds, right.centroids);
            // Children binned here: those that will be binned at all, except where their own pass can run
            // on all threads or they are left for later.
            auto bin_here = [&](Task& child, std::uint32_t count) {
                child.binned = count > kSweepBelow && !(pool && count >= kParallelBinMin) && !(deferred && count <= defer_size);
                if (child.binned)
                    child.map = BinMap(child.centroids, bins_for(count, settings.bins));
                return child.binned;
            };
            Bins* left_bins = bin_here(left, split.left_count) ? &slot(place + 1) : nullptr;
            Bins* right_bins = bin_here(right, n - split.left_count) ? &slot(place) : nullptr;
            if (left_bins)
                left_bins->clear(left.map.bins);
            if (right_bins)
                right_bins->clear(right.map.bins);
            const std::uint32_t mid = partition_and_bin(refs, task.begin, task.end, map, axis, bin, left_bins, left.map,
                                                        right_bins, right.map);
            left.end = mid;
            right.begin = mid;
        } else {
            // Object median on the longest centroid axis; with all centroids equal any halving is as good.
            const std::uint32_t mid = task.begin + n / 2;
            const glm::vec3 extent = task.centroids.hi3() - task.centroids.lo3();
            if (extent.x > 0.0f || extent.y > 0.0f || extent.z > 0.0f) {
                const int axis = extent.x >= extent.y ? (extent.x >= extent.z ? 0 : 2) : (extent.y >= extent.z ? 1 : 2);
                std::nth_element(refs + task.begin, refs + mid, refs + task.end, [axis](const PrimRef& a, const PrimRef& b) {
                    alignas(16) float ca[4], cb[4];
                    a.centroid().store(ca);
                    b.centroid().store(cb);
                    return ca[axis] < cb[axis];
                });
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

// Builds the deferred subtrees on the pool's threads, largest first. They own disjoint ranges of refs, so
// they partition it concurrently without locks; the result does not depend on the thread count or scheduling.
void build_deferred(PrimRef* refs, const Settings& settings, std::vector<Deferred>& deferred, ThreadPool& pool)
{
    std::vector<std::uint32_t> by_size(deferred.size());
    for (std::uint32_t i = 0; i < by_size.size(); ++i)
        by_size[i] = i;
    std::sort(by_size.begin(), by_size.end(), [&](std::uint32_t a, std::uint32_t b) {
        const std::uint32_t na = deferred[a].task.end - deferred[a].task.begin;
        const std::uint32_t nb = deferred[b].task.end - deferred[b].task.begin;
        return na != nb ? na > nb : a < b;
    });
    pool.run(std::uint32_t(by_size.size()), [&](std::uint32_t k) {
        Deferred& d = deferred[by_size[k]];
        d.nodes.reserve(d.task.end - d.task.begin);
        build_subtree(refs, d.task, settings, d.nodes, 0, nullptr, nullptr);
    });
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

namespace {

// Both overloads: box_of(t, lo, hi) bounds primitive t and says whether the bounds are finite. The records are
// made in the same pass, so a triangle mesh is read once and no array of boxes is written.
template <class BoxOf>
Bvh build_binned(std::size_t count, BoxOf box_of, const BvhBuildOptions& options)
{
    const unsigned all_threads = std::min(std::max(std::thread::hardware_concurrency(), 1u), 16u);
    const Settings settings{std::clamp(options.bins, 2, kMaxBins), std::uint32_t(std::max(options.max_leaf_size, 1)),
                            options.traversal_cost, options.triangle_cost,
                            options.threads > 0 ? std::min(unsigned(options.threads), 16u) : all_threads,
                            std::clamp<std::uint32_t>(options.max_depth, 1u, gpu::RS_BVH_STACK_SIZE)};

    // Primitives with a non-finite bound are left out: they cannot be hit (the watertight test yields NaN
    // or no hit) and their bounds would poison every box above them.
    std::vector<PrimRef> refs;
    refs.reserve(count);
    Task root{Box{}, Box{}, 0, 0, 1, kNoParent};
    for (std::size_t t = 0; t < count; ++t) {
        glm::vec3 lo, hi;
        if (!box_of(t, lo, hi))
            continue;
        PrimRef r;
        const auto id = std::uint32_t(t);
        r.lo[0] = lo.x, r.lo[1] = lo.y, r.lo[2] = lo.z;
        std::memcpy(&r.lo[3], &id, sizeof(id));
        r.hi[0] = hi.x, r.hi[1] = hi.y, r.hi[2] = hi.z, r.hi[3] = 0.0f;
        add_to(root, r);
        refs.push_back(r);
    }

    Bvh bvh;
    if (refs.empty()) {
        bvh.nodes.push_back(gpu::BvhNode{glm::vec3(0.0f), 0u, glm::vec3(0.0f), 0u});
        return bvh;
    }
    root.end = std::uint32_t(refs.size());
    if (1 + levels_needed(root.end, settings.max_leaf) > settings.max_depth)
        throw std::length_error(std::to_string(root.end) + " primitives need a BVH deeper than " +
                                std::to_string(settings.max_depth) + " levels with leaves of at most " +
                                std::to_string(settings.max_leaf) + " (the traversal stack's bound)");

    // Large inputs: build the top levels here, then the subtrees below them in parallel. Subtrees of at
    // most 1/32 of the input give enough pieces to balance uneven SAH splits across threads.
    const std::uint32_t n = root.end;
    if (n >= kParallelMin && settings.threads > 1) {
        std::vector<gpu::BvhNode> top;
        std::vector<Deferred> deferred;
        ThreadPool pool(settings.threads);
        build_subtree(refs.data(), root, settings, top, n / 32, &deferred, &pool);
        build_deferred(refs.data(), settings, deferred, pool);
        bvh.nodes = splice(top, deferred);
    } else {
        bvh.nodes.reserve(n);
        build_subtree(refs.data(), root, settings, bvh.nodes, 0, nullptr, nullptr);
    }

    bvh.prim_order.resize(refs.size());
    for (std::size_t i = 0; i < refs.size(); ++i)
        bvh.prim_order[i] = refs[i].id();
    return bvh;
}

} // namespace

Bvh build_bvh(std::span<const glm::vec3> positions, const BvhBuildOptions& options)
{
    if (options.builder == BvhBuilder::full_sweep) {
        const std::vector<PrimitiveBox> boxes = triangle_boxes(positions);
        return build_bvh_full_sweep(boxes, options);
    }
    // The bounds of triangle_boxes: glm::min and max can drop a NaN, so the check comes first.
    return build_binned(positions.size() / 3, [&](std::size_t t, glm::vec3& lo, glm::vec3& hi) {
        const glm::vec3& a = positions[3 * t];
        const glm::vec3& b = positions[3 * t + 1];
        const glm::vec3& c = positions[3 * t + 2];
        if (!finite(a) || !finite(b) || !finite(c))
            return false;
        lo = glm::min(a, glm::min(b, c));
        hi = glm::max(a, glm::max(b, c));
        return true;
    }, options);
}

Bvh build_bvh(std::span<const PrimitiveBox> boxes, const BvhBuildOptions& options)
{
    if (options.builder == BvhBuilder::full_sweep)
        return build_bvh_full_sweep(boxes, options);
    return build_binned(boxes.size(), [&](std::size_t t, glm::vec3& lo, glm::vec3& hi) {
        lo = boxes[t].lo;
        hi = boxes[t].hi;
        return finite(lo) && finite(hi);
    }, options);
}

} // namespace rs
