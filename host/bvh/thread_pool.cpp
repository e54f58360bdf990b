#include "bvh/thread_pool.h"

#include <algorithm>
#include <chrono>
#include <system_error>
#include <utility>

namespace rs {

unsigned build_threads(int requested)
{
    const unsigned all = std::min(std::max(std::thread::hardware_concurrency(), 1u), 16u);
    return requested > 0 ? std::min(unsigned(requested), 16u) : all;
}

ThreadPool::ThreadPool(unsigned threads)
{
    try {
        for (unsigned t = 1; t < threads; ++t)
            helpers_.emplace_back([this, t] { serve(t); });
    } catch (const std::system_error&) {
        // Fewer threads than asked for: the ones running, the caller included, share all the work.
    }
}

ThreadPool::~ThreadPool()
{
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : helpers_)
        t.join();
}

namespace {

// How long a thread that has run out of work polls for more before it sleeps. A builder's parallel steps
// come tens to hundreds of microseconds apart, and waking a sleeping thread costs about as much
// (a futex wake and a reschedule; 40-65 us a fork-join on a 2-core virtual machine, measured). The polling
// yields the processor now and then, so that a thread waiting to run on the same core (a helper just
// started, another process's) is not kept off it: without that, making a pool and running one job took
// 300 us instead of 60 here.
constexpr auto kSpin = std::chrono::microseconds(200);

void relax()
{
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#else
    std::this_thread::yield();
#endif
}

template <class Done>
bool spin_until(Done done)
{
    const auto start = std::chrono::steady_clock::now();
    for (unsigned k = 1;; ++k) {
        if (done())
            return true;
        relax();
        if ((k & 63) == 0) {
            if (std::chrono::steady_clock::now() - start > kSpin)
                return false;
            std::this_thread::yield();
        }
    }
}

} // namespace

void ThreadPool::run(std::uint32_t count, const std::function<void(std::uint32_t, unsigned)>& job)
{
    {
        std::lock_guard<std::mutex> lock(mutex_);
        job_ = &job;
        count_ = count;
        next_ = 0;
        failure_ = nullptr;
        working_ = unsigned(helpers_.size());
        generation_.fetch_add(1, std::memory_order_release);
    }
    wake_.notify_all();
    work(job, count, 0);
    if (!spin_until([this] { return working_.load(std::memory_order_acquire) == 0; })) {
        std::unique_lock<std::mutex> lock(mutex_);
        done_.wait(lock, [this] { return working_.load() == 0; });
    }
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = nullptr;
    if (failure_)
        std::rethrow_exception(std::exchange(failure_, nullptr));
}

void ThreadPool::work(const std::function<void(std::uint32_t, unsigned)>& job, std::uint32_t count, unsigned worker)
{
    try {
        for (std::uint32_t i; (i = next_.fetch_add(1)) < count;)
            job(i, worker);
    } catch (...) {
        next_ = count; // no further indices: the run is failing
        std::lock_guard<std::mutex> lock(mutex_);
        if (!failure_)
            failure_ = std::current_exception();
    }
}

void ThreadPool::serve(unsigned worker)
{
    std::uint64_t seen = 0;
    for (;;) {
        spin_until([&] { return stop_.load(std::memory_order_relaxed) || generation_.load(std::memory_order_acquire) != seen; });
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_)
            return;
        seen = generation_;
        const std::function<void(std::uint32_t, unsigned)>* job = job_;
        const std::uint32_t count = count_;
        lock.unlock();
        work(*job, count, worker);
        if (working_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
            lock.lock(); // so that the caller is either before its check of working_ or waiting
            done_.notify_one();
        }
    }
}

void for_each_index(ThreadPool* pool, std::uint32_t count, const std::function<void(std::uint32_t)>& body)
{
    if (!pool) {
        for (std::uint32_t i = 0; i < count; ++i)
            body(i);
        return;
    }
    pool->run(count, [&](std::uint32_t i, unsigned) { body(i); });
}

} // namespace rs
