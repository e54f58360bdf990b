// The threads a BVH build or collapse shares its work out to.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace rs {

// The threads to use when asked for `requested` (0: all hardware threads), at most 16.
unsigned build_threads(int requested);

// A fixed set of helper threads. run(count, job) calls job(i, worker) for every i in [0, count) on the
// helpers and the calling thread and returns when all calls are done; worker (< size(), 0 for the caller)
// names the thread, so that a job can keep scratch memory per thread. Which thread takes which i must not
// matter to the result: the builders' trees are the same for any thread count. A job may throw: the first
// exception (on any thread) stops the handing out of further indices, and run() rethrows it on the calling
// thread once the calls already started have returned, so that out of memory inside a parallel build
// reaches the caller's error handling instead of ending the process (std::terminate).
// Threads without work poll for the next run for a fraction of a millisecond before they sleep, and the
// caller polls for the helpers' end the same way: a builder's fork-joins come that close together, and a
// sleeping thread takes longer to wake (thread_pool.cpp).
class ThreadPool {
public:
    explicit ThreadPool(unsigned threads);
    ~ThreadPool();
    ThreadPool(const ThreadPool&) = delete;
    ThreadPool& operator=(const ThreadPool&) = delete;

    unsigned size() const { return unsigned(helpers_.size()) + 1; }
    void run(std::uint32_t count, const std::function<void(std::uint32_t, unsigned)>& job);

private:
    void work(const std::function<void(std::uint32_t, unsigned)>& job, std::uint32_t count, unsigned worker);
    void serve(unsigned worker);

    std::vector<std::thread> helpers_;
    std::mutex mutex_;
    std::condition_variable wake_, done_;
    const std::function<void(std::uint32_t, unsigned)>* job_ = nullptr; // under mutex_
    std::uint32_t count_ = 0;                                           // under mutex_
    std::atomic<std::uint32_t> next_{0};
    std::exception_ptr failure_; // the first exception a job threw in this run (under mutex_)
    std::atomic<unsigned> working_{0};
    std::atomic<std::uint64_t> generation_{0}; // written under mutex_, read by spinning helpers without it
    std::atomic<bool> stop_{false};
};

// Calls body(i) for every i in [0, count) on `pool`, or on the calling thread when pool is null.
void for_each_index(ThreadPool* pool, std::uint32_t count, const std::function<void(std::uint32_t)>& body);

} // namespace rs
