// The process-wide cache of ICC profiles and lcms2 transforms (icc_cache.h).
#include "icc_cache.h"

#include "tessera/render/color_manager.h"

#include <cstring>

namespace tessera::render::detail {

namespace {

constexpr uint64_t kPrime1 = 0x9E3779B185EBCA87ull;
constexpr uint64_t kPrime2 = 0xC2B2AE3D27D4EB4Full;
constexpr uint64_t kPrime3 = 0x165667B19E3779F9ull;
constexpr uint64_t kFnvOffset = 0xCBF29CE484222325ull;
constexpr uint64_t kFnvPrime = 0x100000001B3ull;

uint64_t rotl(uint64_t v, int r) { return (v << r) | (v >> (64 - r)); }

/// One lane step: FNV-1a on a word, then a rotation so that every bit of the word reaches the
/// low bits of the lane by the next step (multiplication alone only carries upwards).
uint64_t lane(uint64_t h, uint64_t word) { return rotl((h ^ word) * kPrime1, 31) * kPrime2; }

/// Final avalanche (the 64-bit finalizer of MurmurHash3 / xxHash).
uint64_t mix(uint64_t h) {
    h ^= h >> 33;
    h *= kPrime2;
    h ^= h >> 29;
    h *= kPrime3;
    h ^= h >> 32;
    return h;
}

} // namespace

uint64_t hashBytes(std::span<const uint8_t> bytes) {
    const uint8_t* p = bytes.data();
    const size_t size = bytes.size();
    uint64_t h[4] = {kFnvOffset, kFnvOffset ^ kPrime1, kFnvOffset ^ kPrime2, kFnvOffset ^ kPrime3};
    size_t i = 0;
    for (; i + 32 <= size; i += 32) {
        uint64_t w[4];
        std::memcpy(w, p + i, sizeof w);
        for (int k = 0; k < 4; ++k)
            h[k] = lane(h[k], w[k]);
    }
    uint64_t out = rotl(h[0], 1) + rotl(h[1], 7) + rotl(h[2], 12) + rotl(h[3], 18);
    for (; i < size; ++i) // the tail, byte-wise FNV-1a
        out = (out ^ p[i]) * kFnvPrime;
    return mix(out ^ (uint64_t(size) * kPrime3));
}

bool CachedProfile::sameContent(std::span<const uint8_t> bytes, uint64_t hash) const {
    return !mBytes.empty() && hash == mHash && bytes.size() == mBytes.size() &&
           std::memcmp(bytes.data(), mBytes.data(), bytes.size()) == 0;
}

size_t IccCache::TransformKeyHash::operator()(const TransformKey& k) const {
    uint64_t h = mix(k.from * kPrime1 ^ rotl(k.to, 29));
    h ^= (uint64_t(k.kind) << 56) ^ (uint64_t(k.intent) << 40) ^ uint64_t(k.flags);
    return size_t(mix(h));
}

IccCache& IccCache::instance() {
    // Deliberately never destroyed: see the class comment.
    static IccCache* const cache = new IccCache();
    return *cache;
}

IccCache::IccCache() : mContext(LcmsContext::create()) {}

Result<ProfileRef> IccCache::srgb() {
    {
        std::lock_guard<std::mutex> lock(mMapMutex);
        if (mSrgb != nullptr) return mSrgb;
    }
    std::lock_guard<std::mutex> create(mCreateMutex);
    {
        std::lock_guard<std::mutex> lock(mMapMutex);
        if (mSrgb != nullptr) return mSrgb;
    }
    if (mContext == nullptr) return Status(ErrorCode::kOutOfMemory, "lcms2 cannot make a context");
    auto handle = openSrgb(*mContext);
    if (!handle) return handle.status();
    auto profile = std::make_shared<CachedProfile>();
    profile->mSerial = mNextSerial++;
    profile->mSpace = cmsGetColorSpace(handle->get());
    profile->mDeviceClass = cmsGetDeviceClass(handle->get());
    profile->mChannels = cmsChannelsOf(profile->mSpace);
    profile->mIntentAsInput = cmsIsIntentSupported(handle->get(), kIntent, LCMS_USED_AS_INPUT) != 0;
    profile->mHandle = std::move(*handle);
    std::lock_guard<std::mutex> lock(mMapMutex);
    mSrgb = std::move(profile);
    return mSrgb;
}

Result<ProfileRef> IccCache::defaultCmykProfile() {
    const std::string path = defaultCmykProfilePath();
    std::lock_guard<std::mutex> lock(mDefaultMutex);
    if (mDefaults.size() > 16 && mDefaults.find(path) == mDefaults.end())
        mDefaults.clear(); // TESSERA_ICC_DIR keeps changing: forget the old directories
    DefaultEntry& entry = mDefaults[path];
    if (entry.profile != nullptr) return entry.profile;
    const auto now = std::chrono::steady_clock::now();
    if (entry.tried && now - entry.when < kDefaultProfileRetry) return entry.error;
    entry.tried = true;
    entry.when = now;
    auto bytes = readDefaultCmykProfile(path);
    if (!bytes) {
        entry.error = bytes.status();
        return entry.error;
    }
    auto profile = this->profile(*bytes, "the default CMYK profile");
    if (!profile) {
        entry.error = profile.status();
        return entry.error;
    }
    entry.profile = std::move(*profile);
    return entry.profile;
}

ProfileRef IccCache::findProfile(std::span<const uint8_t> bytes, uint64_t hash) {
    ProfileRef found;
    {
        std::lock_guard<std::mutex> lock(mMapMutex);
        const auto it = mProfiles.find(ProfileKey{hash, bytes.size()});
        if (it == mProfiles.end()) return nullptr;
        mProfileOrder.splice(mProfileOrder.begin(), mProfileOrder, it->second);
        found = it->second->second;
    }
    // The bytes are immutable: compare them outside the lock.
    return found->sameContent(bytes, hash) ? found : nullptr;
}

Result<ProfileRef> IccCache::profile(std::span<const uint8_t> bytes, const std::string& what) {
    const uint64_t hash = hashBytes(bytes);
    if (ProfileRef found = findProfile(bytes, hash)) return found;
    std::lock_guard<std::mutex> create(mCreateMutex);
    if (ProfileRef found = findProfile(bytes, hash)) return found; // another thread opened it
    return openLocked(bytes, hash, what);
}

Result<ProfileRef> IccCache::openLocked(std::span<const uint8_t> bytes, uint64_t hash,
                                        const std::string& what) {
    if (mContext == nullptr) return Status(ErrorCode::kOutOfMemory, "lcms2 cannot make a context");
    auto handle = openProfile(*mContext, bytes, what);
    if (!handle) return handle.status();
    auto profile = std::make_shared<CachedProfile>();
    profile->mSerial = mNextSerial++;
    profile->mHash = hash;
    profile->mBytes.assign(bytes.begin(), bytes.end());
    profile->mSpace = cmsGetColorSpace(handle->get());
    profile->mDeviceClass = cmsGetDeviceClass(handle->get());
    profile->mChannels = cmsChannelsOf(profile->mSpace);
    profile->mIntentAsInput = cmsIsIntentSupported(handle->get(), kIntent, LCMS_USED_AS_INPUT) != 0;
    profile->mHandle = std::move(*handle);
    mContext->takeError(); // whatever the queries above reported is not the caller's error

    ProfileRef shared = std::move(profile);
    std::vector<ProfileRef> evicted; // closed after the lock is released
    {
        std::lock_guard<std::mutex> lock(mMapMutex);
        const ProfileKey key{hash, bytes.size()};
        if (auto it = mProfiles.find(key); it != mProfiles.end()) {
            // A different profile with the same hash and size (findProfile's memcmp said so):
            // the newer one takes the slot; holders of the older keep theirs.
            evicted.push_back(std::move(it->second->second));
            mProfileOrder.erase(it->second);
            mProfiles.erase(it);
        }
        mProfileOrder.emplace_front(key, shared);
        mProfiles.emplace(key, mProfileOrder.begin());
        while (mProfileOrder.size() > kMaxCachedProfiles) {
            mProfiles.erase(mProfileOrder.back().first);
            evicted.push_back(std::move(mProfileOrder.back().second));
            mProfileOrder.pop_back();
        }
    }
    return shared;
}

const IccCache::TransformEntry* IccCache::findTransform(const TransformKey& key) {
    const auto it = mTransforms.find(key);
    if (it == mTransforms.end()) return nullptr;
    mTransformOrder.splice(mTransformOrder.begin(), mTransformOrder, it->second);
    return &*it->second;
}

std::vector<IccCache::TransformEntry> IccCache::insertTransform(TransformEntry entry) {
    std::vector<TransformEntry> evicted;
    const TransformKey key = entry.key;
    if (auto it = mTransforms.find(key); it != mTransforms.end()) {
        evicted.push_back(std::move(*it->second));
        mTransformOrder.erase(it->second);
        mTransforms.erase(it);
    }
    mTransformOrder.push_front(std::move(entry));
    mTransforms.emplace(key, mTransformOrder.begin());
    while (mTransformOrder.size() > kMaxCachedTransforms) {
        mTransforms.erase(mTransformOrder.back().key);
        evicted.push_back(std::move(mTransformOrder.back()));
        mTransformOrder.pop_back();
    }
    return evicted;
}

Result<std::shared_ptr<const FloatTransform>>
IccCache::floatTransform(const ProfileRef& from, const ProfileRef& to, const std::string& what) {
    const TransformKey key{from->serial(), to->serial(), Kind::kFloat};
    {
        std::lock_guard<std::mutex> lock(mMapMutex);
        if (const TransformEntry* entry = findTransform(key)) return entry->floatTransform;
    }
    std::lock_guard<std::mutex> create(mCreateMutex);
    {
        std::lock_guard<std::mutex> lock(mMapMutex);
        if (const TransformEntry* entry = findTransform(key)) return entry->floatTransform;
    }
    if (mContext == nullptr) return Status(ErrorCode::kOutOfMemory, "lcms2 cannot make a context");
    auto transform =
        FloatTransform::create(*mContext, from->mHandle.get(), to->mHandle.get(), what);
    if (!transform) return transform.status();
    auto shared = std::make_shared<const FloatTransform>(std::move(*transform));
    std::vector<TransformEntry> evicted;
    {
        std::lock_guard<std::mutex> lock(mMapMutex);
        evicted = insertTransform(TransformEntry{key, shared, nullptr});
    }
    return shared;
}

SharedTransform IccCache::cmykToRgb16(const ProfileRef& cmyk, const ProfileRef& rgb) {
    const TransformKey key{cmyk->serial(), rgb->serial(), Kind::kCmykToRgb16};
    {
        std::lock_guard<std::mutex> lock(mMapMutex);
        if (const TransformEntry* entry = findTransform(key)) return entry->handle;
    }
    std::lock_guard<std::mutex> create(mCreateMutex);
    {
        std::lock_guard<std::mutex> lock(mMapMutex);
        if (const TransformEntry* entry = findTransform(key)) return entry->handle;
    }
    if (mContext == nullptr) return nullptr;
    mContext->takeError();
    TransformHandle handle = createCmykToRgb16(*mContext, cmyk->mHandle.get(), rgb->mHandle.get());
    mContext->takeError();
    if (handle == nullptr) return nullptr;
    SharedTransform shared(handle.release(), TransformDeleter());
    std::vector<TransformEntry> evicted;
    {
        std::lock_guard<std::mutex> lock(mMapMutex);
        evicted = insertTransform(TransformEntry{key, nullptr, shared});
    }
    return shared;
}

size_t IccCache::transformCount() const {
    std::lock_guard<std::mutex> lock(mMapMutex);
    return mTransformOrder.size();
}

size_t IccCache::profileCount() const {
    std::lock_guard<std::mutex> lock(mMapMutex);
    return mProfileOrder.size();
}

} // namespace tessera::render::detail
