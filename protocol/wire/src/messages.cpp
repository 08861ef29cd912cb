// Payload codecs of the session and control messages (messages.h).
#include "tessera/wire/messages.h"

#include "codec_internal.h"
#include "params_codec.h"

#include <algorithm>
#include <cctype>

namespace tessera::wire {
namespace {

using detail::DecodeBudget;
using flatbuffers::FlatBufferBuilder;

/// Verifies `payload` as a `Table` and reads it into a fresh `M` with `read(table, budget, m)`.
template <typename M, typename Table, typename Read>
Result<M> decodeWith(std::span<const uint8_t> payload, const char* what, Read read) {
    return detail::catchAllocationFailure(what, [&]() -> Result<M> {
        const detail::AlignedPayload aligned(payload);
        Result<const Table*> root = detail::verifyRoot<Table>(aligned.bytes(), what);
        if (!root.isOk()) return root.status();
        DecodeBudget budget(payload.size());
        M message;
        TESSERA_RETURN_IF_ERROR(
            detail::withContext(read(**root, budget, message), std::string(what) + ": "));
        return message;
    });
}

template <typename Offset> std::vector<uint8_t> finish(FlatBufferBuilder& b, Offset root) {
    b.Finish(root);
    return detail::finishedBytes(b);
}

Status readName(const flatbuffers::String* in, const char* what, DecodeBudget& budget,
                std::string& out) {
    return detail::copyString(in, kMaxNameBytes, "kMaxNameBytes", what, budget, out);
}

Status readText(const flatbuffers::String* in, const char* what, DecodeBudget& budget,
                std::string& out) {
    return detail::copyString(in, kMaxMessageBytes, "kMaxMessageBytes", what, budget, out);
}

fb::Sha256 toFb(const Sha256Digest& digest) {
    return fb::Sha256(flatbuffers::span<const uint8_t, 32>(digest));
}

Sha256Digest fromFb(const fb::Sha256* hash) {
    Sha256Digest digest{};
    if (hash != nullptr) std::copy(hash->bytes()->begin(), hash->bytes()->end(), digest.begin());
    return digest;
}

} // namespace

// ---------------------------------------------------------------------------------------------
// Encoders

std::vector<uint8_t> encode(const Hello& m) {
    FlatBufferBuilder b;
    const auto versions = detail::vectorOrNone(b, m.versions);
    const auto token = detail::stringOrNone(b, m.token);
    const auto name = detail::stringOrNone(b, m.clientName);
    return finish(b, fb::CreateHello(b, versions, token, name));
}

std::vector<uint8_t> encode(const Welcome& m) {
    FlatBufferBuilder b;
    const auto name = detail::stringOrNone(b, m.serverName);
    const auto dlLimits = detail::encodeLimits(b, m.displayListLimits);
    const auto jobLimits = detail::encodeLimits(b, m.jobLimits);
    return finish(b, fb::CreateWelcome(b, m.version, name, m.maxFrameBytes, dlLimits, jobLimits));
}

std::vector<uint8_t> encode(const Progress& m) {
    FlatBufferBuilder b;
    return finish(b, fb::CreateProgress(b, m.done, m.total));
}

std::vector<uint8_t> encode(const JobDone& m) {
    FlatBufferBuilder b;
    const auto text = detail::stringOrNone(b, m.message);
    return finish(b, fb::CreateJobDone(b, static_cast<uint16_t>(m.code), text, m.tiles));
}

std::vector<uint8_t> encode(const Error& m) {
    FlatBufferBuilder b;
    const auto text = detail::stringOrNone(b, m.message);
    return finish(b, fb::CreateError(b, static_cast<uint16_t>(m.code), text, m.commandIndex,
                                     m.retryable, m.retryAfterMs));
}

std::vector<uint8_t> encode(const Busy& m) {
    FlatBufferBuilder b;
    return finish(b, fb::CreateBusy(b, m.retryAfterMs));
}

std::vector<uint8_t> encode(const Cancel& m) {
    FlatBufferBuilder b;
    return finish(b, fb::CreateCancel(b, m.jobId));
}

Result<std::vector<uint8_t>> encode(const UploadResource& m) {
    // The bytes plus the table and vector headers must fit one FlatBuffers buffer.
    if (m.bytes.size() > detail::kMaxFlatBufferBytes - 64)
        return detail::limitExceeded("the FlatBuffers buffer size", detail::kMaxFlatBufferBytes,
                                     m.bytes.size(), "bytes of upload");
    return detail::catchAllocationFailure(
        "encoding an upload", [&]() -> Result<std::vector<uint8_t>> {
            FlatBufferBuilder b(m.bytes.size() + 64);
            const auto bytes = detail::vectorOrNone(b, m.bytes);
            return finish(
                b, fb::CreateUploadResource(b, detail::castEnum<fb::ResourceKind>(m.kind), bytes));
        });
}

std::vector<uint8_t> encode(const UploadAck& m) {
    FlatBufferBuilder b;
    const fb::Sha256 hash = toFb(m.hash);
    return finish(b, fb::CreateUploadAck(b, &hash));
}

std::vector<uint8_t> encode(const Ping& m) {
    FlatBufferBuilder b;
    return finish(b, fb::CreatePing(b, m.nonce));
}

std::vector<uint8_t> encode(const Pong& m) {
    FlatBufferBuilder b;
    return finish(b, fb::CreatePong(b, m.nonce));
}

std::vector<uint8_t> encode(const Drain& m) {
    FlatBufferBuilder b;
    const auto text = detail::stringOrNone(b, m.message);
    return finish(b, fb::CreateDrain(b, m.deadlineMs, text));
}

// ---------------------------------------------------------------------------------------------
// Decoders

Result<Hello> decodeHello(std::span<const uint8_t> payload) {
    return decodeWith<Hello, fb::Hello>(
        payload, "Hello", [](const fb::Hello& in, DecodeBudget& budget, Hello& out) {
            TESSERA_RETURN_IF_ERROR(detail::copyBytes(in.versions(), kMaxOfferedVersions,
                                                      "kMaxOfferedVersions", "versions", budget,
                                                      out.versions));
            TESSERA_RETURN_IF_ERROR(detail::copyString(in.token(), kMaxTokenBytes, "kMaxTokenBytes",
                                                       "token", budget, out.token));
            return readName(in.client_name(), "client name", budget, out.clientName);
        });
}

Result<Welcome> decodeWelcome(std::span<const uint8_t> payload) {
    return decodeWith<Welcome, fb::Welcome>(
        payload, "Welcome", [](const fb::Welcome& in, DecodeBudget& budget, Welcome& out) {
            out.version = in.version();
            out.maxFrameBytes = in.max_frame_bytes();
            if (in.display_list_limits() == nullptr || in.job_limits() == nullptr)
                return Status(ErrorCode::kProtocol, "limits missing");
            out.displayListLimits = detail::decodeLimits(*in.display_list_limits());
            out.jobLimits = detail::decodeLimits(*in.job_limits());
            return readName(in.server_name(), "server name", budget, out.serverName);
        });
}

Result<Progress> decodeProgress(std::span<const uint8_t> payload) {
    return decodeWith<Progress, fb::Progress>(
        payload, "Progress", [](const fb::Progress& in, DecodeBudget&, Progress& out) {
            out.done = in.done();
            out.total = in.total();
            if (out.done > out.total)
                return Status(ErrorCode::kProtocol, "done (" + std::to_string(out.done) +
                                                        ") is over total (" +
                                                        std::to_string(out.total) + ")");
            return Status::ok();
        });
}

Result<JobDone> decodeJobDone(std::span<const uint8_t> payload) {
    return decodeWith<JobDone, fb::JobDone>(
        payload, "JobDone", [](const fb::JobDone& in, DecodeBudget& budget, JobDone& out) {
            // A code this build does not know (a newer peer's) is kept as it is.
            out.code = static_cast<ErrorCode>(in.code());
            out.tiles = in.tiles();
            return readText(in.message(), "message", budget, out.message);
        });
}

Result<Error> decodeError(std::span<const uint8_t> payload) {
    return decodeWith<Error, fb::Error>(
        payload, "Error", [](const fb::Error& in, DecodeBudget& budget, Error& out) {
            out.code = static_cast<ErrorCode>(in.code());
            if (out.code == ErrorCode::kOk)
                return Status(ErrorCode::kProtocol, "an error with code Ok");
            out.commandIndex = in.command_index();
            out.retryable = in.retryable();
            out.retryAfterMs = in.retry_after_ms();
            return readText(in.message(), "message", budget, out.message);
        });
}

Result<Busy> decodeBusy(std::span<const uint8_t> payload) {
    return decodeWith<Busy, fb::Busy>(payload, "Busy",
                                      [](const fb::Busy& in, DecodeBudget&, Busy& out) {
                                          out.retryAfterMs = in.retry_after_ms();
                                          return Status::ok();
                                      });
}

Result<Cancel> decodeCancel(std::span<const uint8_t> payload) {
    return decodeWith<Cancel, fb::Cancel>(payload, "Cancel",
                                          [](const fb::Cancel& in, DecodeBudget&, Cancel& out) {
                                              out.jobId = in.job_id();
                                              return Status::ok();
                                          });
}

Result<UploadResource> decodeUploadResource(std::span<const uint8_t> payload) {
    return decodeWith<UploadResource, fb::UploadResource>(
        payload, "UploadResource",
        [](const fb::UploadResource& in, DecodeBudget& budget, UploadResource& out) {
            const auto kind = static_cast<uint8_t>(in.kind());
            if (kind >= kResourceKindCount)
                return detail::invalid("unknown resource kind " + std::to_string(kind));
            out.kind = static_cast<ResourceKind>(kind);
            return detail::copyBytes(in.bytes(), detail::kMaxFlatBufferBytes, "the payload size",
                                     "bytes", budget, out.bytes);
        });
}

Result<UploadAck> decodeUploadAck(std::span<const uint8_t> payload) {
    return decodeWith<UploadAck, fb::UploadAck>(
        payload, "UploadAck", [](const fb::UploadAck& in, DecodeBudget&, UploadAck& out) {
            if (in.hash() == nullptr) return Status(ErrorCode::kProtocol, "hash missing");
            out.hash = fromFb(in.hash());
            return Status::ok();
        });
}

Result<Ping> decodePing(std::span<const uint8_t> payload) {
    return decodeWith<Ping, fb::Ping>(payload, "Ping",
                                      [](const fb::Ping& in, DecodeBudget&, Ping& out) {
                                          out.nonce = in.nonce();
                                          return Status::ok();
                                      });
}

Result<Pong> decodePong(std::span<const uint8_t> payload) {
    return decodeWith<Pong, fb::Pong>(payload, "Pong",
                                      [](const fb::Pong& in, DecodeBudget&, Pong& out) {
                                          out.nonce = in.nonce();
                                          return Status::ok();
                                      });
}

Result<Drain> decodeDrain(std::span<const uint8_t> payload) {
    return decodeWith<Drain, fb::Drain>(
        payload, "Drain", [](const fb::Drain& in, DecodeBudget& budget, Drain& out) {
            out.deadlineMs = in.deadline_ms();
            return readText(in.message(), "message", budget, out.message);
        });
}

// ---------------------------------------------------------------------------------------------
// Handshake and error helpers

std::vector<uint16_t> supportedVersions() {
    std::vector<uint16_t> versions;
    for (uint32_t v = kMinProtocolVersion; v <= kMaxProtocolVersion; ++v)
        versions.push_back(static_cast<uint16_t>(v));
    return versions;
}

Result<uint16_t> negotiateVersion(std::span<const uint16_t> offered,
                                  std::span<const uint16_t> supported) {
    uint16_t best = 0;
    for (uint16_t v : offered)
        if (v > best && std::find(supported.begin(), supported.end(), v) != supported.end())
            best = v;
    if (best == 0) {
        std::string list;
        for (uint16_t v : offered)
            list += (list.empty() ? "" : ", ") + std::to_string(v);
        return Status(ErrorCode::kProtocol, "no common protocol version (client offers [" + list +
                                                "], server speaks " +
                                                std::to_string(kMinProtocolVersion) + ".." +
                                                std::to_string(kMaxProtocolVersion) + ")");
    }
    return best;
}

uint32_t commandIndexOf(const Status& status) {
    const std::string& text = status.message();
    static constexpr std::string_view kPrefix = "command ";
    for (size_t at = text.find(kPrefix); at != std::string::npos; at = text.find(kPrefix, at + 1)) {
        size_t i = at + kPrefix.size();
        uint64_t index = 0;
        const size_t digitsStart = i;
        while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])) &&
               index <= dl::kNone)
            index = index * 10 + static_cast<uint64_t>(text[i++] - '0');
        // The validator writes "command N (tag): ".
        if (i > digitsStart && index < dl::kNone && text.compare(i, 2, " (") == 0)
            return static_cast<uint32_t>(index);
    }
    return dl::kNone;
}

Error errorFromStatus(const Status& status, bool retryable, uint32_t retryAfterMs) {
    Error e;
    e.code = status.code();
    e.message = status.message().substr(0, kMaxMessageBytes);
    e.commandIndex = commandIndexOf(status);
    e.retryable = retryable;
    e.retryAfterMs = retryAfterMs;
    return e;
}

Status statusFromError(const Error& error) { return Status(error.code, error.message); }

} // namespace tessera::wire
