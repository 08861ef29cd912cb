// Frame header byte layout and the stream splitter (frame.h).
#include "tessera/wire/frame.h"

#include <new>
#include <string>

namespace tessera::wire {
namespace {

// Explicit little-endian byte order: the header is never memcpy'd as a struct, so host
// endianness and struct padding cannot leak onto the wire.
template <typename T> void putLittleEndian(uint8_t* out, T value) {
    for (size_t i = 0; i < sizeof(T); ++i)
        out[i] = static_cast<uint8_t>(value >> (8 * i));
}

template <typename T> T getLittleEndian(const uint8_t* in) {
    T value = 0;
    for (size_t i = 0; i < sizeof(T); ++i)
        value |= static_cast<T>(T{in[i]} << (8 * i));
    return value;
}

/// Capacity an idle reader keeps between frames.
constexpr size_t kRetainedBufferBytes = 1u << 20;

Status protocolError(std::string message) {
    return Status(ErrorCode::kProtocol, std::move(message));
}

std::string hex(uint32_t value) {
    static constexpr char kDigits[] = "0123456789abcdef";
    std::string out = "0x";
    for (int shift = 28; shift >= 0; shift -= 4)
        out += kDigits[(value >> shift) & 0xF];
    return out;
}

} // namespace

const char* messageTypeName(MessageType type) {
    switch (type) {
    case MessageType::kHello: return "Hello";
    case MessageType::kWelcome: return "Welcome";
    case MessageType::kSubmitJob: return "SubmitJob";
    case MessageType::kTile: return "Tile";
    case MessageType::kProgress: return "Progress";
    case MessageType::kJobDone: return "JobDone";
    case MessageType::kError: return "Error";
    case MessageType::kBusy: return "Busy";
    case MessageType::kCancel: return "Cancel";
    case MessageType::kUploadResource: return "UploadResource";
    case MessageType::kUploadAck: return "UploadAck";
    case MessageType::kPing: return "Ping";
    case MessageType::kPong: return "Pong";
    case MessageType::kDrain: return "Drain";
    }
    return "Unknown";
}

std::array<uint8_t, kFrameHeaderBytes> encodeFrameHeader(const FrameHeader& h) {
    std::array<uint8_t, kFrameHeaderBytes> out{};
    putLittleEndian(out.data() + 0, h.magic);
    putLittleEndian(out.data() + 4, h.version);
    putLittleEndian(out.data() + 6, h.type);
    putLittleEndian(out.data() + 8, h.flags);
    putLittleEndian(out.data() + 12, h.payloadBytes);
    putLittleEndian(out.data() + 16, h.requestId);
    return out;
}

FrameHeader decodeFrameHeader(std::span<const uint8_t> bytes) {
    const uint8_t* in = bytes.data();
    FrameHeader h;
    h.magic = getLittleEndian<uint32_t>(in + 0);
    h.version = getLittleEndian<uint16_t>(in + 4);
    h.type = getLittleEndian<uint16_t>(in + 6);
    h.flags = getLittleEndian<uint32_t>(in + 8);
    h.payloadBytes = getLittleEndian<uint32_t>(in + 12);
    h.requestId = getLittleEndian<uint64_t>(in + 16);
    return h;
}

Status checkFrameHeader(const FrameHeader& h, const FrameLimits& limits, uint16_t requiredVersion) {
    if (h.magic != kFrameMagic)
        return protocolError("bad frame magic " + hex(h.magic) + " (expected " + hex(kFrameMagic) +
                             ")");
    if (h.type < kFirstMessageType || h.type > kLastMessageType)
        return protocolError("unknown message type " + std::to_string(h.type));
    const MessageType type = h.messageType();
    const bool handshake = h.version == kHandshakeVersion &&
                           (type == MessageType::kHello || type == MessageType::kWelcome ||
                            type == MessageType::kError);
    if (!handshake && (h.version < kMinProtocolVersion || h.version > kMaxProtocolVersion))
        return protocolError("unsupported protocol version " + std::to_string(h.version) +
                             " (this build speaks " + std::to_string(kMinProtocolVersion) + ".." +
                             std::to_string(kMaxProtocolVersion) + ")");
    if (!handshake && requiredVersion != 0 && h.version != requiredVersion)
        return protocolError("frame version " + std::to_string(h.version) +
                             " differs from the negotiated version " +
                             std::to_string(requiredVersion));
    if ((h.flags & ~kKnownFrameFlags) != 0)
        return protocolError("unknown frame flags " + hex(h.flags));
    if (h.payloadBytes > limits.maxFrameBytes)
        return protocolError("payload of " + std::to_string(h.payloadBytes) +
                             " bytes is over maxFrameBytes (" +
                             std::to_string(limits.maxFrameBytes) + ")");
    return Status::ok();
}

Result<std::vector<uint8_t>> encodeFrame(MessageType type, uint64_t requestId,
                                         std::span<const uint8_t> payload,
                                         const FrameLimits& limits, uint16_t version) {
    if (payload.size() > limits.maxFrameBytes)
        return Status(ErrorCode::kLimitExceeded,
                      std::string(messageTypeName(type)) + " payload of " +
                          std::to_string(payload.size()) + " bytes is over maxFrameBytes (" +
                          std::to_string(limits.maxFrameBytes) + ")");
    FrameHeader h;
    h.version = version;
    h.type = static_cast<uint16_t>(type);
    h.payloadBytes = static_cast<uint32_t>(payload.size());
    h.requestId = requestId;
    const auto head = encodeFrameHeader(h);
    std::vector<uint8_t> out;
    out.reserve(head.size() + payload.size());
    out.insert(out.end(), head.begin(), head.end());
    out.insert(out.end(), payload.begin(), payload.end());
    return out;
}

void FrameReader::append(std::span<const uint8_t> bytes) {
    if (!mError.isOk()) return; // a failed stream is not read any further
    try {
        // Drop consumed bytes once they are the larger part of the buffer, so a long-lived
        // connection's buffer stays about one frame long.
        if (mStart > 0 && mStart >= mBuffer.size() / 2) {
            mBuffer.erase(mBuffer.begin(), mBuffer.begin() + static_cast<std::ptrdiff_t>(mStart));
            mStart = 0;
        }
        mBuffer.insert(mBuffer.end(), bytes.begin(), bytes.end());
    } catch (const std::bad_alloc&) {
        mError = Status(ErrorCode::kOutOfMemory, "out of memory buffering a frame");
    }
}

Frame FrameReader::takeFrame(const FrameHeader& header) {
    const size_t end = mStart + kFrameHeaderBytes + header.payloadBytes;
    Frame frame{header, {}};
    if (end == mBuffer.size() && mBuffer.size() > kRetainedBufferBytes) {
        // The frame is all that is buffered, and large: hand the buffer itself over, moving the
        // payload to its start, rather than holding two copies of it.
        mBuffer.erase(mBuffer.begin(),
                      mBuffer.begin() + static_cast<std::ptrdiff_t>(mStart + kFrameHeaderBytes));
        frame.payload = std::move(mBuffer);
        mBuffer = {};
        mStart = 0;
        return frame;
    }
    const auto payload =
        std::span<const uint8_t>(mBuffer).subspan(mStart + kFrameHeaderBytes, header.payloadBytes);
    frame.payload.assign(payload.begin(), payload.end());
    mStart = end;
    if (mStart == mBuffer.size()) {
        // Keep a small buffer for the next frame, but not the memory of one huge frame.
        if (mBuffer.capacity() > kRetainedBufferBytes) mBuffer = {};
        mBuffer.clear();
        mStart = 0;
    }
    return frame;
}

Result<std::optional<Frame>> FrameReader::next() {
    if (!mError.isOk()) return mError;
    if (bufferedBytes() < kFrameHeaderBytes) return std::optional<Frame>{};
    const FrameHeader header = decodeFrameHeader(std::span<const uint8_t>(mBuffer).subspan(mStart));
    if (Status s = checkFrameHeader(header, mLimits, mRequiredVersion); !s.isOk()) {
        mError = s;
        return s;
    }
    if (bufferedBytes() - kFrameHeaderBytes < header.payloadBytes) return std::optional<Frame>{};
    try {
        return std::optional<Frame>(takeFrame(header));
    } catch (const std::bad_alloc&) {
        mError = Status(ErrorCode::kOutOfMemory, "out of memory reading a frame");
        return mError;
    }
}

} // namespace tessera::wire
