#pragma once
/// \file
/// SHA-256 (FIPS 180-4), the content hash uploaded resources are stored and referenced under.
/// A small self-contained implementation: no dependency for one hash function.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace tessera::wire {

/// A SHA-256 digest, 32 bytes in the order FIPS 180-4 prints them.
using Sha256Digest = std::array<uint8_t, 32>;

/// Incremental SHA-256: update() any number of times, then finish() once.
/// Not thread-safe; cheap to construct.
class Sha256 {
  public:
    Sha256();
    void update(std::span<const uint8_t> bytes);
    /// The digest of everything passed to update(). The object must not be updated afterwards.
    Sha256Digest finish();

  private:
    void compress(const uint8_t* block);

    std::array<uint32_t, 8> mState;
    std::array<uint8_t, 64> mBlock{};
    size_t mBlockBytes = 0;
    uint64_t mTotalBytes = 0;
};

/// SHA-256 of `bytes` in one call.
Sha256Digest sha256(std::span<const uint8_t> bytes);

/// Lower-case hex, 64 characters (for logs, errors and test vectors).
std::string toHex(const Sha256Digest& digest);

} // namespace tessera::wire
