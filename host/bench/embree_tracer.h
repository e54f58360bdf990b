// Intel Embree 3 (Debian's libembree-dev) as the benchmark's CPU peer: it builds its own BVH over the same
// triangles and traces the same ray batches, single rays (rtcIntersect1 / rtcOccluded1) or 8-ray packets
// (rtcIntersect8 / rtcOccluded8), on std::threads. Optional at build time (RAYSTACK_HAVE_EMBREE): without
// it, embree_available() is false and constructing an EmbreeTracer throws.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "shared/trace_layout.h"

namespace rs::bench {

bool embree_available();
// "Embree 3.13.5, isa=avx2", or why there is none.
std::string embree_description();

enum class EmbreeApi {
    single,  // rtcIntersect1 / rtcOccluded1, one ray at a time: the peer of one ray per GPU lane
    packet8, // rtcIntersect8 / rtcOccluded8 over 8 consecutive rays of the batch
};
const char* embree_api_name(EmbreeApi api); // "embree1", "embree8"

class EmbreeTracer {
public:
    // A device limited to `build_threads` threads (0: all) with isa=avx2, and a scene over `positions`
    // (three per triangle) built at RTC_BUILD_QUALITY_MEDIUM. Throws std::runtime_error with Embree's error.
    // robust: RTC_SCENE_FLAG_ROBUST, Embree's watertight mode ("avoid optimizations that reduce arithmetic
    // accuracy"), slower; its default test can let a ray slip through an edge shared by two triangles.
    EmbreeTracer(std::span<const glm::vec3> positions, unsigned build_threads = 0, bool robust = false);
    ~EmbreeTracer();
    EmbreeTracer(const EmbreeTracer&) = delete;
    EmbreeTracer& operator=(const EmbreeTracer&) = delete;

    // Rebuilds the scene from scratch (new scene object) and returns the seconds rtcCommitScene took.
    double rebuild();
    // The CPU time of the process (all threads) during the last rtcCommitScene, seconds: with one build
    // thread the build's own work, which a loaded machine does not inflate the way it does wall-clock time.
    double last_build_cpu_seconds() const;
    // Bytes Embree allocated for the scene (its memory monitor), after the last build.
    std::uint64_t scene_bytes() const;

    // Traces every ray on `threads` threads (0: all) into `hits` (resized), in the trace kernel's convention
    // (shared/trace_layout.h); returns the wall-clock seconds.
    double trace(std::span<const gpu::TraceRay> rays, bool any_hit, EmbreeApi api, unsigned threads,
                 std::vector<gpu::TraceHit>& hits) const;

private:
    struct State;
    std::unique_ptr<State> state_;
};

} // namespace rs::bench
