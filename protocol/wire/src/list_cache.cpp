#include "tessera/wire/list_cache.h"

#include <algorithm>
#include <cstring>
#include <random>

namespace tessera::wire {
namespace {

uint64_t load64(const uint8_t* p) {
    uint64_t v;
    std::memcpy(&v, p, sizeof v);
    return v;
}

/// The folded 128-bit product: the mixing step of wyhash-style hashes.
uint64_t mix(uint64_t a, uint64_t b) {
    __extension__ using U128 = unsigned __int128; // GCC and Clang; -Wpedantic knows it so
    const U128 r = static_cast<U128>(a) * b;
    return uint64_t(r) ^ uint64_t(r >> 64);
}

constexpr uint64_t kK0 = 0xa0761d6478bd642full, kK1 = 0xe7037ed1a0b428dbull,
                   kK2 = 0x8ebc6af09c88c6e3ull, kK3 = 0x589965cc75374cc3ull;

} // namespace

uint64_t fastHash(std::span<const uint8_t> bytes, uint64_t seed) {
    const uint8_t* p = bytes.data();
    size_t n = bytes.size();
    // Two independent lanes of 16 bytes per step keep two multipliers busy.
    uint64_t h1 = seed ^ kK0, h2 = seed ^ kK1;
    for (; n >= 32; p += 32, n -= 32) {
        h1 = mix(load64(p) ^ kK2, load64(p + 8) ^ h1);
        h2 = mix(load64(p + 16) ^ kK3, load64(p + 24) ^ h2);
    }
    uint8_t tail[32] = {};
    if (n != 0) std::memcpy(tail, p, n);
    h1 = mix(load64(tail) ^ kK2, load64(tail + 8) ^ h1);
    h2 = mix(load64(tail + 16) ^ kK3, load64(tail + 24) ^ h2);
    return mix(h1 ^ kK0, h2 ^ uint64_t(bytes.size()) ^ kK1);
}

DisplayListCache::DisplayListCache(DisplayListCacheConfig config)
    : mConfig(config), mSeed((uint64_t(std::random_device{}()) << 32) ^ std::random_device{}()) {}

uint64_t DisplayListCache::hashOf(std::span<const uint8_t> bytes, std::span<const ResourceRef> refs,
                                  std::string_view context) const {
    uint64_t h = fastHash(bytes, mSeed);
    if (!context.empty())
        h = fastHash({reinterpret_cast<const uint8_t*>(context.data()), context.size()}, h);
    for (const ResourceRef& r : refs) {
        const uint8_t head[5] = {uint8_t(r.kind), uint8_t(r.index), uint8_t(r.index >> 8),
                                 uint8_t(r.index >> 16), uint8_t(r.index >> 24)};
        h = fastHash(r.hash, fastHash(head, h));
    }
    return h;
}

DisplayListCache::Order::iterator DisplayListCache::lookup(uint64_t hash,
                                                           std::span<const uint8_t> bytes,
                                                           std::span<const ResourceRef> refs,
                                                           std::string_view context) {
    auto [first, last] = mIndex.equal_range(hash);
    for (auto it = first; it != last; ++it) {
        const Entry& e = *it->second;
        if (e.context == context && e.bytes.size() == bytes.size() &&
            std::memcmp(e.bytes.data(), bytes.data(), bytes.size()) == 0 &&
            std::equal(e.refs.begin(), e.refs.end(), refs.begin(), refs.end()))
            return it->second;
    }
    return mOrder.end();
}

std::optional<dl::DisplayList> DisplayListCache::find(std::span<const uint8_t> bytes,
                                                      std::span<const ResourceRef> refs,
                                                      std::string_view context) {
    // Bytes over the budget cannot be kept: no need to hash them (a print job's list).
    const bool keeps =
        mConfig.maxEntries != 0 && bytes.size() + context.size() <= mConfig.byteBudget;
    const uint64_t hash = keeps ? hashOf(bytes, refs, context) : 0;
    std::lock_guard<std::mutex> lock(mMutex);
    auto it = keeps ? lookup(hash, bytes, refs, context) : mOrder.end();
    if (it == mOrder.end()) {
        ++mMisses;
        return std::nullopt;
    }
    ++mHits;
    mOrder.splice(mOrder.begin(), mOrder, it);
    return it->list;
}

bool DisplayListCache::insert(std::span<const uint8_t> bytes, std::span<const ResourceRef> refs,
                              const dl::DisplayList& list, std::string_view context) {
    const uint64_t cost =
        bytes.size() + context.size() + list.memoryBytes() + refs.size() * sizeof(ResourceRef);
    if (cost > mConfig.byteBudget || mConfig.maxEntries == 0) return false;
    const uint64_t hash = hashOf(bytes, refs, context);
    // Copied before the lock: a big list does not hold up other sessions' lookups.
    Entry entry{hash,
                std::string(context),
                std::vector<uint8_t>(bytes.begin(), bytes.end()),
                std::vector<ResourceRef>(refs.begin(), refs.end()),
                list,
                cost};
    std::lock_guard<std::mutex> lock(mMutex);
    if (lookup(hash, bytes, refs, context) != mOrder.end())
        return false; // another session was first
    mOrder.push_front(std::move(entry));
    mIndex.emplace(hash, mOrder.begin());
    mBytes += cost;
    evict();
    return true;
}

void DisplayListCache::evict() {
    while (mBytes > mConfig.byteBudget || mOrder.size() > mConfig.maxEntries) {
        const Entry& last = mOrder.back();
        auto [first, end] = mIndex.equal_range(last.hash);
        for (auto it = first; it != end; ++it) {
            if (&*it->second == &last) {
                mIndex.erase(it);
                break;
            }
        }
        mBytes -= last.cost;
        ++mEvictions;
        mOrder.pop_back();
    }
}

DisplayListCache::Stats DisplayListCache::stats() const {
    std::lock_guard<std::mutex> lock(mMutex);
    return {mHits, mMisses, mEvictions, mBytes, uint32_t(mOrder.size())};
}

} // namespace tessera::wire
