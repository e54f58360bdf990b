// `raystack bench --mesh FILE --rays FILE [--any-hit] [--reorder] [--out FILE]`: traces a batch given from outside
// (batch_files.h) on the GPU kernel, so that raystack and another tracer can be compared on bit-identical
// input. Prints Mrays/s (median of repeats), the hit count and the sum of hit distances.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <ostream>

namespace rs::bench {

struct ExternalBatchOptions {
    std::filesystem::path mesh;
    std::filesystem::path rays;
    bool any_hit = false;
    bool reorder = false;      // trace the rays sorted by origin on the GPU, the sort timed (bench/ray_order.h)
    std::filesystem::path out; // empty: no hit file
    int repeats = 5;
    std::optional<std::uint32_t> device;
    bool validate = false;
};

// 0 on success; 1 after one "raystack: error: ..." line on `log` (a malformed file, a device error).
int run_external_batch(const ExternalBatchOptions& options, std::ostream& out, std::ostream& log);

} // namespace rs::bench
