#pragma once
/// \file
/// Uploaded resources: image pixels and ICC profiles a client sends once (UploadResource) and
/// names by SHA-256 in later jobs. The decoder resolves those names through `ResourceStore`,
/// so the server owns the cache; `LruResourceStore` is a simple bounded one.

#include "tessera/dl/status.h"
#include "tessera/wire/sha256.h"

#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

namespace tessera::wire {

/// What an uploaded resource's bytes are. Values are part of the protocol.
enum class ResourceKind : uint8_t {
    kImage = 0,      ///< the `pixels` of a dl::Image (its size and format stay in the list)
    kIccProfile = 1, ///< the `bytes` of a dl::IccProfile
};
inline constexpr uint8_t kResourceKindCount = 2;

const char* resourceKindName(ResourceKind kind);

/// One stored resource. The bytes are shared and immutable.
struct StoredResource {
    ResourceKind kind = ResourceKind::kImage;
    std::shared_ptr<const std::vector<uint8_t>> bytes;
};

/// Where the decoder finds uploaded resources. Implementations must be safe to call from
/// several threads at once (every connection decodes on its own).
class ResourceStore {
  public:
    virtual ~ResourceStore() = default;
    /// The resource stored under `hash`, or kNotFound.
    [[nodiscard]] virtual Result<StoredResource> lookup(const Sha256Digest& hash) = 0;
};

/// An in-memory store bounded by a byte budget, evicting the least recently used resource
/// (inserted or looked up) when a new one needs room. Thread-safe.
class LruResourceStore final : public ResourceStore {
  public:
    /// `byteBudget`: the most resource bytes held at once.
    explicit LruResourceStore(uint64_t byteBudget) : mBudget(byteBudget) {}

    /// Stores `bytes` under their SHA-256 (computed here: a client's claim is never trusted)
    /// and returns it. Storing bytes already present only marks them used. Errors:
    /// kLimitExceeded when the bytes alone are over the budget (nothing is evicted then);
    /// kInvalidArgument when the same bytes are already stored as another kind.
    [[nodiscard]] Result<Sha256Digest> insert(ResourceKind kind, std::vector<uint8_t> bytes);

    [[nodiscard]] Result<StoredResource> lookup(const Sha256Digest& hash) override;

    uint64_t bytesUsed() const;
    size_t size() const;
    uint64_t byteBudget() const { return mBudget; }

  private:
    struct DigestHash {
        size_t operator()(const Sha256Digest& d) const;
    };
    struct Entry {
        Sha256Digest hash;
        StoredResource resource;
    };
    using Order = std::list<Entry>; ///< most recently used first

    void evictFor(uint64_t bytes);

    const uint64_t mBudget;
    mutable std::mutex mMutex;
    Order mOrder;
    std::unordered_map<Sha256Digest, Order::iterator, DigestHash> mIndex;
    uint64_t mBytesUsed = 0;
};

} // namespace tessera::wire
