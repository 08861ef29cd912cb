#include "tessera/client/socket_stream.h"

#include <cerrno>
#include <charconv>
#include <cstring>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <sys/un.h>
#include <unistd.h>
#include <utility>

namespace tessera::client {
namespace {

Status ioError(const std::string& what, int error) {
    return {ErrorCode::kIo, what + ": " + std::strerror(error)};
}

Status invalidAddress(const std::string& text, const std::string& why) {
    return {ErrorCode::kInvalidArgument,
            "server address '" + text + "' " + why + " (expected unix:PATH or tcp:HOST:PORT)"};
}

Result<ServerAddress> parseTcp(const std::string& text, std::string rest) {
    ServerAddress address;
    address.kind = ServerAddress::Kind::kTcp;
    const size_t colon = rest.rfind(':');
    if (colon == std::string::npos) return invalidAddress(text, "has no port");
    address.host = rest.substr(0, colon);
    const std::string port = rest.substr(colon + 1);
    if (address.host.size() >= 2 && address.host.front() == '[' && address.host.back() == ']')
        address.host = address.host.substr(1, address.host.size() - 2);
    if (address.host.empty()) return invalidAddress(text, "has no host");
    unsigned value = 0;
    auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
    if (ec != std::errc() || end != port.data() + port.size() || value == 0 || value > 65535)
        return invalidAddress(text, "has a bad port '" + port + "'");
    address.port = uint16_t(value);
    return address;
}

/// Waits for a non-blocking connect() to finish; restores blocking mode on success.
Status finishConnect(int fd, const std::string& what, uint32_t timeoutMs) {
    pollfd pfd{fd, POLLOUT, 0};
    const int ready = ::poll(&pfd, 1, timeoutMs == 0 ? -1 : int(timeoutMs));
    if (ready == 0) return {ErrorCode::kIo, what + ": connect timed out"};
    if (ready < 0) return ioError(what, errno);
    int error = 0;
    socklen_t length = sizeof error;
    if (::getsockopt(fd, SOL_SOCKET, SO_ERROR, &error, &length) != 0) error = errno;
    if (error != 0) return ioError(what, error);
    const int flags = ::fcntl(fd, F_GETFL);
    if (::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) != 0) return ioError(what, errno);
    return Status::ok();
}

/// A socket of `family`, connected to `address` within the timeout, or -1 and `status` set.
int connectOne(int family, int type, const sockaddr* address, socklen_t length,
               const std::string& what, uint32_t timeoutMs, Status& status) {
    const int fd = ::socket(family, type | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (fd < 0) {
        status = ioError(what, errno);
        return -1;
    }
    if (::connect(fd, address, length) == 0) {
        status = finishConnect(fd, what, timeoutMs);
    } else if (errno == EINPROGRESS || errno == EAGAIN) {
        status = finishConnect(fd, what, timeoutMs);
    } else {
        status = ioError(what, errno);
    }
    if (!status.isOk()) {
        ::close(fd);
        return -1;
    }
    return fd;
}

Result<int> connectUnix(const ServerAddress& address, uint32_t timeoutMs) {
    const std::string what = "connect to " + address.toString();
    sockaddr_un un{};
    un.sun_family = AF_UNIX;
    if (address.path.size() >= sizeof un.sun_path)
        return Status(ErrorCode::kInvalidArgument, what + ": socket path too long");
    std::memcpy(un.sun_path, address.path.c_str(), address.path.size() + 1);
    Status status;
    const int fd = connectOne(AF_UNIX, SOCK_STREAM, reinterpret_cast<const sockaddr*>(&un),
                              sizeof un, what, timeoutMs, status);
    if (fd < 0) return status;
    return fd;
}

Result<int> connectTcp(const ServerAddress& address, uint32_t timeoutMs) {
    const std::string what = "connect to " + address.toString();
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* found = nullptr;
    const std::string port = std::to_string(address.port);
    if (int rc = ::getaddrinfo(address.host.c_str(), port.c_str(), &hints, &found); rc != 0)
        return Status(ErrorCode::kIo, what + ": " + ::gai_strerror(rc));
    Status status(ErrorCode::kIo, what + ": no address");
    int fd = -1;
    for (addrinfo* ai = found; ai != nullptr && fd < 0; ai = ai->ai_next)
        fd = connectOne(ai->ai_family, ai->ai_socktype, ai->ai_addr, ai->ai_addrlen, what,
                        timeoutMs, status);
    ::freeaddrinfo(found);
    if (fd < 0) return status;
    // Tiles and small control frames are latency-sensitive; Nagle would hold them back.
    const int one = 1;
    (void)::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    return fd;
}

} // namespace

std::string ServerAddress::toString() const {
    if (kind == Kind::kUnix) return "unix:" + path;
    const bool v6 = host.find(':') != std::string::npos;
    return "tcp:" + (v6 ? "[" + host + "]" : host) + ":" + std::to_string(port);
}

Result<ServerAddress> parseServerAddress(const std::string& text) {
    if (text.rfind("unix:", 0) == 0) {
        ServerAddress address;
        address.path = text.substr(5);
        if (address.path.empty()) return invalidAddress(text, "has no path");
        return address;
    }
    if (text.rfind("tcp:", 0) == 0) return parseTcp(text, text.substr(4));
    return invalidAddress(text, "has no unix: or tcp: prefix");
}

SocketStream::~SocketStream() {
    if (mFd >= 0) ::close(mFd);
}

SocketStream::SocketStream(SocketStream&& other) noexcept : mFd(std::exchange(other.mFd, -1)) {}

SocketStream& SocketStream::operator=(SocketStream&& other) noexcept {
    if (this != &other) {
        if (mFd >= 0) ::close(mFd);
        mFd = std::exchange(other.mFd, -1);
    }
    return *this;
}

Result<SocketStream> SocketStream::connect(const ServerAddress& address, uint32_t timeoutMs) {
    Result<int> fd = address.kind == ServerAddress::Kind::kUnix ? connectUnix(address, timeoutMs)
                                                                : connectTcp(address, timeoutMs);
    if (!fd) return fd.status();
    return SocketStream(*fd);
}

SocketStream SocketStream::adopt(int fd) { return SocketStream(fd); }

Status SocketStream::sendAll(std::span<const uint8_t> first, std::span<const uint8_t> second) {
    iovec parts[2] = {{const_cast<uint8_t*>(first.data()), first.size()},
                      {const_cast<uint8_t*>(second.data()), second.size()}};
    size_t index = 0;
    while (index < 2) {
        if (parts[index].iov_len == 0) {
            ++index;
            continue;
        }
        msghdr message{};
        message.msg_iov = &parts[index];
        message.msg_iovlen = 2 - index;
        const ssize_t sent = ::sendmsg(mFd, &message, MSG_NOSIGNAL);
        if (sent < 0) {
            if (errno == EINTR) continue;
            return ioError("send", errno);
        }
        size_t left = size_t(sent);
        while (index < 2 && left >= parts[index].iov_len)
            left -= parts[index++].iov_len;
        if (index < 2) {
            parts[index].iov_base = static_cast<uint8_t*>(parts[index].iov_base) + left;
            parts[index].iov_len -= left;
        }
    }
    return Status::ok();
}

Result<size_t> SocketStream::receive(std::span<uint8_t> buffer, int timeoutMs) {
    for (;;) {
        if (timeoutMs >= 0) {
            pollfd pfd{mFd, POLLIN, 0};
            const int ready = ::poll(&pfd, 1, timeoutMs);
            if (ready == 0) return Status(ErrorCode::kDeadlineExceeded, "receive timed out");
            if (ready < 0 && errno != EINTR) return ioError("poll", errno);
            if (ready < 0) continue;
        }
        const ssize_t got = ::recv(mFd, buffer.data(), buffer.size(), 0);
        if (got >= 0) return size_t(got);
        if (errno == EINTR) continue;
        if (errno == ECONNRESET) return size_t(0);
        return ioError("receive", errno);
    }
}

void SocketStream::shutdownBoth() {
    if (mFd >= 0) (void)::shutdown(mFd, SHUT_RDWR);
}

} // namespace tessera::client
