#pragma once
/// \file
/// Internal to tessera::render_common: the process-wide cache ColorConverter::create() takes
/// its ICC profiles and lcms2 transforms from, so that a job's converter costs a few hash-map
/// look-ups instead of reading default_cmyk.icc and building transforms (~4–5 ms).
///
/// - The default CMYK profile (defaultCmykProfilePath()) is read and opened once per path. A
///   failure (missing file) is returned again to every caller for kDefaultProfileRetry, then
///   the file is tried again, so installing libgs-common fixes a running daemon.
/// - Profiles are identified by content: a 64-bit hash and the size find the entry, a memcmp
///   of the stored bytes confirms it, so two different profiles never share an entry. Each
///   entry gets a serial number, never reused, that transform keys name.
/// - Transforms are keyed by (source serial, destination serial, kind, intent, flags); at most
///   kMaxCachedTransforms are kept, least recently used evicted first. They are handed out as
///   shared_ptr: a converter keeps its transforms valid after they leave the cache.
///
/// Thread safety: every member function may be called from any thread. lcms2 objects are
/// created one at a time under one mutex, in one lcms context that records errors (so that
/// they come back as a Status) and that lives as long as the process: no cached transform
/// outlives its context. Look-ups take a second, short-held mutex and never wait for a
/// creation in progress.

#include "icc_transform.h"
#include "tessera/dl/status.h"

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace tessera::render::detail {

/// The most lcms transforms the cache keeps (float and proof transforms together).
inline constexpr size_t kMaxCachedTransforms = 64;
/// The most opened profiles the cache keeps (besides sRGB and the default CMYK profile). Each
/// costs about twice its size (our copy of the bytes, lcms's).
inline constexpr size_t kMaxCachedProfiles = 16;
/// How long a failure to read the default CMYK profile is returned before the file is read
/// again.
inline constexpr std::chrono::milliseconds kDefaultProfileRetry{1000};

/// A 64-bit content hash of `bytes`: FNV-1a over 8-byte words in four independent lanes
/// (~8 bytes a cycle, where byte-wise FNV-1a manages one), folded with the size. Not
/// cryptographic: the cache confirms every hit with a memcmp.
uint64_t hashBytes(std::span<const uint8_t> bytes);

/// An opened ICC profile shared by converters, with the facts create() checks. Immutable
/// after creation; the lcms handle is used only under the cache's creation lock.
class CachedProfile {
  public:
    uint64_t serial() const { return mSerial; }
    uint64_t hash() const { return mHash; }
    /// Empty for the built-in sRGB profile.
    const std::vector<uint8_t>& bytes() const { return mBytes; }
    cmsColorSpaceSignature space() const { return mSpace; }
    cmsProfileClassSignature deviceClass() const { return mDeviceClass; }
    uint32_t channels() const { return mChannels; }
    /// Whether the profile has a table for kIntent used as input (device → PCS).
    bool intentAsInput() const { return mIntentAsInput; }
    /// Same content as `bytes` (the built-in sRGB profile equals nothing).
    bool sameContent(std::span<const uint8_t> bytes, uint64_t hash) const;

  private:
    friend class IccCache;
    ProfileHandle mHandle;
    uint64_t mSerial = 0, mHash = 0;
    std::vector<uint8_t> mBytes;
    cmsColorSpaceSignature mSpace{};
    cmsProfileClassSignature mDeviceClass{};
    uint32_t mChannels = 0;
    bool mIntentAsInput = false;
};
using ProfileRef = std::shared_ptr<const CachedProfile>;

/// A 16-bit CMYK → RGB transform (createCmykToRgb16), shared.
using SharedTransform = std::shared_ptr<void>;

class IccCache {
  public:
    /// The one cache of the process (never destroyed, so that transforms held by objects with
    /// static storage never outlive their lcms context).
    static IccCache& instance();

    /// The built-in sRGB profile. Null only when lcms cannot allocate it (then `status` says
    /// so).
    Result<ProfileRef> srgb();

    /// The default CMYK profile of defaultCmykProfilePath() (read when the path is new, or
    /// again kDefaultProfileRetry after a failure). Errors: kUnavailable when the file is
    /// missing or unreadable; kInvalidArgument when lcms cannot open it.
    Result<ProfileRef> defaultCmykProfile();

    /// The profile with content `bytes`, opened on first use. `what` names it in errors:
    /// kInvalidArgument "<what>: the ICC profile cannot be opened: <lcms>". Failures are not
    /// cached.
    Result<ProfileRef> profile(std::span<const uint8_t> bytes, const std::string& what);

    /// FloatTransform::create(from, to) (same errors, `what` naming the source), built once.
    Result<std::shared_ptr<const FloatTransform>>
    floatTransform(const ProfileRef& from, const ProfileRef& to, const std::string& what);

    /// createCmykToRgb16(cmyk, rgb), built once; null when lcms fails (not cached).
    SharedTransform cmykToRgb16(const ProfileRef& cmyk, const ProfileRef& rgb);

    /// How many transforms and profiles are cached now (for tests and logs).
    size_t transformCount() const;
    size_t profileCount() const;

  private:
    IccCache();

    enum class Kind : uint8_t { kFloat, kCmykToRgb16 };
    struct TransformKey {
        uint64_t from = 0, to = 0;
        Kind kind = Kind::kFloat;
        cmsUInt32Number intent = kIntent, flags = kTransformFlags;
        bool operator==(const TransformKey&) const = default;
    };
    struct TransformKeyHash {
        size_t operator()(const TransformKey& k) const;
    };
    struct TransformEntry {
        TransformKey key;
        std::shared_ptr<const FloatTransform> floatTransform; ///< Kind::kFloat
        SharedTransform handle;                               ///< Kind::kCmykToRgb16
    };
    struct ProfileKey {
        uint64_t hash = 0, size = 0;
        bool operator==(const ProfileKey&) const = default;
    };
    struct ProfileKeyHash {
        size_t operator()(const ProfileKey& k) const { return size_t(k.hash ^ k.size); }
    };
    struct DefaultEntry {
        ProfileRef profile;
        Status error;
        bool tried = false;
        std::chrono::steady_clock::time_point when;
    };

    /// Looks `key` up and marks it most recently used. Caller holds mMapMutex.
    const TransformEntry* findTransform(const TransformKey& key);
    /// Adds `entry` as most recently used; returns the evicted entries (destroy them outside
    /// the lock). Caller holds mMapMutex.
    std::vector<TransformEntry> insertTransform(TransformEntry entry);
    ProfileRef findProfile(std::span<const uint8_t> bytes, uint64_t hash);
    /// Opens a profile. Caller holds mCreateMutex.
    Result<ProfileRef> openLocked(std::span<const uint8_t> bytes, uint64_t hash,
                                  const std::string& what);

    /// Serializes every lcms creation in mContext, and with it the error it records.
    std::mutex mCreateMutex;
    std::unique_ptr<LcmsContext> mContext;
    uint64_t mNextSerial = 1; ///< under mCreateMutex

    /// Guards the maps below; held only for look-ups and insertions, never across lcms.
    mutable std::mutex mMapMutex;
    ProfileRef mSrgb;
    std::list<TransformEntry> mTransformOrder; ///< most recently used first
    std::unordered_map<TransformKey, std::list<TransformEntry>::iterator, TransformKeyHash>
        mTransforms;
    std::list<std::pair<ProfileKey, ProfileRef>> mProfileOrder; ///< most recently used first
    std::unordered_map<ProfileKey, std::list<std::pair<ProfileKey, ProfileRef>>::iterator,
                       ProfileKeyHash>
        mProfiles;

    /// By path (TESSERA_ICC_DIR may change, in tests); taken before mCreateMutex.
    std::mutex mDefaultMutex;
    std::map<std::string, DefaultEntry> mDefaults;
};

} // namespace tessera::render::detail
