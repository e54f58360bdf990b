#include "gpu/host_allocation.h"

#include <cstdint>
#include <string>

#include "gpu/vk_check.h"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace rs {

bool HostAllocation::supported()
{
#if defined(__linux__)
    return true;
#else
    return false;
#endif
}

#if defined(__linux__)
HostAllocation::HostAllocation(std::size_t bytes, std::size_t granularity)
    : size_((bytes + granularity - 1) & ~(granularity - 1))
{
    // Over-allocate by one huge page and trim both ends, so that the start is 2 MiB aligned: only whole,
    // aligned 2 MiB extents can be backed by huge pages. The tail past the last whole extent keeps 4 KiB pages.
    const std::size_t reserved = size_ + kAlignment;
    void* raw = mmap(nullptr, reserved, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (raw == MAP_FAILED)
        throw GpuError("mmap of " + std::to_string(reserved) + " bytes for device memory failed");
    const auto base = reinterpret_cast<std::uintptr_t>(raw);
    const std::uintptr_t start = (base + kAlignment - 1) & ~std::uintptr_t(kAlignment - 1);
    const std::size_t head = start - base, tail = reserved - head - size_;
    if (head)
        munmap(raw, head);
    if (tail)
        munmap(reinterpret_cast<void*>(start + size_), tail);
    data_ = reinterpret_cast<void*>(start);
    // Advice only: a kernel without transparent huge pages (or with them "never") maps 4 KiB pages instead.
    (void)madvise(data_, size_, MADV_HUGEPAGE);
}

HostAllocation::~HostAllocation()
{
    if (data_)
        munmap(data_, size_);
}
#else
HostAllocation::HostAllocation(std::size_t, std::size_t)
{
    throw GpuError("host allocations for device memory are only made on Linux");
}

HostAllocation::~HostAllocation() = default;
#endif

HostAllocation::HostAllocation(HostAllocation&& other) noexcept : data_(other.data_), size_(other.size_)
{
    other.data_ = nullptr;
    other.size_ = 0;
}

} // namespace rs
