// CPU traversal of host/bvh over a ray batch on several threads: over the binary tree (bvh_traversal.h),
// the reference the GPU kernel is checked against, independent of the 4-wide collapse; or over the GPU's
// 4-wide nodes with the GPU's loop (wide_traversal.h, the same arithmetic as shaders/lib/traverse.glsl
// compiled as native C++), the "same inner loop, native" figure the benchmark sets beside lavapipe's.
#pragma once

#include <functional>
#include <span>
#include <vector>

#include "bench/traced_scene.h"
#include "shared/trace_layout.h"

namespace rs::bench {

// Results in the trace kernel's convention (shared/trace_layout.h): input-order primitive ids, misses as
// (+inf, RS_TRACE_MISS), any-hit reporting (t_max, 0). threads == 0: all hardware threads.
enum class CpuTree { binary, wide };
std::vector<gpu::TraceHit> trace_on_cpu(const TracedScene& scene, std::span<const gpu::TraceRay> rays, bool any_hit,
                                        unsigned threads = 0, CpuTree tree = CpuTree::binary);

// Runs body(begin, end) over [0, count) split in contiguous chunks on `threads` threads (0: all hardware
// threads), the calling thread included.
void parallel_chunks(std::size_t count, unsigned threads, const std::function<void(std::size_t, std::size_t)>& body);
unsigned hardware_threads();

} // namespace rs::bench
