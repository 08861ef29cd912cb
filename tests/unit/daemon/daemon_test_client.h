#pragma once
/// \file
/// Test helpers for the daemon tests: a blocking raw-socket client that speaks the wire format,
/// a fixture that runs a Daemon in-process on a temporary Unix socket and TCP 127.0.0.1:0, and
/// the small display list the jobs render.

#include "tessera/dl/builder.h"
#include "tessera/server/daemon.h"
#include "tessera/wire/frame.h"
#include "tessera/wire/messages.h"
#include "tessera/wire/submit_job.h"

#include <chrono>
#include <gtest/gtest.h>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace tessera::server::test {

/// A blocking client over a raw socket. Not thread-safe.
class TestClient {
  public:
    static std::unique_ptr<TestClient> connectUnix(const std::string& path);
    static std::unique_ptr<TestClient> connectTcp(uint16_t port);
    ~TestClient();

    bool sendRaw(std::span<const uint8_t> bytes);
    template <typename M> bool send(const M& message, uint64_t requestId) {
        Result<std::vector<uint8_t>> frame = wire::encodeMessageFrame(message, requestId);
        return frame.isOk() && sendRaw(*frame);
    }
    /// The next frame, or nullopt at EOF, on a protocol error or after `timeout`.
    std::optional<wire::Frame>
    receive(std::chrono::milliseconds timeout = std::chrono::seconds(10));
    /// The next frame of `type`, skipping others (Progress, Tile...); nullopt as receive().
    std::optional<wire::Frame>
    receiveType(wire::MessageType type,
                std::chrono::milliseconds timeout = std::chrono::seconds(20));
    /// True when the server closes the connection within `timeout` (frames before it ignored).
    bool waitForClose(std::chrono::milliseconds timeout = std::chrono::seconds(5));
    /// Hello with `token`; the Welcome, or nullopt.
    std::optional<wire::Welcome> hello(const std::string& token = "");
    void closeSocket();

  private:
    explicit TestClient(int fd) : mFd(fd) {}
    int mFd = -1;
    wire::FrameReader mReader;
    bool mEof = false;
};

/// A list on a 100 × 80 page with three filled paths (and `extraCommands` more rectangles).
dl::DisplayList sampleList(uint32_t extraCommands = 0);
/// Params for a width × height CPU render in tiles of `tileSize`.
wire::JobParams sizedParams(uint32_t width, uint32_t height, uint32_t tileSize);
/// A SubmitJob of sampleList() with `params`.
wire::SubmitJob sampleJob(const wire::JobParams& params);

/// A factory whose workers render on the CPU after sleeping `delay` per tile, so that jobs last
/// long enough to be cancelled or drained without producing much output.
std::shared_ptr<RendererFactory> slowCpuFactory(std::chrono::milliseconds delay);

/// Runs a Daemon on a fresh Unix socket and TCP 127.0.0.1:0.
class DaemonTest : public ::testing::Test {
  protected:
    void SetUp() override;
    void TearDown() override;
    /// Starts the daemon with mConfig and mTuning (tests adjust them first).
    void startDaemon();
    std::unique_ptr<TestClient> connect();    ///< over the Unix socket
    std::unique_ptr<TestClient> connectTcp(); ///< over TCP
    /// A connected client past the handshake.
    std::unique_ptr<TestClient> welcomed(const std::string& token = "");
    /// A new client can still say Hello and Ping.
    void expectStillServing();

    std::string mDir;
    std::string mSocketPath;
    DaemonConfig mConfig;
    DaemonTuning mTuning;
    std::unique_ptr<Daemon> mDaemon;
};

} // namespace tessera::server::test
