// One inner loop run both ways: on the Vulkan device (shaders/bench_loop.comp) and as native C++ on the
// host's threads, over the same rays and primitives with the same arithmetic (shared/intersect.h). Every
// ray tests every primitive of a small set, several passes, so memory plays no part: the ratio is what the
// device's code generation and scheduling cost against the host compiler's (for lavapipe: LLVM's
// vectorisation of 8 invocations per AVX2 register against scalar C++ per ray).
#pragma once

#include <cstdint>

#include "bench/measurement.h"
#include "gpu/vulkan_context.h"

namespace rs::bench {

enum class LoopKind { boxes, triangles };
const char* loop_kind_name(LoopKind kind); // "slab test", "watertight triangle test"

struct InnerLoopResult {
    Measurement gpu;         // million tests per second
    Measurement cpu_one;     // native, one thread
    Measurement cpu_all;     // native, all hardware threads
    std::uint64_t gpu_hits = 0; // hits counted by each side, which must be equal
    std::uint64_t cpu_hits = 0;
};

// rays x primitives x passes tests per repeat.
InnerLoopResult run_inner_loop(const VulkanContext& context, LoopKind kind, std::uint32_t rays, std::uint32_t primitives,
                               std::uint32_t passes, int repeats);

} // namespace rs::bench
