// The hello exchange (PROTOCOL.md §1), run synchronously before the reader thread starts.

#include "tessera/client/connection.h"

#include <chrono>

namespace tessera::client {
namespace {

using Clock = std::chrono::steady_clock;
constexpr uint64_t kHelloRequestId = 1;

/// Milliseconds left until `deadline` for poll(); -1 when there is no deadline.
int remainingMs(Clock::time_point deadline, bool limited) {
    if (!limited) return -1;
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    return left.count() > 0 ? int(left.count()) : 0;
}

/// Reads until one whole frame is in `frames`.
Result<wire::Frame> readOneFrame(SocketStream& stream, wire::FrameReader& frames,
                                 const std::string& peer, uint32_t timeoutMs) {
    const bool limited = timeoutMs != 0;
    const Clock::time_point deadline = Clock::now() + std::chrono::milliseconds(timeoutMs);
    std::vector<uint8_t> buffer(16 * 1024);
    for (;;) {
        auto frame = frames.next();
        if (!frame) return Status(frame.status().code(), peer + ": " + frame.status().message());
        if (frame->has_value()) return std::move(**frame);
        auto got = stream.receive(buffer, remainingMs(deadline, limited));
        if (!got && got.status().code() == ErrorCode::kDeadlineExceeded)
            return Status(ErrorCode::kIo, peer + ": no answer to the hello within " +
                                              std::to_string(timeoutMs) + " ms");
        if (!got) return Status(ErrorCode::kIo, peer + ": " + got.status().message());
        if (*got == 0)
            return Status(ErrorCode::kIo,
                          peer + ": the server closed the connection during the hello");
        frames.append(std::span<const uint8_t>(buffer.data(), *got));
    }
}

/// The Welcome, or the Error refusing the hello as a Status of the same code.
Result<wire::Welcome> interpretAnswer(const wire::Frame& frame, const std::string& peer) {
    if (frame.header.messageType() == wire::MessageType::kError) {
        auto error = wire::decodeError(frame.payload);
        if (!error)
            return Status(ErrorCode::kProtocol, peer + ": bad Error: " + error.status().message());
        const Status refused = wire::statusFromError(*error);
        return Status(refused.code(), peer + " refused the hello: " + refused.message());
    }
    if (frame.header.messageType() != wire::MessageType::kWelcome)
        return Status(ErrorCode::kProtocol, peer + " answered the hello with " +
                                                wire::messageTypeName(frame.header.messageType()));
    if (frame.header.requestId != kHelloRequestId)
        return Status(ErrorCode::kProtocol,
                      peer + ": Welcome with request id " + std::to_string(frame.header.requestId));
    auto welcome = wire::decodeWelcome(frame.payload);
    if (!welcome)
        return Status(ErrorCode::kProtocol, peer + ": bad Welcome: " + welcome.status().message());
    if (welcome->version < wire::kMinProtocolVersion ||
        welcome->version > wire::kMaxProtocolVersion)
        return Status(ErrorCode::kProtocol, peer + " chose protocol version " +
                                                std::to_string(welcome->version) +
                                                ", which this client does not speak");
    return welcome;
}

} // namespace

Result<std::unique_ptr<Connection>> Connection::connect(const std::string& address,
                                                        const ConnectOptions& options) {
    auto parsed = parseServerAddress(address);
    if (!parsed) return parsed.status();
    auto stream = SocketStream::connect(*parsed, options.timeoutMs);
    if (!stream) return stream.status();
    return handshake(std::move(stream).value(), options, parsed->toString());
}

Result<std::unique_ptr<Connection>>
Connection::handshake(SocketStream stream, const ConnectOptions& options, std::string peerName) {
    wire::Hello hello{wire::supportedVersions(), options.token, options.clientName};
    auto frame = wire::encodeMessageFrame(hello, kHelloRequestId);
    if (!frame) return frame.status();
    if (Status sent = stream.sendAll(*frame); !sent)
        return Status(ErrorCode::kIo, peerName + ": sending the hello: " + sent.message());
    wire::FrameReader frames;
    auto answer = readOneFrame(stream, frames, peerName, options.timeoutMs);
    if (!answer) return answer.status();
    auto welcome = interpretAnswer(*answer, peerName);
    if (!welcome) return welcome.status();
    frames.requireVersion(welcome->version);
    return std::unique_ptr<Connection>(new Connection(std::move(stream), std::move(frames),
                                                      std::move(welcome).value(),
                                                      std::move(peerName), options.timeoutMs));
}

} // namespace tessera::client
