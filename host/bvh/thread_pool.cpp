#include "bvh/thread_pool.h"

#include <algorithm>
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

void ThreadPool::run(std::uint32_t count, const std::function<void(std::uint32_t, unsigned)>& job)
{
    {
        std::lock_guard<std::mutex> lock(mutex_);
        job_ = &job;
        count_ = count;
        next_ = 0;
        failure_ = nullptr;
        working_ = unsigned(helpers_.size());
        ++generation_;
    }
    wake_.notify_all();
    work(job, count, 0);
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return working_ == 0; });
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
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_)
            return;
        seen = generation_;
        const std::function<void(std::uint32_t, unsigned)>* job = job_;
        const std::uint32_t count = count_;
        lock.unlock();
        work(*job, count, worker);
        lock.lock();
        if (--working_ == 0)
            done_.notify_one();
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
