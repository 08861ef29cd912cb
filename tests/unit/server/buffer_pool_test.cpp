// The tile buffer pool: reuse of same-sized buffers, its bounds, and buffers outliving it.
#include "tessera/server/buffer_pool.h"

#include <gtest/gtest.h>
#include <thread>

namespace tessera::server {
namespace {

TEST(BufferPool, ReturnedBufferIsReusedForTheSameSize) {
    auto pool = std::make_shared<BufferPool>(4, 1 << 20);
    const uint8_t* first = nullptr;
    {
        PooledBuffer a = pool->acquire(4096);
        ASSERT_EQ(a.size(), 4096u);
        first = a.data();
    }
    EXPECT_EQ(pool->stats().freeBuffers, 1u);
    PooledBuffer b = pool->acquire(4096);
    EXPECT_EQ(b.data(), first);
    PooledBuffer c = pool->acquire(100); // another size: a new buffer
    EXPECT_EQ(c.size(), 100u);
    const BufferPool::Stats stats = pool->stats();
    EXPECT_EQ(stats.hits, 1u);
    EXPECT_EQ(stats.misses, 2u);
    EXPECT_EQ(stats.freeBuffers, 0u);
}

TEST(BufferPool, KeepsAtMostItsCountAndBytes) {
    auto pool = std::make_shared<BufferPool>(2, 10'000);
    {
        std::vector<PooledBuffer> held;
        for (int i = 0; i < 5; ++i)
            held.push_back(pool->acquire(3000));
    }
    EXPECT_EQ(pool->stats().freeBuffers, 2u);
    EXPECT_LE(pool->stats().freeBytes, 10'000u);
    { PooledBuffer big = pool->acquire(20'000); } // over the byte bound: freed, not kept
    EXPECT_EQ(pool->stats().freeBuffers, 2u);
    auto none = std::make_shared<BufferPool>(0, 0);
    { PooledBuffer b = none->acquire(10); }
    EXPECT_EQ(none->stats().freeBuffers, 0u);
}

TEST(BufferPool, CopiesAndBuffersOutlivingThePoolAreFreedNormally) {
    PooledBuffer outlives;
    PooledBuffer copy;
    {
        auto pool = std::make_shared<BufferPool>(4, 1 << 20);
        outlives = pool->acquire(64);
        outlives.data()[0] = 7;
        copy = outlives;
        EXPECT_EQ(copy.data()[0], 7);
        EXPECT_NE(copy.data(), outlives.data());
        {
            PooledBuffer moved = std::move(copy);
            copy = std::move(moved);
        }
        EXPECT_EQ(pool->stats().freeBuffers, 0u); // the copy is not the pool's
    }
    EXPECT_EQ(outlives.size(), 64u); // destroyed after its pool: no crash (ASan checks)
}

TEST(BufferPool, ConcurrentAcquireAndRelease) {
    auto pool = std::make_shared<BufferPool>(8, 1 << 20);
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
        threads.emplace_back([&pool] {
            for (int i = 0; i < 2000; ++i) {
                PooledBuffer b = pool->acquire(1024);
                b.data()[1023] = uint8_t(i);
            }
        });
    for (auto& t : threads)
        t.join();
    const BufferPool::Stats stats = pool->stats();
    EXPECT_EQ(stats.hits + stats.misses, 8000u);
    EXPECT_LE(stats.freeBuffers, 8u);
}

} // namespace
} // namespace tessera::server
