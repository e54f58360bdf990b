#include "bench/cpu_tracer.h"

#include <algorithm>
#include <atomic>
#include <limits>
#include <thread>

#include "bvh/bvh_traversal.h"
#include "bvh/wide_traversal.h"

namespace rs::bench {

unsigned hardware_threads() { return std::max(1u, std::thread::hardware_concurrency()); }

void parallel_chunks(std::size_t count, unsigned threads, const std::function<void(std::size_t, std::size_t)>& body)
{
    if (threads == 0)
        threads = hardware_threads();
    // Small chunks taken in turn balance rays of very different cost (a miss against a deep hit).
    constexpr std::size_t chunk = 1024;
    std::atomic<std::size_t> next{0};
    auto work = [&] {
        for (std::size_t begin; (begin = next.fetch_add(chunk)) < count;)
            body(begin, std::min(count, begin + chunk));
    };
    std::vector<std::thread> pool;
    for (unsigned t = 1; t < threads; ++t)
        pool.emplace_back(work);
    work();
    for (std::thread& t : pool)
        t.join();
}

std::vector<gpu::TraceHit> trace_on_cpu(const TracedScene& scene, std::span<const gpu::TraceRay> rays, bool any_hit,
                                        unsigned threads, CpuTree tree)
{
    std::vector<gpu::TraceHit> hits(rays.size(), gpu::TraceHit{std::numeric_limits<float>::infinity(), gpu::RS_TRACE_MISS});
    parallel_chunks(rays.size(), threads, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
            const gpu::TraceRay& r = rays[i];
            const Ray ray{r.origin, r.direction, r.t_min, r.t_max};
            if (tree == CpuTree::wide) {
                if (auto hit = trace_wide(scene.wide_nodes, scene.triangles, ray, any_hit))
                    hits[i] = {any_hit ? r.t_max : hit->t, any_hit ? 0u : scene.triangles[hit->triangle].source};
            } else if (any_hit) {
                if (trace_any(scene.bvh, scene.triangles, ray))
                    hits[i] = {r.t_max, 0u};
            } else if (auto hit = trace_closest(scene.bvh, scene.triangles, ray)) {
                hits[i] = {hit->t, scene.triangles[hit->triangle].source};
            }
        }
    });
    return hits;
}

} // namespace rs::bench
