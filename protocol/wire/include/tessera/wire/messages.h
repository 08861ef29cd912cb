#pragma once
/// \file
/// The session and control messages and their payload codecs. Jobs are in submit_job.h,
/// tiles in tile.h, framing in frame.h.
///
/// A connection: the client sends Hello (frame version kHandshakeVersion), the server answers
/// Welcome with the version both speak, or Error (kProtocol: no common version; kUnauthenticated:
/// bad token) and closes. Then the client submits jobs (SubmitJob, request id = job id) and uploads
/// resources; the server answers each job with Tile and Progress frames and one final JobDone, or
/// with Busy or Error at once. Cancel, Ping/Pong work at any time; Drain announces shutdown.
///
/// Every `encode` writes the payload of one frame; every `decodeX` accepts any bytes and
/// returns the message or an error, never crashing: kProtocol when the bytes are not a valid
/// payload of that type, kLimitExceeded when a field is over its named limit.
/// All functions are pure and thread-safe.

#include "tessera/dl/display_list.h"
#include "tessera/wire/frame.h"
#include "tessera/wire/job_params.h"
#include "tessera/wire/resource_store.h"
#include "tessera/wire/sha256.h"

#include <string>
#include <vector>

namespace tessera::wire {

// Named limits on the small messages' fields (each has a test at limit + 1).
inline constexpr uint32_t kMaxNameBytes = 256;          ///< client, server and backend names
inline constexpr uint32_t kMaxTokenBytes = 4096;        ///< Hello::token
inline constexpr uint32_t kMaxMessageBytes = 64u << 10; ///< error and drain messages
inline constexpr uint32_t kMaxOfferedVersions = 64;     ///< Hello::versions

/// Client → server, the first frame of a connection (sent as kHandshakeVersion).
struct Hello {
    static constexpr MessageType kType = MessageType::kHello;
    std::vector<uint16_t> versions; ///< protocol versions the client speaks, any order
    std::string token;              ///< shared secret; empty = none
    std::string clientName;         ///< for logs and metrics
    bool operator==(const Hello&) const = default;
};

/// Server → client answer to Hello.
struct Welcome {
    static constexpr MessageType kType = MessageType::kWelcome;
    uint16_t version = kMaxProtocolVersion; ///< spoken from now on (FrameReader::requireVersion)
    std::string serverName;
    uint32_t maxFrameBytes = FrameLimits{}.maxFrameBytes;
    dl::Limits displayListLimits; ///< what the server's validator enforces
    JobLimits jobLimits;
};

/// Server → client: `done` of `total` tiles of the job are rendered.
struct Progress {
    static constexpr MessageType kType = MessageType::kProgress;
    uint32_t done = 0, total = 0;
    bool operator==(const Progress&) const = default;
};

/// Server → client: the job's last frame. `code` kOk = every tile was sent.
struct JobDone {
    static constexpr MessageType kType = MessageType::kJobDone;
    ErrorCode code = ErrorCode::kOk;
    std::string message;
    uint32_t tiles = 0; ///< tile frames sent for the job
    bool operator==(const JobDone&) const = default;
};

/// A request failed. `commandIndex` names the offending display-list command (dl::kNone if
/// the error is not about one); `retryable` says sending the same request later may succeed.
struct Error {
    static constexpr MessageType kType = MessageType::kError;
    ErrorCode code = ErrorCode::kInternal;
    std::string message;
    uint32_t commandIndex = dl::kNone;
    bool retryable = false;
    uint32_t retryAfterMs = 0;
    bool operator==(const Error&) const = default;
};

/// Server → client: the queue for this job's priority class is full.
struct Busy {
    static constexpr MessageType kType = MessageType::kBusy;
    uint32_t retryAfterMs = 0;
    bool operator==(const Busy&) const = default;
};

/// Client → server: stop job `jobId` (the request id of its SubmitJob).
struct Cancel {
    static constexpr MessageType kType = MessageType::kCancel;
    uint64_t jobId = 0;
    bool operator==(const Cancel&) const = default;
};

/// Client → server: bytes to keep and reference by SHA-256 in later jobs.
struct UploadResource {
    static constexpr MessageType kType = MessageType::kUploadResource;
    ResourceKind kind = ResourceKind::kImage;
    std::vector<uint8_t> bytes;
    bool operator==(const UploadResource&) const = default;
};

/// Server → client: the upload is stored under `hash` (computed by the server).
struct UploadAck {
    static constexpr MessageType kType = MessageType::kUploadAck;
    Sha256Digest hash{};
    bool operator==(const UploadAck&) const = default;
};

struct Ping {
    static constexpr MessageType kType = MessageType::kPing;
    uint64_t nonce = 0;
    bool operator==(const Ping&) const = default;
};

/// The answer to a Ping, with its nonce.
struct Pong {
    static constexpr MessageType kType = MessageType::kPong;
    uint64_t nonce = 0;
    bool operator==(const Pong&) const = default;
};

/// Server → client: the server is going away. Jobs running now finish within `deadlineMs`;
/// new ones should go elsewhere.
struct Drain {
    static constexpr MessageType kType = MessageType::kDrain;
    uint32_t deadlineMs = 0;
    std::string message;
    bool operator==(const Drain&) const = default;
};

/// The FlatBuffers payload of one frame of the message's type. These never fail: the small
/// messages have no size that could pass the frame limit except through their text, which the
/// decoders bound (an over-long text encodes, and the peer refuses it with kLimitExceeded).
std::vector<uint8_t> encode(const Hello& message);
std::vector<uint8_t> encode(const Welcome& message);
std::vector<uint8_t> encode(const Progress& message);
std::vector<uint8_t> encode(const JobDone& message);
std::vector<uint8_t> encode(const Error& message);
std::vector<uint8_t> encode(const Busy& message);
std::vector<uint8_t> encode(const Cancel& message);
/// Errors: kLimitExceeded when the bytes cannot fit one FlatBuffers buffer (2 GiB).
[[nodiscard]] Result<std::vector<uint8_t>> encode(const UploadResource& message);
std::vector<uint8_t> encode(const UploadAck& message);
std::vector<uint8_t> encode(const Ping& message);
std::vector<uint8_t> encode(const Pong& message);
std::vector<uint8_t> encode(const Drain& message);

/// Verifies and copies one payload. Errors: kProtocol when the bytes are not a valid buffer of
/// that table (or a required field is missing), kLimitExceeded when a text or list is over its
/// named limit above.
[[nodiscard]] Result<Hello> decodeHello(std::span<const uint8_t> payload);
[[nodiscard]] Result<Welcome> decodeWelcome(std::span<const uint8_t> payload);
[[nodiscard]] Result<Progress> decodeProgress(std::span<const uint8_t> payload);
[[nodiscard]] Result<JobDone> decodeJobDone(std::span<const uint8_t> payload);
/// Errors also: kProtocol for an Error whose code is kOk.
[[nodiscard]] Result<Error> decodeError(std::span<const uint8_t> payload);
[[nodiscard]] Result<Busy> decodeBusy(std::span<const uint8_t> payload);
[[nodiscard]] Result<Cancel> decodeCancel(std::span<const uint8_t> payload);
/// Errors also: kInvalidArgument for an unknown resource kind.
[[nodiscard]] Result<UploadResource> decodeUploadResource(std::span<const uint8_t> payload);
[[nodiscard]] Result<UploadAck> decodeUploadAck(std::span<const uint8_t> payload);
[[nodiscard]] Result<Ping> decodePing(std::span<const uint8_t> payload);
[[nodiscard]] Result<Pong> decodePong(std::span<const uint8_t> payload);
[[nodiscard]] Result<Drain> decodeDrain(std::span<const uint8_t> payload);

/// The versions this build speaks (kMinProtocolVersion..kMaxProtocolVersion), for Hello.
std::vector<uint16_t> supportedVersions();

/// The highest version in both lists. Errors: kProtocol when they share none.
[[nodiscard]] Result<uint16_t> negotiateVersion(std::span<const uint16_t> offered,
                                                std::span<const uint16_t> supported);

/// The command index a validator message names ("command 12 (fillPath): ..." anywhere in it),
/// or dl::kNone.
uint32_t commandIndexOf(const Status& status);

/// An Error message for a failed status: same code and message, commandIndexOf(status).
/// Precondition: !status.isOk().
Error errorFromStatus(const Status& status, bool retryable = false, uint32_t retryAfterMs = 0);

/// The status an Error message stands for.
Status statusFromError(const Error& error);

/// One whole frame for `message`: its payload after a header of type M::kType. Hello and
/// Welcome always go out as kHandshakeVersion (see frame.h); others as `version`.
/// Works for every message with an `encode` overload (SubmitJob too, see submit_job.h).
/// Errors: those of encode(), and kLimitExceeded when the payload is over `limits`.
template <typename M>
[[nodiscard]] Result<std::vector<uint8_t>>
encodeMessageFrame(const M& message, uint64_t requestId, const FrameLimits& limits = {},
                   uint16_t version = kMaxProtocolVersion);

// ---------------------------------------------------------------------------------------------
// Implementation

namespace detail {
inline Result<std::vector<uint8_t>> asResult(std::vector<uint8_t> bytes) { return bytes; }
inline Result<std::vector<uint8_t>> asResult(Result<std::vector<uint8_t>> bytes) { return bytes; }
} // namespace detail

template <typename M>
Result<std::vector<uint8_t>> encodeMessageFrame(const M& message, uint64_t requestId,
                                                const FrameLimits& limits, uint16_t version) {
    Result<std::vector<uint8_t>> payload = detail::asResult(encode(message));
    if (!payload.isOk()) return payload.status();
    const bool handshake = M::kType == MessageType::kHello || M::kType == MessageType::kWelcome;
    return encodeFrame(M::kType, requestId, *payload, limits,
                       handshake ? kHandshakeVersion : version);
}

} // namespace tessera::wire
