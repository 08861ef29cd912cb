#pragma once
/// \file
/// A scripted stand-in for tesserad: accepts one connection on a temporary Unix socket and
/// runs a test's script against it, speaking PROTOCOL.md through the wire encoders.

#include "tessera/wire/messages.h"
#include "tessera/wire/submit_job.h"
#include "tessera/wire/tile.h"

#include <functional>
#include <string>
#include <thread>

namespace tessera::client::testing {

/// One accepted connection, seen from the server.
class FakeSession {
  public:
    explicit FakeSession(int fd) : mFd(fd) {}
    /// The next frame from the client; nullopt when it closed.
    std::optional<wire::Frame> readFrame();
    /// Reads the Hello and answers Welcome.
    void welcome();
    template <typename M> void send(const M& message, uint64_t requestId) {
        auto frame = wire::encodeMessageFrame(message, requestId);
        if (frame) sendBytes(*frame);
    }
    /// A tile of job `jobId` whose pixels are patternPixel() of each output pixel.
    void sendTile(uint64_t jobId, uint32_t index, render::PixelRect rect);
    void sendBytes(const std::vector<uint8_t>& bytes);
    /// Closes the connection now.
    void close();

  private:
    int mFd;
    wire::FrameReader mReader;
};

/// The RGBA the fake server paints at output pixel (x, y).
std::array<uint8_t, 4> patternPixel(uint32_t x, uint32_t y);

/// Listens at construction; the script runs on its own thread for the first connection.
class FakeServer {
  public:
    explicit FakeServer(std::function<void(FakeSession&)> script);
    ~FakeServer();
    /// "unix:/tmp/..." for Connection::connect().
    std::string address() const { return "unix:" + mPath; }

  private:
    std::string mPath;
    int mListenFd = -1;
    std::thread mThread;
};

} // namespace tessera::client::testing
