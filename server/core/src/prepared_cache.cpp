#include "tessera/server/prepared_cache.h"

#include <algorithm>

namespace tessera::server {

bool PreparedCache::Key::matches(const dl::DisplayList& l, render::BackendKind b,
                                 const render::RenderOptions& o,
                                 const render::PixelLayout& p) const {
    return &list.data() == &l.data() && backend == b && transform == o.pageToDevice &&
           tolerance == o.flatteningTolerance && layout == p && displaySpace == o.displaySpace &&
           render::sameOutputProfile(profile, o.outputProfile);
}

Result<std::shared_ptr<const render::PreparedList>>
PreparedCache::get(const dl::DisplayList& list, render::BackendKind backend,
                   const render::RenderOptions& options, const render::PixelLayout& layout,
                   const PrepareFn& prepare) {
    for (;;) {
        std::shared_ptr<Slot> slot;
        {
            std::lock_guard<std::mutex> lock(mMutex);
            auto it = std::find_if(mOrder.begin(), mOrder.end(), [&](const Entry& e) {
                return e.key.matches(list, backend, options, layout);
            });
            if (it != mOrder.end()) {
                mOrder.splice(mOrder.begin(), mOrder, it);
                slot = it->slot;
            } else if (mConfig.byteBudget == 0 || mConfig.maxEntries == 0) {
                ++mMisses;
                return prepare();
            } else {
                slot = std::make_shared<Slot>();
                mOrder.push_front(
                    Entry{Key{list, backend, options.pageToDevice, options.flatteningTolerance,
                              layout, options.outputProfile, options.displaySpace},
                          slot});
            }
        }
        std::unique_lock<std::mutex> making(slot->mutex);
        if (slot->done) {
            std::lock_guard<std::mutex> lock(mMutex);
            ++mHits;
            return slot->prepared;
        }
        // Its maker failed (and dropped the entry) while this one waited: start over, so that
        // what this one makes is kept.
        if (slot->failed) continue;
        return make(*slot, std::move(making), list, prepare);
    }
}

Result<std::shared_ptr<const render::PreparedList>>
PreparedCache::make(Slot& slot, std::unique_lock<std::mutex> making, const dl::DisplayList& list,
                    const PrepareFn& prepare) {
    {
        std::lock_guard<std::mutex> lock(mMutex);
        ++mMisses;
    }
    const auto fail = [&] {
        slot.failed = true;
        making.unlock();
        erase(slot);
    };
    Result<std::shared_ptr<const render::PreparedList>> made = [&] {
        try {
            return prepare();
        } catch (...) { // no entry is left half made, whatever the backend throws
            fail();
            throw;
        }
    }();
    if (!made.isOk()) {
        fail();
        return made;
    }
    slot.prepared = *made;
    slot.done = true;
    making.unlock();
    // An entry keeps its list alive too: both count.
    const uint64_t bytes = list.memoryBytes() + (*made == nullptr ? 0 : (*made)->bytes());
    std::lock_guard<std::mutex> lock(mMutex);
    auto it = std::find_if(mOrder.begin(), mOrder.end(),
                           [&](const Entry& e) { return e.slot.get() == &slot; });
    if (it == mOrder.end()) return made;
    if (bytes > mConfig.byteBudget) {
        mOrder.erase(it); // used by this job alone
        return made;
    }
    it->bytes = bytes;
    it->made = true;
    mBytes += bytes;
    evict();
    return made;
}

void PreparedCache::evict() {
    auto it = mOrder.end();
    while ((mBytes > mConfig.byteBudget || mOrder.size() > mConfig.maxEntries) &&
           it != mOrder.begin()) {
        --it;
        if (!it->made) continue; // being made: its maker accounts for it
        mBytes -= it->bytes;
        ++mEvictions;
        it = mOrder.erase(it);
    }
}

void PreparedCache::erase(const Slot& slot) {
    std::lock_guard<std::mutex> lock(mMutex);
    auto it = std::find_if(mOrder.begin(), mOrder.end(),
                           [&](const Entry& e) { return e.slot.get() == &slot; });
    if (it == mOrder.end()) return;
    mBytes -= it->bytes;
    mOrder.erase(it);
}

PreparedCache::Stats PreparedCache::stats() const {
    std::lock_guard<std::mutex> lock(mMutex);
    return {mHits, mMisses, mEvictions, mBytes, uint32_t(mOrder.size())};
}

} // namespace tessera::server
