#pragma once
/// \file
/// A fixed pool of worker threads kept warm between renders.

#include <algorithm>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace tessera::scene {

/// Runs `parallelFor` jobs on `threadCount` threads: the calling thread plus threadCount − 1
/// workers. One job at a time; parallelFor() blocks until every index has run.
/// Thread-safety: parallelFor() must not be called concurrently on one pool.
class ThreadPool {
  public:
    explicit ThreadPool(uint32_t threadCount);
    ~ThreadPool();
    ThreadPool(const ThreadPool&) = delete;
    ThreadPool& operator=(const ThreadPool&) = delete;

    uint32_t threadCount() const { return static_cast<uint32_t>(mWorkers.size()) + 1; }
    /// The threads a parallelFor with `maxThreads` (0 = all) runs on.
    uint32_t threadsFor(uint32_t maxThreads) const {
        return maxThreads == 0 ? threadCount() : std::min(maxThreads, threadCount());
    }

    /// Calls fn(index, threadIndex) for every index in [0, count), spread over at most
    /// `maxThreads` threads (0 = all). threadIndex is in [0, threadCount()) and identifies the
    /// thread, so callers can keep per-thread scratch state. Indices are handed out one by one.
    void parallelFor(uint32_t count, uint32_t maxThreads,
                     const std::function<void(uint32_t index, uint32_t threadIndex)>& fn);

  private:
    void workerLoop(uint32_t threadIndex);
    void runShare(uint32_t threadIndex);

    std::vector<std::thread> mWorkers;
    std::mutex mMutex;
    std::condition_variable mWake;
    std::condition_variable mDone;
    const std::function<void(uint32_t, uint32_t)>* mJob = nullptr;
    uint32_t mCount = 0;
    uint32_t mNext = 0; ///< next index to hand out (guarded by mMutex)
    uint32_t mActiveWorkers = 0;
    uint32_t mJobWorkers = 0; ///< workers taking part in the current job
    uint64_t mGeneration = 0;
    bool mStopping = false;
};

} // namespace tessera::scene
