#include "fake_server.h"

#include <atomic>
#include <cstring>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

namespace tessera::client::testing {

std::optional<wire::Frame> FakeSession::readFrame() {
    uint8_t buffer[4096];
    for (;;) {
        auto frame = mReader.next();
        if (!frame) return std::nullopt;
        if (frame->has_value()) return std::move(**frame);
        const ssize_t got = ::recv(mFd, buffer, sizeof buffer, 0);
        if (got <= 0) return std::nullopt;
        mReader.append(std::span<const uint8_t>(buffer, size_t(got)));
    }
}

void FakeSession::welcome() {
    auto hello = readFrame();
    if (!hello) return;
    wire::Welcome welcome;
    welcome.serverName = "fake";
    send(welcome, hello->header.requestId);
}

std::array<uint8_t, 4> patternPixel(uint32_t x, uint32_t y) {
    return {uint8_t(x * 7), uint8_t(y * 11), uint8_t(x + y), 255};
}

void FakeSession::sendTile(uint64_t jobId, uint32_t index, render::PixelRect rect) {
    wire::TileHeader header;
    header.jobId = jobId;
    header.tileIndex = index;
    header.rect = rect;
    header.backend = index % 2 ? "gpu" : "cpu";
    header.strideBytes = uint64_t(rect.width) * 4 + 8; // padded rows, as a GPU readback may be
    std::vector<uint8_t> pixels(header.pixelBytes(), 0xEE);
    for (uint32_t y = 0; y < rect.height; ++y)
        for (uint32_t x = 0; x < rect.width; ++x) {
            const auto p = patternPixel(uint32_t(rect.x) + x, uint32_t(rect.y) + y);
            std::memcpy(&pixels[y * header.strideBytes + x * 4], p.data(), 4);
        }
    auto payload = wire::encodeTilePayload(header, pixels);
    if (!payload) return;
    auto frame = wire::encodeFrame(wire::MessageType::kTile, jobId, *payload);
    if (frame) sendBytes(*frame);
}

void FakeSession::sendBytes(const std::vector<uint8_t>& bytes) {
    size_t sent = 0;
    while (sent < bytes.size()) {
        const ssize_t n = ::send(mFd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
        if (n <= 0) return;
        sent += size_t(n);
    }
}

void FakeSession::close() { ::shutdown(mFd, SHUT_RDWR); }

FakeServer::FakeServer(std::function<void(FakeSession&)> script) {
    static std::atomic<int> counter{0};
    mPath = "/tmp/tessera-client-test-" + std::to_string(::getpid()) + "-" +
            std::to_string(counter++) + ".sock";
    ::unlink(mPath.c_str());
    mListenFd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strncpy(address.sun_path, mPath.c_str(), sizeof address.sun_path - 1);
    (void)::bind(mListenFd, reinterpret_cast<sockaddr*>(&address), sizeof address);
    (void)::listen(mListenFd, 4);
    mThread = std::thread([this, script = std::move(script)] {
        const int fd = ::accept(mListenFd, nullptr, nullptr);
        if (fd < 0) return;
        FakeSession session(fd);
        script(session);
        // Hold the connection until the client closes, as a server would.
        while (session.readFrame()) {
        }
        ::close(fd);
    });
}

FakeServer::~FakeServer() {
    ::shutdown(mListenFd, SHUT_RDWR);
    mThread.join();
    ::close(mListenFd);
    ::unlink(mPath.c_str());
}

} // namespace tessera::client::testing
