#pragma once
/// \file
/// Prepared lists (render::Renderer::prepare) kept across jobs. Jobs that render one display
/// list with one transform — the tiles of a page a viewer asks for region by region, the same
/// preview asked for again — share one preparation instead of flattening and stroking the list
/// once per job. A list is "the same" when it is the same decoded object: the session layer
/// makes byte-identical submissions share one (wire::DisplayListCache).
///
/// Bounded by a byte budget (render::PreparedList::bytes() plus the list's memoryBytes(), which
/// an entry keeps alive) and an entry count, evicting the least recently used. A preparation larger
/// than the budget is used by its job and not kept. Two jobs that need the same preparation at once
/// wait for one to make it; a failed preparation is not kept (the next job tries again).
/// Thread-safe.

#include "tessera/dl/display_list.h"
#include "tessera/render/renderer.h"

#include <cstdint>
#include <functional>
#include <list>
#include <memory>
#include <mutex>

namespace tessera::server {

struct PreparedCacheConfig {
    uint64_t byteBudget = 256ull << 20; ///< prepared bytes kept at once; 0 = keep none
    uint32_t maxEntries = 256;          ///< preparations kept at once
};

class PreparedCache {
  public:
    using PrepareFn = std::function<Result<std::shared_ptr<const render::PreparedList>>()>;

    explicit PreparedCache(PreparedCacheConfig config) : mConfig(config) {}

    /// The preparation of `list` by backend `backend` for `options` (its transform, tolerance,
    /// output profile and display space) and `layout`: a kept one, or what `prepare` makes now
    /// (then kept, within the budget). Errors: what `prepare` returns.
    Result<std::shared_ptr<const render::PreparedList>> get(const dl::DisplayList& list,
                                                            render::BackendKind backend,
                                                            const render::RenderOptions& options,
                                                            const render::PixelLayout& layout,
                                                            const PrepareFn& prepare);

    struct Stats {
        uint64_t hits = 0;      ///< get() answered with a preparation made before
        uint64_t misses = 0;    ///< get() prepared (calls of `prepare`)
        uint64_t evictions = 0; ///< kept preparations dropped for room
        uint64_t bytes = 0;     ///< bytes of the kept preparations and their lists
        uint32_t entries = 0;   ///< kept preparations, those being made included
    };
    Stats stats() const;

  private:
    /// What one preparation is for; the list is held so its address stays its identity.
    struct Key {
        dl::DisplayList list;
        render::BackendKind backend;
        dl::Affine transform;
        float tolerance;
        render::PixelLayout layout;
        std::shared_ptr<const std::vector<uint8_t>> profile;
        std::string displaySpace;
        bool matches(const dl::DisplayList& l, render::BackendKind b,
                     const render::RenderOptions& o, const render::PixelLayout& p) const;
    };
    struct Slot {
        std::mutex mutex; ///< held while the preparation is made
        bool done = false;
        bool failed = false; ///< its maker failed; the entry is gone
        std::shared_ptr<const render::PreparedList> prepared;
    };
    struct Entry {
        Key key;
        std::shared_ptr<Slot> slot;
        uint64_t bytes = 0; ///< the preparation's and the list's, once made
        bool made = false;  ///< made and kept: counted in mBytes, may be evicted
    };
    using Order = std::list<Entry>; ///< most recently used first

    /// Makes `slot`'s preparation (its mutex held by `making`), keeps it within the budget.
    Result<std::shared_ptr<const render::PreparedList>> make(Slot& slot,
                                                             std::unique_lock<std::mutex> making,
                                                             const dl::DisplayList& list,
                                                             const PrepareFn& prepare);
    /// Drops least recently used made entries until the budget and count hold. Needs mMutex.
    void evict();
    void erase(const Slot& slot);

    const PreparedCacheConfig mConfig;
    mutable std::mutex mMutex;
    Order mOrder;
    uint64_t mBytes = 0;
    uint64_t mHits = 0, mMisses = 0, mEvictions = 0;
};

} // namespace tessera::server
