#pragma once
/// \file
/// Framing: how messages travel on a stream socket (Unix or TCP).
///
/// Every message is one frame: a fixed 24-byte little-endian header, then `payloadBytes` bytes
/// of payload (a FlatBuffers buffer of the type's table, or for kTile a tile header and raw
/// pixels, see tile.h). Byte layout of the header:
///
///     offset 0   u32 magic          kFrameMagic, the bytes "TSRA"
///     offset 4   u16 version        protocol version of this frame
///     offset 6   u16 type           MessageType
///     offset 8   u32 flags          no flags are defined in version 1: must be 0
///     offset 12  u32 payloadBytes   <= FrameLimits::maxFrameBytes
///     offset 16  u64 requestId      chosen by the client; replies carry the request's id
///
/// Hello and Welcome frames are always sent as kHandshakeVersion (1), whatever the peers speak
/// later; the Hello payload lists the versions the client speaks and the Welcome names the one
/// chosen. An Error refusing a Hello is sent as kHandshakeVersion too.

#include "tessera/dl/status.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace tessera::wire {

/// "TSRA" read as a little-endian u32.
inline constexpr uint32_t kFrameMagic = 0x41525354u;
inline constexpr size_t kFrameHeaderBytes = 24;
/// The versions this build speaks, lowest first. Frame headers must carry one of them.
inline constexpr uint16_t kMinProtocolVersion = 1;
inline constexpr uint16_t kMaxProtocolVersion = 2;
/// The version of Hello and Welcome frames (and of an Error refusing a Hello), always accepted
/// for those types.
inline constexpr uint16_t kHandshakeVersion = 1;
/// Flag bits defined by the newest version; a frame with any other bit set is rejected.
inline constexpr uint32_t kKnownFrameFlags = 0;

/// What a frame's payload is. Values are part of the protocol: never renumber, only append.
enum class MessageType : uint16_t {
    kHello = 1,           ///< client → server: versions, token, client name
    kWelcome = 2,         ///< server → client: chosen version, server name, limits
    kSubmitJob = 3,       ///< client → server: job parameters + display list
    kTile = 4,            ///< server → client: one rendered tile (tile.h)
    kProgress = 5,        ///< server → client: tiles done of total
    kJobDone = 6,         ///< server → client: the job's final status
    kError = 7,           ///< either way: a request failed
    kBusy = 8,            ///< server → client: queue full, retry after a delay
    kCancel = 9,          ///< client → server: stop a job
    kUploadResource = 10, ///< client → server: image pixels or an ICC profile, kept by hash
    kUploadAck = 11,      ///< server → client: the hash the upload is stored under
    kPing = 12,           ///< either way: liveness check
    kPong = 13,           ///< the answer to a ping, same nonce
    kDrain = 14,          ///< server → client: the server is going away
};
inline constexpr uint16_t kFirstMessageType = 1;
inline constexpr uint16_t kLastMessageType = 14;

/// Stable name of a type ("SubmitJob"); "Unknown" for values outside the enum. Never null.
const char* messageTypeName(MessageType type);

/// Named limits on frames.
struct FrameLimits {
    /// Largest payload accepted, bytes. A header announcing more is rejected before any of the
    /// payload is buffered.
    uint32_t maxFrameBytes = 256u << 20;
};

/// The fixed header, in host form.
struct FrameHeader {
    uint32_t magic = kFrameMagic;
    uint16_t version = kMaxProtocolVersion;
    uint16_t type = 0; ///< a MessageType value
    uint32_t flags = 0;
    uint32_t payloadBytes = 0;
    uint64_t requestId = 0;

    MessageType messageType() const { return static_cast<MessageType>(type); }
    bool operator==(const FrameHeader&) const = default;
};

/// A header plus its payload, as FrameReader hands it out. The payload is its own allocation
/// (suitably aligned for the FlatBuffers decoders).
struct Frame {
    FrameHeader header;
    std::vector<uint8_t> payload;
};

/// The header's 24 bytes, little-endian, in the layout above.
std::array<uint8_t, kFrameHeaderBytes> encodeFrameHeader(const FrameHeader& header);

/// Reads 24 bytes into a header without checking it. Precondition: bytes.size() >= 24.
FrameHeader decodeFrameHeader(std::span<const uint8_t> bytes);

/// Checks magic, version (kMinProtocolVersion..kMaxProtocolVersion, or exactly
/// `requiredVersion` when non-zero; kHandshakeVersion for Hello, Welcome and Error), type,
/// flags and payload size. Errors: kProtocol, with a
/// message naming the bad field and its value.
Status checkFrameHeader(const FrameHeader& header, const FrameLimits& limits,
                        uint16_t requiredVersion = 0);

/// A whole frame: header for `type` / `requestId` / `version`, then `payload`.
/// Errors: kLimitExceeded when the payload is over `limits.maxFrameBytes`.
[[nodiscard]] Result<std::vector<uint8_t>> encodeFrame(MessageType type, uint64_t requestId,
                                                       std::span<const uint8_t> payload,
                                                       const FrameLimits& limits = {},
                                                       uint16_t version = kMaxProtocolVersion);

/// Splits a byte stream into frames. Feed it what the socket delivers with append(), then call
/// next() until it returns an empty optional.
///
/// Each header is checked as soon as its 24 bytes are in (checkFrameHeader), so a bad magic,
/// version, type or oversized length fails at once, before any of its payload is buffered, and
/// no allocation is ever sized from a header. After an error the reader stays failed: the
/// stream cannot be resynchronised and the connection should be closed.
/// Not thread-safe: one reader per connection.
class FrameReader {
  public:
    explicit FrameReader(FrameLimits limits = {}) : mLimits(limits) {}

    /// Buffers bytes received from the stream. Memory grows with the unconsumed bytes, so call
    /// next() until it runs dry after every append.
    void append(std::span<const uint8_t> bytes);

    /// The next complete frame; an empty optional when more bytes are needed; kProtocol (sticky)
    /// when the stream broke the protocol; kOutOfMemory (sticky) when buffering failed.
    [[nodiscard]] Result<std::optional<Frame>> next();

    /// Replaces the limits for the frames not yet started (a server reads the hello under small
    /// limits and raises them once the client is authenticated).
    void setLimits(FrameLimits limits) { mLimits = limits; }

    /// After the hello exchange: accept only frames of this version (0 = any supported).
    void requireVersion(uint16_t version) { mRequiredVersion = version; }

    /// Bytes appended but not yet returned in a frame.
    size_t bufferedBytes() const { return mBuffer.size() - mStart; }

  private:
    /// Removes the complete frame at mStart from the buffer and returns it.
    Frame takeFrame(const FrameHeader& header);

    FrameLimits mLimits;
    uint16_t mRequiredVersion = 0;
    std::vector<uint8_t> mBuffer;
    size_t mStart = 0; ///< first unconsumed byte of mBuffer
    Status mError;     ///< sticky failure
};

} // namespace tessera::wire
