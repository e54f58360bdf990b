// The integrators raystack offers; each is one compute shader shaders/<name>.comp.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rs {

struct PackedScene;

struct IntegratorInfo {
    std::string name;
    std::string summary;
    // The most samples per pixel one dispatch may take. Mesa 22.3's lavapipe ends every loop of an
    // invocation once the loops together have run 65535 iterations (gallivm's loop limiter), which drops
    // the rest of a long sample loop silently; an integrator whose samples iterate a lot (path: up to 16
    // segments, each a BVH traversal) keeps its dispatches short. The renderer records a submission's
    // samples as several dispatches of at most samples_per_dispatch(), so it costs no extra submissions,
    // but each dispatch costs lavapipe a wake-up of its threads. 0: not bounded here.
    std::uint32_t max_segments = 0; // the most path segments (closest-hit rays in sequence) of one sample
};

// The most samples per pixel one dispatch of `integrator` should take on `scene`: all that a submission
// holds, or for an integrator with max_segments as many as keep a sample's worst case (max_segments
// segments, each a closest-hit and up to 2 + lights shadow rays that visit every node, twice with the
// while-while loop, and every triangle) under 65535 loop iterations, but at least 4: rays in large scenes
// visit a small fraction of the tree. An invocation cut short anyway is counted
// (RenderCounts::truncated_invocations).
std::uint32_t samples_per_dispatch(const std::string& integrator, const PackedScene& scene);

const std::vector<IntegratorInfo>& integrators();
bool is_integrator(const std::string& name);
const IntegratorInfo& integrator_info(const std::string& name); // throws std::out_of_range when unknown

} // namespace rs
