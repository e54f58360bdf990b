// The benchmark's host-side random numbers: SplitMix64 (Steele, Lea and Flood, "Fast Splittable
// Pseudorandom Number Generators", OOPSLA 2014), with its own conversion to floats, because the standard
// library's distributions are implementation-defined and the generated scenes and ray batches must be the
// same on every platform for a given seed.
#pragma once

#include <cstdint>

namespace rs::bench {

class RandomStream {
public:
    explicit RandomStream(std::uint64_t seed) : state_(seed) {}
    std::uint64_t next_u64()
    {
        std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    }
    // Uniform in [0, 1), 24 bits, exactly representable.
    float next_float() { return float(next_u64() >> 40) * (1.0f / 16777216.0f); }
    float uniform(float lo, float hi) { return lo + (hi - lo) * next_float(); }

private:
    std::uint64_t state_;
};

} // namespace rs::bench
