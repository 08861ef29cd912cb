#include "daemon_test_client.h"

#include "tessera/render/backends.h"

#include <arpa/inet.h>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <thread>
#include <unistd.h>

namespace tessera::server::test {
using Clock = std::chrono::steady_clock;

std::unique_ptr<TestClient> TestClient::connectUnix(const std::string& path) {
    const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strncpy(address.sun_path, path.c_str(), sizeof address.sun_path - 1);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
        ::close(fd);
        return nullptr;
    }
    return std::unique_ptr<TestClient>(new TestClient(fd));
}

std::unique_ptr<TestClient> TestClient::connectTcp(uint16_t port) {
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(port);
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
        ::close(fd);
        return nullptr;
    }
    return std::unique_ptr<TestClient>(new TestClient(fd));
}

TestClient::~TestClient() { closeSocket(); }

void TestClient::closeSocket() {
    if (mFd >= 0) ::close(mFd);
    mFd = -1;
}

bool TestClient::sendRaw(std::span<const uint8_t> bytes) {
    size_t sent = 0;
    while (sent < bytes.size()) {
        const ssize_t n = ::send(mFd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
        if (n <= 0) return false;
        sent += size_t(n);
    }
    return true;
}

std::optional<wire::Frame> TestClient::receive(std::chrono::milliseconds timeout) {
    const auto until = Clock::now() + timeout;
    for (;;) {
        Result<std::optional<wire::Frame>> next = mReader.next();
        if (!next.isOk()) return std::nullopt;
        if (next->has_value()) return std::move(**next);
        if (mEof || mFd < 0) return std::nullopt;
        const auto left =
            std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now());
        if (left.count() <= 0) return std::nullopt;
        pollfd p{mFd, POLLIN, 0};
        if (::poll(&p, 1, int(left.count())) <= 0) continue;
        uint8_t buffer[65536];
        const ssize_t n = ::recv(mFd, buffer, sizeof buffer, 0);
        if (n <= 0) {
            mEof = true;
            continue;
        }
        mReader.append(std::span<const uint8_t>(buffer, size_t(n)));
    }
}

std::optional<wire::Frame> TestClient::receiveType(wire::MessageType type,
                                                   std::chrono::milliseconds timeout) {
    const auto until = Clock::now() + timeout;
    while (Clock::now() < until) {
        auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now());
        std::optional<wire::Frame> frame = receive(left);
        if (!frame) return std::nullopt;
        if (frame->header.messageType() == type) return frame;
    }
    return std::nullopt;
}

bool TestClient::waitForClose(std::chrono::milliseconds timeout) {
    const auto until = Clock::now() + timeout;
    while (Clock::now() < until) {
        auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now());
        if (!receive(left)) return mEof;
    }
    return false;
}

std::optional<wire::Welcome> TestClient::hello(const std::string& token) {
    wire::Hello hello{wire::supportedVersions(), token, "daemon-test"};
    if (!send(hello, 1)) return std::nullopt;
    std::optional<wire::Frame> frame = receive();
    if (!frame || frame->header.messageType() != wire::MessageType::kWelcome) return std::nullopt;
    Result<wire::Welcome> welcome = wire::decodeWelcome(frame->payload);
    if (!welcome.isOk()) return std::nullopt;
    return std::move(welcome).value();
}

namespace {

/// The CPU renderer, delayed: stands in for a slow page without a slow machine.
class SlowRenderer final : public render::Renderer {
  public:
    SlowRenderer(std::unique_ptr<render::Renderer> inner, std::chrono::milliseconds delay)
        : mInner(std::move(inner)), mDelay(delay) {}
    const char* name() const override { return mInner->name(); }
    render::BackendKind kind() const override { return mInner->kind(); }
    render::Capabilities capabilities() const override { return mInner->capabilities(); }
    Status supports(const dl::DisplayList& list, const render::RenderOptions& o) const override {
        return mInner->supports(list, o);
    }
    Status render(const dl::DisplayList& list, const render::RenderTarget& target,
                  const render::RenderOptions& options) override {
        std::this_thread::sleep_for(mDelay);
        return mInner->render(list, target, options);
    }

  private:
    std::unique_ptr<render::Renderer> mInner;
    std::chrono::milliseconds mDelay;
};

class SlowCpuFactory final : public RendererFactory {
  public:
    explicit SlowCpuFactory(std::chrono::milliseconds delay) : mDelay(delay) {}
    Result<WorkerRenderers> createWorkerRenderers(uint32_t) override {
        auto cpu = render::createRenderer(render::BackendKind::kCpu, {1});
        if (!cpu.isOk()) return cpu.status();
        WorkerRenderers renderers;
        renderers.cpu = std::make_unique<SlowRenderer>(std::move(cpu).value(), mDelay);
        return renderers;
    }

  private:
    std::chrono::milliseconds mDelay;
};

} // namespace

std::shared_ptr<RendererFactory> slowCpuFactory(std::chrono::milliseconds delay) {
    return std::make_shared<SlowCpuFactory>(delay);
}

dl::DisplayList sampleList(uint32_t extraCommands) {
    dl::DisplayListBuilder builder({0, 0, 100, 80});
    const float red[3] = {0.9f, 0.1f, 0.1f}, blue[3] = {0.1f, 0.2f, 0.8f},
                green[3] = {0.2f, 0.7f, 0.3f};
    dl::PathBuilder rect, disc, tri;
    rect.rect(5, 5, 60, 40);
    disc.ellipse(60, 44, 30, 28);
    tri.moveTo(0, 80).lineTo(50, 16).lineTo(100, 80).close();
    builder.fillPath(builder.addPath(rect), 0, dl::FillRule::kNonZero,
                     builder.addSolidPaint(dl::kDeviceRGB, red));
    builder.fillPath(builder.addPath(disc), 0, dl::FillRule::kEvenOdd,
                     builder.addSolidPaint(dl::kDeviceRGB, blue, 0.7f));
    builder.fillPath(builder.addPath(tri), 0, dl::FillRule::kNonZero,
                     builder.addSolidPaint(dl::kDeviceRGB, green, 0.5f));
    for (uint32_t i = 0; i < extraCommands; ++i) {
        dl::PathBuilder small;
        small.rect(float(i % 90), 2, 4, 4);
        builder.fillPath(builder.addPath(small), 0, dl::FillRule::kNonZero,
                         builder.addSolidPaint(dl::kDeviceRGB, red));
    }
    Result<dl::DisplayList> list = builder.build();
    EXPECT_TRUE(list.isOk()) << list.status().toString();
    return std::move(list).value();
}

wire::JobParams sizedParams(uint32_t width, uint32_t height, uint32_t tileSize) {
    wire::JobParams params;
    params.width = width;
    params.height = height;
    params.tileSize = tileSize;
    params.backend = render::BackendKind::kCpu;
    return params;
}

wire::SubmitJob sampleJob(const wire::JobParams& params) {
    return wire::SubmitJob{params, sampleList(), {}};
}

void DaemonTest::SetUp() {
    static const bool logging = configureLogging("warn", "text").isOk();
    EXPECT_TRUE(logging);
    char pattern[] = "/tmp/tesserad-test-XXXXXX";
    ASSERT_NE(::mkdtemp(pattern), nullptr);
    mDir = pattern;
    mSocketPath = mDir + "/d.sock";
    mConfig.listen = {ListenAddress{ListenAddress::Kind::kUnix, mSocketPath, "", 0},
                      ListenAddress{ListenAddress::Kind::kTcp, "", "127.0.0.1", 0}};
    mConfig.http = "";
    mConfig.workers = 2;
    mConfig.backend = render::BackendKind::kCpu;
    mConfig.drainGraceSeconds = 30;
    mTuning.handleSignals = false;
    mTuning.notifySystemd = false;
    mTuning.helloTimeout = std::chrono::milliseconds(300);
}

void DaemonTest::TearDown() {
    mDaemon.reset();
    std::error_code ignored;
    std::filesystem::remove_all(mDir, ignored);
}

void DaemonTest::startDaemon() {
    ASSERT_TRUE(validateConfig(mConfig).isOk()) << validateConfig(mConfig).toString();
    mDaemon = std::make_unique<Daemon>(mConfig, mTuning);
    const Status started = mDaemon->start();
    ASSERT_TRUE(started.isOk()) << started.toString();
    ASSERT_TRUE(mDaemon->ready());
}

std::unique_ptr<TestClient> DaemonTest::connect() { return TestClient::connectUnix(mSocketPath); }

std::unique_ptr<TestClient> DaemonTest::connectTcp() {
    return TestClient::connectTcp(mDaemon->endpoints().at(1).address.port);
}

std::unique_ptr<TestClient> DaemonTest::welcomed(const std::string& token) {
    auto client = connect();
    EXPECT_NE(client, nullptr);
    if (!client) return nullptr;
    EXPECT_TRUE(client->hello(token).has_value());
    return client;
}

void DaemonTest::expectStillServing() {
    auto client = welcomed(mConfig.token);
    ASSERT_NE(client, nullptr);
    ASSERT_TRUE(client->send(wire::Ping{77}, 9));
    std::optional<wire::Frame> pong = client->receive();
    ASSERT_TRUE(pong.has_value());
    EXPECT_EQ(pong->header.messageType(), wire::MessageType::kPong);
    EXPECT_EQ(pong->header.requestId, 9u);
}

} // namespace tessera::server::test
