// The bounded in-memory resource store (resource_store.h).
#include "tessera/wire/resource_store.h"

#include <cstring>
#include <new>
#include <string>

namespace tessera::wire {

const char* resourceKindName(ResourceKind kind) {
    switch (kind) {
    case ResourceKind::kImage: return "image";
    case ResourceKind::kIccProfile: return "ICC profile";
    }
    return "unknown";
}

size_t LruResourceStore::DigestHash::operator()(const Sha256Digest& d) const {
    // The digest is already uniformly distributed: its first bytes are a good hash.
    size_t h = 0;
    std::memcpy(&h, d.data(), sizeof(h));
    return h;
}

Result<Sha256Digest> LruResourceStore::insert(ResourceKind kind, std::vector<uint8_t> bytes) {
    if (bytes.size() > mBudget)
        return Status(ErrorCode::kLimitExceeded,
                      std::string(resourceKindName(kind)) + " of " + std::to_string(bytes.size()) +
                          " bytes is over the resource store's budget (" + std::to_string(mBudget) +
                          " bytes)");
    const Sha256Digest hash = sha256(bytes); // outside the lock: it is the slow part
    try {
        const uint64_t size = bytes.size();
        auto shared = std::make_shared<const std::vector<uint8_t>>(std::move(bytes));
        const std::lock_guard lock(mMutex);
        if (auto it = mIndex.find(hash); it != mIndex.end()) {
            if (it->second->resource.kind != kind)
                return Status(ErrorCode::kInvalidArgument,
                              "resource " + toHex(hash) + " is already stored as " +
                                  resourceKindName(it->second->resource.kind));
            mOrder.splice(mOrder.begin(), mOrder, it->second);
            return hash;
        }
        evictFor(size);
        mOrder.push_front({hash, {kind, std::move(shared)}});
        try {
            mIndex.emplace(hash, mOrder.begin());
        } catch (...) {
            mOrder.pop_front(); // keep the list and the index in step
            throw;
        }
        mBytesUsed += size;
        return hash;
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory, "out of memory storing a resource");
    }
}

Result<StoredResource> LruResourceStore::lookup(const Sha256Digest& hash) {
    const std::lock_guard lock(mMutex);
    const auto it = mIndex.find(hash);
    if (it == mIndex.end())
        return Status(ErrorCode::kNotFound,
                      "resource " + toHex(hash) + " is not stored (upload it first)");
    mOrder.splice(mOrder.begin(), mOrder, it->second);
    return it->second->resource;
}

void LruResourceStore::evictFor(uint64_t bytes) {
    // Jobs that already resolved an evicted resource keep their own copy of its bytes.
    while (!mOrder.empty() && mBytesUsed + bytes > mBudget) {
        const Entry& victim = mOrder.back();
        mBytesUsed -= victim.resource.bytes->size();
        mIndex.erase(victim.hash);
        mOrder.pop_back();
    }
}

uint64_t LruResourceStore::bytesUsed() const {
    const std::lock_guard lock(mMutex);
    return mBytesUsed;
}

size_t LruResourceStore::size() const {
    const std::lock_guard lock(mMutex);
    return mIndex.size();
}

} // namespace tessera::wire
