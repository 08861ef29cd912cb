#pragma once
/// \file
/// Decoded display lists kept by their encoded bytes. From protocol version 2 a SubmitJob
/// carries its list as the bytes of one DisplayList buffer; a later job with the same bytes
/// and the same resource references gets the list decoded and validated before — the same
/// shared object, so the scheduler's PreparedCache can share its geometry too — instead of
/// decoding it again. A hit compares the bytes in full (a hash only picks the candidate), so
/// it can never return another list. Bounded by a byte budget (the kept bytes and references
/// plus the list's memoryBytes()) and an entry count, evicting the least recently used; a list
/// over the budget is not kept. Thread-safe.
///
/// A hit is the list as it was decoded: it is not checked against the decode limits again and
/// its references are not looked up again (resources are named by their content, so an
/// evicted resource still has those bytes). Use one cache with one DecodeLimits, as a server
/// does.

#include "tessera/dl/display_list.h"
#include "tessera/wire/submit_job.h"

#include <cstdint>
#include <list>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace tessera::wire {

struct DisplayListCacheConfig {
    uint64_t byteBudget = 256ull << 20; ///< 0 = keep none
    uint32_t maxEntries = 1024;
};

class DisplayListCache {
  public:
    explicit DisplayListCache(DisplayListCacheConfig config);

    /// The list decoded from exactly `bytes` with exactly `refs`, or nullopt. `context` names
    /// how the bytes were decoded when one cache holds lists of several decoders (the ops
    /// port's media type and page); it is part of the key.
    std::optional<dl::DisplayList> find(std::span<const uint8_t> bytes,
                                        std::span<const ResourceRef> refs,
                                        std::string_view context = {});
    /// Keeps `list`, decoded from `bytes` with `refs` (in `context`), within the budget.
    /// Returns whether the cache now holds `list` itself (false: over the budget, or another
    /// list of the same key was kept first).
    bool insert(std::span<const uint8_t> bytes, std::span<const ResourceRef> refs,
                const dl::DisplayList& list, std::string_view context = {});

    struct Stats {
        uint64_t hits = 0, misses = 0, evictions = 0;
        uint64_t bytes = 0; ///< kept bytes and the kept lists' memory
        uint32_t entries = 0;
    };
    Stats stats() const;

  private:
    struct Entry {
        uint64_t hash;
        std::string context;
        std::vector<uint8_t> bytes;
        std::vector<ResourceRef> refs;
        dl::DisplayList list;
        uint64_t cost;
    };
    using Order = std::list<Entry>; ///< most recently used first

    uint64_t hashOf(std::span<const uint8_t> bytes, std::span<const ResourceRef> refs,
                    std::string_view context) const;
    Order::iterator lookup(uint64_t hash, std::span<const uint8_t> bytes,
                           std::span<const ResourceRef> refs,
                           std::string_view context); ///< needs mMutex
    void evict();                                     ///< needs mMutex

    const DisplayListCacheConfig mConfig;
    /// Random per cache: clients cannot make many lists fall on one hash to slow lookups.
    const uint64_t mSeed;
    mutable std::mutex mMutex;
    Order mOrder;
    std::unordered_multimap<uint64_t, Order::iterator> mIndex;
    uint64_t mBytes = 0;
    uint64_t mHits = 0, mMisses = 0, mEvictions = 0;
};

/// A fast 64-bit hash of `bytes` (not cryptographic: for picking candidates only), several
/// GB/s. `seed` chains hashes of several spans.
uint64_t fastHash(std::span<const uint8_t> bytes, uint64_t seed = 0);

} // namespace tessera::wire
