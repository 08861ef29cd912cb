#include "tessera/scene/thread_pool.h"

#include <algorithm>

namespace tessera::scene {

ThreadPool::ThreadPool(uint32_t threadCount) {
    for (uint32_t i = 1; i < threadCount; ++i)
        mWorkers.emplace_back([this, i] { workerLoop(i); });
}

ThreadPool::~ThreadPool() {
    {
        std::lock_guard lock(mMutex);
        mStopping = true;
    }
    mWake.notify_all();
    for (auto& t : mWorkers)
        t.join();
}

void ThreadPool::runShare(uint32_t threadIndex) {
    for (;;) {
        uint32_t index;
        {
            std::lock_guard lock(mMutex);
            if (mNext >= mCount) return;
            index = mNext++;
        }
        (*mJob)(index, threadIndex);
    }
}

void ThreadPool::workerLoop(uint32_t threadIndex) {
    uint64_t seen = 0;
    for (;;) {
        {
            std::unique_lock lock(mMutex);
            mWake.wait(lock, [&] {
                return mStopping || (mGeneration != seen && threadIndex <= mJobWorkers);
            });
            if (mStopping) return;
            seen = mGeneration;
            ++mActiveWorkers;
        }
        runShare(threadIndex);
        {
            std::lock_guard lock(mMutex);
            --mActiveWorkers;
        }
        mDone.notify_all();
    }
}

void ThreadPool::parallelFor(uint32_t count, uint32_t maxThreads,
                             const std::function<void(uint32_t, uint32_t)>& fn) {
    if (count == 0) return;
    const uint32_t threads = threadsFor(maxThreads);
    if (threads <= 1 || count == 1) {
        for (uint32_t i = 0; i < count; ++i)
            fn(i, 0);
        return;
    }
    {
        std::lock_guard lock(mMutex);
        mJob = &fn;
        mCount = count;
        mNext = 0;
        mJobWorkers = threads - 1;
        ++mGeneration;
    }
    mWake.notify_all();
    runShare(0);
    std::unique_lock lock(mMutex);
    // Workers that woke late find no indices left and return at once; wait for all that started.
    mDone.wait(lock, [&] { return mActiveWorkers == 0 && mNext >= mCount; });
    mJob = nullptr;
}

} // namespace tessera::scene
