#pragma once
/// \file
/// A connected stream socket (Unix or TCP) with whole-buffer sends and timed receives.
/// Plain POSIX: blocking descriptors, poll() for timeouts, MSG_NOSIGNAL so a closed peer is an
/// error and never a SIGPIPE.

#include "tessera/dl/status.h"

#include <cstdint>
#include <span>
#include <string>

namespace tessera::client {

/// Where a server listens: "unix:PATH" or "tcp:HOST:PORT" (HOST may be a name, an IPv4
/// address or a bracketed IPv6 address "[::1]").
struct ServerAddress {
    enum class Kind : uint8_t { kUnix, kTcp };
    Kind kind = Kind::kUnix;
    std::string path; ///< kUnix: the socket file
    std::string host; ///< kTcp
    uint16_t port = 0;

    /// The address as it was written ("unix:/run/tessera.sock").
    std::string toString() const;
};

/// Parses an address. Errors: kInvalidArgument naming what is wrong.
[[nodiscard]] Result<ServerAddress> parseServerAddress(const std::string& text);

/// One connected socket. Owns the descriptor (closed on destruction). sendAll() may be called
/// from one thread while another is in receive(); neither is safe concurrently with itself
/// (callers serialise their sends). shutdownBoth() is safe from any thread and wakes a blocked
/// receive().
class SocketStream {
  public:
    SocketStream() = default;
    ~SocketStream();
    SocketStream(SocketStream&& other) noexcept;
    SocketStream& operator=(SocketStream&& other) noexcept;
    SocketStream(const SocketStream&) = delete;
    SocketStream& operator=(const SocketStream&) = delete;

    /// Connects within `timeoutMs` (0 = no limit). Errors: kIo naming the address and errno text.
    [[nodiscard]] static Result<SocketStream> connect(const ServerAddress& address,
                                                      uint32_t timeoutMs);
    /// Adopts a connected descriptor (tests use socketpair()).
    static SocketStream adopt(int fd);

    /// Sends every byte of the buffers in order. Errors: kIo (peer gone, socket error).
    [[nodiscard]] Status sendAll(std::span<const uint8_t> first,
                                 std::span<const uint8_t> second = {});

    /// Receives up to `buffer.size()` bytes, waiting at most `timeoutMs` (-1 = forever).
    /// Returns the byte count; 0 means the peer closed the stream. Errors: kDeadlineExceeded
    /// on timeout, kIo on a socket error.
    [[nodiscard]] Result<size_t> receive(std::span<uint8_t> buffer, int timeoutMs);

    /// Shuts both directions down (a blocked receive() returns 0). Idempotent.
    void shutdownBoth();

    bool isOpen() const { return mFd >= 0; }

  private:
    explicit SocketStream(int fd) : mFd(fd) {}
    int mFd = -1;
};

} // namespace tessera::client
