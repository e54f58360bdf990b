// The pool the BVH build and collapse share their work out to (bvh/thread_pool.h): every index runs once,
// and an exception thrown by a job, on a helper thread or on the caller, comes back out of run() on the
// calling thread instead of ending the process, with the pool still usable afterwards.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <new>
#include <stdexcept>
#include <thread>
#include <vector>

#include "bvh/thread_pool.h"

namespace rs {
namespace {

TEST(ThreadPool, RunsEveryIndexOnce)
{
    ThreadPool pool(4);
    std::vector<std::atomic<int>> runs(1000);
    pool.run(std::uint32_t(runs.size()), [&](std::uint32_t i, unsigned worker) {
        EXPECT_LT(worker, pool.size());
        ++runs[i];
    });
    for (std::size_t i = 0; i < runs.size(); ++i)
        EXPECT_EQ(runs[i].load(), 1) << "index " << i;
}

// Runs that follow each other at once (the helpers still polling) and runs after a pause longer than the
// polling (the helpers asleep) each run every index once and return only after all of them.
TEST(ThreadPool, RunsBackToBackAndAfterItsThreadsHaveSlept)
{
    ThreadPool pool(3);
    std::vector<std::atomic<int>> runs(64);
    for (int round = 0; round < 2000; ++round) {
        pool.run(std::uint32_t(runs.size()), [&](std::uint32_t i, unsigned) { ++runs[i]; });
        for (std::size_t i = 0; i < runs.size(); ++i)
            ASSERT_EQ(runs[i].load(), round + 1) << "index " << i << ", back-to-back round " << round;
    }
    for (int round = 0; round < 5; ++round) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        std::atomic<int> ran{0};
        pool.run(16, [&](std::uint32_t, unsigned) {
            std::this_thread::sleep_for(std::chrono::microseconds(300)); // outlasts the caller's polling
            ++ran;
        });
        EXPECT_EQ(ran.load(), 16) << "after a pause, round " << round;
    }
}

TEST(ThreadPool, CarriesAJobsExceptionBackToTheCaller)
{
    ThreadPool pool(4);
    for (unsigned thrower : {0u, 1u}) { // the calling thread, then a helper thread
        std::atomic<bool> thrown{false};
        std::atomic<std::uint32_t> ran{0};
        const auto job = [&](std::uint32_t, unsigned worker) {
            ++ran;
            // Every thread waits a little, so that the helper threads take indices too.
            std::this_thread::sleep_for(std::chrono::microseconds(200));
            if (thrower == 0 ? worker == 0 : worker != 0)
                if (!thrown.exchange(true))
                    throw std::bad_alloc();
        };
        if (thrower == 1 && pool.size() == 1)
            continue; // no helper thread could be started here
        EXPECT_THROW(pool.run(100000, job), std::bad_alloc) << (thrower == 0 ? "caller" : "helper");
        EXPECT_TRUE(thrown.load());
        // The failure stopped the handing out of indices: far fewer than all ran.
        EXPECT_LT(ran.load(), 100000u);
    }
    // The pool is usable again, and a run without a failure does not rethrow the old one.
    std::atomic<std::uint32_t> ran{0};
    EXPECT_NO_THROW(pool.run(64, [&](std::uint32_t, unsigned) { ++ran; }));
    EXPECT_EQ(ran.load(), 64u);
}

TEST(ThreadPool, ForEachIndexPassesExceptionsOnWithAndWithoutAPool)
{
    ThreadPool pool(2);
    for (ThreadPool* p : {static_cast<ThreadPool*>(nullptr), &pool})
        EXPECT_THROW(for_each_index(p, 10, [](std::uint32_t i) {
            if (i == 3)
                throw std::runtime_error("job 3");
        }),
                     std::runtime_error);
}

} // namespace
} // namespace rs
