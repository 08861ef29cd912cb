#pragma once
/// \file
/// Private to tessera_wire: the pieces every payload codec shares. Verified reading of a
/// FlatBuffers payload, the decode budget that stops shared (aliased) data from multiplying
/// allocations, bounded copies of strings and vectors, and the enum mapping between the
/// generated schema types and the dl / wire / render enums.

#include "messages_generated.h"
#include "tessera/dl/status.h"

#include <cstring>
#include <flatbuffers/flatbuffers.h>
#include <new>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace tessera::wire::detail {

static_assert(FLATBUFFERS_LITTLEENDIAN, "the wire codecs copy little-endian arrays as they are");

/// The largest buffer FlatBuffers can address; encoders refuse to build anything larger.
inline constexpr uint64_t kMaxFlatBufferBytes = FLATBUFFERS_MAX_BUFFER_SIZE - 1;

inline Status invalid(std::string message) {
    return Status(ErrorCode::kInvalidArgument, std::move(message));
}

/// "maxColorants (32) exceeded: 33 colorants", the dl validator's wording.
Status limitExceeded(const char* limitName, uint64_t limit, uint64_t actual,
                     const std::string& what);

/// Prefixes a failed status' message with `context`; passes ok through.
Status withContext(Status status, const std::string& context);

/// A payload in memory the FlatBuffers accessors may read: they load scalars in place, so the
/// buffer must be aligned as its largest scalar. A payload that is not 8-byte aligned is copied
/// (FrameReader's payloads always are, so this is the rare path).
class AlignedPayload {
  public:
    explicit AlignedPayload(std::span<const uint8_t> payload);
    std::span<const uint8_t> bytes() const { return mBytes; }

  private:
    std::vector<uint64_t> mCopy;
    std::span<const uint8_t> mBytes;
};

/// Verifier settings: table nesting and table count (FlatBuffers' own limits). The defaults
/// suit the small messages, which hold at most three tables; jobs pass DecodeLimits' values.
struct VerifierLimits {
    uint32_t maxDepth = 16;
    uint32_t maxTables = 64;
};

/// Runs the FlatBuffers verifier over `bytes` with root `T`. Errors: kProtocol naming `what`.
template <typename T>
Result<const T*> verifyRoot(std::span<const uint8_t> bytes, const char* what,
                            const VerifierLimits& limits = {}) {
    if (bytes.size() > kMaxFlatBufferBytes)
        return Status(ErrorCode::kProtocol, std::string(what) + " payload is too large to verify");
    flatbuffers::Verifier::Options options;
    options.max_depth = limits.maxDepth;
    options.max_tables = limits.maxTables;
    flatbuffers::Verifier verifier(bytes.data(), bytes.size(), options);
    if (!verifier.VerifyBuffer<T>(nullptr))
        return Status(ErrorCode::kProtocol, std::string(what) +
                                                " payload failed FlatBuffers verification (" +
                                                std::to_string(bytes.size()) + " bytes)");
    return flatbuffers::GetRoot<T>(bytes.data());
}

/// The finished buffer of `builder`, copied out.
std::vector<uint8_t> finishedBytes(flatbuffers::FlatBufferBuilder& builder);

/// Counts the bytes a decoder copies out of a payload's vectors and strings. A buffer written
/// by an encoder stores each vector once, so the total can never pass the payload's size; a
/// hostile buffer whose records all point at one large vector would pass it, and is refused
/// before that vector is copied a second time.
class DecodeBudget {
  public:
    explicit DecodeBudget(uint64_t payloadBytes) : mRemaining(payloadBytes) {}
    /// Takes `count` elements of `elementBytes`; kInvalidArgument naming `what` when over.
    Status take(uint64_t count, uint64_t elementBytes, const char* what);

  private:
    uint64_t mRemaining;
};

/// Bytes one element of a flatbuffers::Vector<E> occupies in the buffer.
template <typename E> struct WireElement { static constexpr uint64_t kBytes = sizeof(E); };
template <typename E> struct WireElement<const E*> {
    static constexpr uint64_t kBytes = sizeof(E);
};
template <typename E> struct WireElement<flatbuffers::Offset<E>> {
    static constexpr uint64_t kBytes = sizeof(flatbuffers::uoffset_t);
};

/// Copies `in` (absent = empty) into `out`, element by element through `convert(element,
/// record) -> Status`, after checking its length against `limit` and the budget.
template <typename E, typename T, typename Convert>
Status copyVector(const flatbuffers::Vector<E>* in, uint64_t limit, const char* limitName,
                  const char* what, DecodeBudget& budget, std::vector<T>& out, Convert convert) {
    const uint64_t n = in == nullptr ? 0 : in->size();
    if (n > limit) return limitExceeded(limitName, limit, n, what);
    TESSERA_RETURN_IF_ERROR(budget.take(n, WireElement<E>::kBytes, what));
    out.clear();
    out.reserve(n);
    for (uint64_t i = 0; i < n; ++i) {
        T record{};
        Status status = convert(in->Get(static_cast<flatbuffers::uoffset_t>(i)), record);
        if (!status.isOk())
            return withContext(std::move(status),
                               std::string(what) + "[" + std::to_string(i) + "]: ");
        out.push_back(std::move(record));
    }
    return Status::ok();
}

/// Copies a vector of scalars or plain structs whose bytes are laid out as `T` (checked by the
/// caller with static_asserts) in one memcpy, after the same checks as copyVector.
template <typename E, typename T>
Status copyBytes(const flatbuffers::Vector<E>* in, uint64_t limit, const char* limitName,
                 const char* what, DecodeBudget& budget, std::vector<T>& out) {
    static_assert(WireElement<E>::kBytes == sizeof(T) && std::is_trivially_copyable_v<T>);
    const uint64_t n = in == nullptr ? 0 : in->size();
    if (n > limit) return limitExceeded(limitName, limit, n, what);
    TESSERA_RETURN_IF_ERROR(budget.take(n, sizeof(T), what));
    out.resize(n);
    if (n > 0) std::memcpy(out.data(), in->Data(), n * sizeof(T));
    return Status::ok();
}

/// Copies a string (absent = empty) of at most `maxBytes` bytes. The bytes are taken as they
/// are: names need not be UTF-8.
Status copyString(const flatbuffers::String* in, uint64_t maxBytes, const char* limitName,
                  const char* what, DecodeBudget& budget, std::string& out);

/// Builds a vector, or no field at all when `values` is empty (an absent vector reads as empty).
template <typename T>
flatbuffers::Offset<flatbuffers::Vector<T>> vectorOrNone(flatbuffers::FlatBufferBuilder& b,
                                                         const std::vector<T>& values) {
    return values.empty() ? 0 : b.CreateVector(values);
}
flatbuffers::Offset<flatbuffers::String> stringOrNone(flatbuffers::FlatBufferBuilder& b,
                                                      const std::string& text);
flatbuffers::Offset<flatbuffers::Vector<flatbuffers::Offset<flatbuffers::String>>>
stringsOrNone(flatbuffers::FlatBufferBuilder& b, const std::vector<std::string>& texts);

/// Same-valued enum mapping between two enums with one-byte (or two-byte) underlying types.
template <typename To, typename From> constexpr To castEnum(From value) {
    return static_cast<To>(static_cast<std::underlying_type_t<From>>(value));
}

/// Runs `body` (returning Status or Result<T>), turning an allocation failure into
/// kOutOfMemory: the sizes were checked, but a machine can still run out.
template <typename Body>
auto catchAllocationFailure(const char* what, Body&& body) -> decltype(body()) {
    try {
        return body();
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory, std::string("out of memory while ") + what);
    } catch (const std::length_error&) {
        return Status(ErrorCode::kOutOfMemory, std::string("out of memory while ") + what);
    }
}

} // namespace tessera::wire::detail
