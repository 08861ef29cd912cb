#pragma once
/// \file
/// Recycled byte buffers for tile pixels. A tile is allocated on a worker and freed on an I/O
/// thread once written; a fresh 256 KiB buffer per tile costs a page-faulting mmap and a
/// zero-fill the renderer then repeats (measured: about 8% of the daemon's CPU under load).
/// The pool keeps a bounded number of freed buffers for the next tile of the same size.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

namespace tessera::server {

class BufferPool;

/// A byte buffer that goes back to its pool (if any) when destroyed.
class PooledBuffer {
  public:
    PooledBuffer() = default;
    /// A buffer of its own, not pooled (tests, one-off replies).
    explicit PooledBuffer(std::vector<uint8_t> bytes) : mBytes(std::move(bytes)) {}
    PooledBuffer(PooledBuffer&&) noexcept = default;
    PooledBuffer& operator=(PooledBuffer&& other) noexcept;
    /// A copy is a buffer of its own: it is not returned to the pool.
    PooledBuffer(const PooledBuffer& other) : mBytes(other.mBytes) {}
    PooledBuffer& operator=(const PooledBuffer& other) {
        if (this != &other) *this = PooledBuffer(other);
        return *this;
    }
    ~PooledBuffer();

    uint8_t* data() { return mBytes.data(); }
    const uint8_t* data() const { return mBytes.data(); }
    size_t size() const { return mBytes.size(); }
    bool empty() const { return mBytes.empty(); }

  private:
    friend class BufferPool;
    PooledBuffer(std::vector<uint8_t> bytes, std::weak_ptr<BufferPool> pool)
        : mBytes(std::move(bytes)), mPool(std::move(pool)) {}
    void giveBack();

    std::vector<uint8_t> mBytes;
    std::weak_ptr<BufferPool> mPool; ///< expired or empty: freed normally
};

/// Thread-safe. Holds at most `maxBuffers` free buffers and `maxBytes` in them; buffers returned
/// beyond that are freed. Create with std::make_shared (buffers find it through a weak_ptr, so
/// they may outlive it).
class BufferPool : public std::enable_shared_from_this<BufferPool> {
  public:
    BufferPool(size_t maxBuffers, size_t maxBytes) : mMaxBuffers(maxBuffers), mMaxBytes(maxBytes) {}

    /// A buffer of exactly `size` bytes with unspecified contents: a free one of that size when
    /// there is one, else a new one. Throws std::bad_alloc.
    PooledBuffer acquire(size_t size);

    struct Stats {
        uint64_t hits = 0, misses = 0; ///< acquire() served from the free list or not
        size_t freeBuffers = 0, freeBytes = 0;
    };
    Stats stats() const;

  private:
    friend class PooledBuffer;
    void release(std::vector<uint8_t>&& bytes);

    const size_t mMaxBuffers, mMaxBytes;
    mutable std::mutex mMutex;
    std::vector<std::vector<uint8_t>> mFree; // guarded by mMutex
    size_t mFreeBytes = 0;                   // guarded by mMutex
    uint64_t mHits = 0, mMisses = 0;         // guarded by mMutex
};

} // namespace tessera::server
