#include "tessera/server/buffer_pool.h"

#include <memory>

namespace tessera::server {

PooledBuffer& PooledBuffer::operator=(PooledBuffer&& other) noexcept {
    if (this != &other) {
        giveBack();
        mBytes = std::move(other.mBytes);
        mPool = std::move(other.mPool);
    }
    return *this;
}

PooledBuffer::~PooledBuffer() { giveBack(); }

void PooledBuffer::giveBack() {
    if (mBytes.capacity() == 0) return;
    if (const std::shared_ptr<BufferPool> pool = mPool.lock()) pool->release(std::move(mBytes));
    mBytes = {};
}

PooledBuffer BufferPool::acquire(size_t size) {
    {
        std::lock_guard<std::mutex> lock(mMutex);
        // Newest first: it is the likeliest to be still in cache.
        for (size_t i = mFree.size(); i-- > 0;) {
            if (mFree[i].size() != size) continue;
            std::vector<uint8_t> bytes = std::move(mFree[i]);
            mFree.erase(mFree.begin() + std::ptrdiff_t(i));
            mFreeBytes -= bytes.capacity();
            ++mHits;
            return PooledBuffer(std::move(bytes), weak_from_this());
        }
        ++mMisses;
    }
    // Uninitialized would be better still, but the renderer writes every byte anyway: one
    // zero-fill per new buffer, none per reuse.
    return PooledBuffer(std::vector<uint8_t>(size), weak_from_this());
}

void BufferPool::release(std::vector<uint8_t>&& bytes) {
    const size_t bytesSize = bytes.capacity();
    if (bytesSize > mMaxBytes || mMaxBuffers == 0) return; // the caller frees it
    std::lock_guard<std::mutex> lock(mMutex);
    // Keep the newest: drop the oldest to make room.
    while (!mFree.empty() && (mFree.size() >= mMaxBuffers || mFreeBytes + bytesSize > mMaxBytes)) {
        mFreeBytes -= mFree.front().capacity();
        mFree.erase(mFree.begin());
    }
    mFreeBytes += bytesSize;
    mFree.push_back(std::move(bytes));
}

BufferPool::Stats BufferPool::stats() const {
    std::lock_guard<std::mutex> lock(mMutex);
    return {mHits, mMisses, mFree.size(), mFreeBytes};
}

} // namespace tessera::server
