// Host memory that a CPU device (lavapipe) imports as device memory (VK_EXT_external_memory_host), so that
// raystack, not the driver, chooses how it is mapped: aligned to and advised for 2 MiB pages.
//
// Why: on a CPU device every node and triangle fetch of a traversal is a host memory access, and a scene of
// millions of triangles spreads them over hundreds of MiB. With 4 KiB pages nearly every fetch also misses
// the TLB (a few thousand entries cover a few MiB); transparent huge pages cover 512 times as much per
// entry. The driver's own allocations get 4 KiB pages wherever the kernel's transparent_hugepage setting is
// "madvise" (Debian's default). docs/benchmarks.md has the before and after.
#pragma once

#include <cstddef>

namespace rs {

class HostAllocation {
public:
    static constexpr std::size_t kAlignment = std::size_t{2} << 20; // x86-64's and AArch64's (4 KiB granule) large page

    // At least `bytes`, rounded up to a multiple of `granularity` (a power of two, at most kAlignment),
    // zero-filled on first touch. Throws GpuError when the memory cannot be mapped.
    HostAllocation(std::size_t bytes, std::size_t granularity);
    ~HostAllocation();
    HostAllocation(HostAllocation&& other) noexcept;
    HostAllocation& operator=(HostAllocation&&) = delete;
    HostAllocation(const HostAllocation&) = delete;

    void* data() const { return data_; }
    std::size_t size() const { return size_; } // the rounded size
    // Whether this platform can map memory this way at all (Linux); elsewhere the constructor throws.
    static bool supported();

private:
    void* data_ = nullptr;
    std::size_t size_ = 0;
};

} // namespace rs
