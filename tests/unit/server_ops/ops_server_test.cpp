// The ops HTTP port in-process: a real Scheduler on the CPU backend, the server on 127.0.0.1:0,
// and a small synchronous Beast client. Renders are compared with what `tessera render` writes.

#include "prometheus_text.h"
#include "tessera/cli/render_command.h"
#include "tessera/dl/json.h"
#include "tessera/imageio/image_io.h"
#include "tessera/server/ops_server.h"
#include "tessera/wire/submit_job.h"
#include "test_renderers.h"

#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <sstream>
#include <sys/socket.h>
#include <sys/time.h>
#include <thread>

namespace tessera::server {
namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace fs = std::filesystem;
using net::ip::tcp;

constexpr const char* kSvg = R"(<svg xmlns="http://www.w3.org/2000/svg" width="120" height="90">
  <rect x="10" y="10" width="70" height="50" fill="#e03020"/>
  <circle cx="75" cy="50" r="30" fill="#2040d0" fill-opacity="0.6"/>
  <path d="M0 90 L60 20 L120 90 Z" fill="green" fill-opacity="0.5"/>
</svg>)";

struct Reply {
    unsigned status = 0;
    std::string contentType, retryAfter, allow, body;
};

/// One request on a fresh connection (Connection: close).
Reply request(uint16_t port, http::verb verb, const std::string& target,
              const std::string& body = {}, const std::string& contentType = {}) {
    net::io_context io;
    beast::tcp_stream stream(io);
    stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
    http::request<http::string_body> req(verb, target, 11);
    req.set(http::field::host, "127.0.0.1");
    if (!contentType.empty()) req.set(http::field::content_type, contentType);
    req.body() = body;
    req.keep_alive(false);
    req.prepare_payload();
    http::write(stream, req);
    beast::flat_buffer buffer;
    http::response_parser<http::string_body> parser;
    parser.body_limit(64u << 20);
    http::read(stream, buffer, parser);
    const auto& res = parser.get();
    return {unsigned(res.result_int()), std::string(res[http::field::content_type]),
            std::string(res[http::field::retry_after]), std::string(res[http::field::allow]),
            res.body()};
}

std::string readFile(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    return bytes.str();
}

/// An io_context run by one thread for the test's lifetime, and an ops server on it.
class OpsServerTest : public ::testing::Test {
  protected:
    void SetUp() override {
        mDir = fs::temp_directory_path() /
               ("tessera_ops_" + std::to_string(::getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::create_directories(mDir);
    }
    void TearDown() override {
        if (mServer) mServer->stop();
        mWork.reset();
        if (mThread.joinable()) mThread.join();
        mServer.reset();
        if (mScheduler) mScheduler->stop();
        std::error_code ignored;
        fs::remove_all(mDir, ignored);
    }

    void startScheduler(std::shared_ptr<RendererFactory> factory, SchedulerConfig config = {}) {
        mScheduler = std::make_unique<Scheduler>(config, std::move(factory));
        ASSERT_TRUE(mScheduler->start().isOk());
    }
    void startServer(OpsLimits limits = {}) {
        OpsHooks hooks;
        hooks.healthy = [this] { return mHealthy.load(); };
        hooks.ready = [this] { return mReady.load(); };
        hooks.counters = [] {
            DaemonCounters c;
            c.connectionsTotal = 9;
            return c;
        };
        auto server = startOpsServer(mIo, "127.0.0.1:0", *mScheduler, hooks, limits);
        ASSERT_TRUE(server.isOk()) << server.status().toString();
        mServer = std::move(server).value();
        mThread = std::thread([this] { mIo.run(); });
    }
    void startCpu(OpsLimits limits = {}) {
        startScheduler(createBackendRendererFactory(render::BackendKind::kCpu, {1}));
        startServer(limits);
    }
    uint16_t port() const { return mServer->port(); }

    /// What `tessera render INPUT -o out.png` writes, with `configure` setting the size.
    std::string cliPng(const std::string& inputName, const std::string& content,
                       void (*configure)(cli::RenderRequest&)) {
        cli::RenderRequest req;
        req.input = (mDir / inputName).string();
        req.output = (mDir / ("cli_" + inputName + ".png")).string();
        req.backend = render::BackendKind::kCpu;
        req.threads = 1;
        std::ofstream(req.input, std::ios::binary) << content;
        configure(req);
        std::ostringstream out, err;
        const Status status = cli::runRender(req, out, err);
        EXPECT_TRUE(status.isOk()) << status.toString();
        return readFile(req.output);
    }
    /// Decoded (premultiplied) pixels of PNG bytes.
    render::RgbaImage decode(const std::string& png, const std::string& name) {
        const fs::path path = mDir / name;
        std::ofstream(path, std::ios::binary) << png;
        auto image = imageio::readImage(path.string());
        EXPECT_TRUE(image.isOk()) << image.status().toString();
        return image.isOk() ? std::move(image).value() : render::RgbaImage();
    }
    void expectSamePixels(const std::string& a, const std::string& b) {
        const render::RgbaImage x = decode(a, "a.png"), y = decode(b, "b.png");
        ASSERT_EQ(x.width(), y.width());
        ASSERT_EQ(x.height(), y.height());
        ASSERT_GT(x.width(), 0u);
        EXPECT_EQ(0, std::memcmp(x.data(), y.data(), x.sizeBytes()));
    }

    fs::path mDir;
    net::io_context mIo;
    std::optional<net::executor_work_guard<net::io_context::executor_type>> mWork{
        net::make_work_guard(mIo)};
    std::thread mThread;
    std::unique_ptr<Scheduler> mScheduler;
    std::unique_ptr<OpsServer> mServer;
    std::atomic<bool> mHealthy = true, mReady = false;
};

TEST_F(OpsServerTest, HealthAndReadinessFollowTheHooks) {
    startCpu();
    EXPECT_EQ(request(port(), http::verb::get, "/healthz").status, 200u);
    EXPECT_EQ(request(port(), http::verb::get, "/healthz").body, "ok\n");
    EXPECT_EQ(request(port(), http::verb::get, "/readyz").status, 503u); // not warm yet
    mReady = true;
    EXPECT_EQ(request(port(), http::verb::get, "/readyz").status, 200u);
    mHealthy = false;
    EXPECT_EQ(request(port(), http::verb::get, "/healthz").status, 503u);
}

TEST_F(OpsServerTest, MetricsParseAsPrometheusText) {
    startCpu();
    const Reply reply = request(port(), http::verb::get, "/metrics");
    EXPECT_EQ(reply.status, 200u);
    EXPECT_EQ(reply.contentType.rfind("text/plain; version=0.0.4", 0), 0u) << reply.contentType;
    const auto text = testing::parsePromText(reply.body);
    EXPECT_TRUE(text.errors.empty()) << text.errors.front();
    EXPECT_EQ(text.value("tessera_workers", "tessera_workers"), 1);
    EXPECT_EQ(text.value("tessera_accepting", "tessera_accepting"), 1);
    EXPECT_EQ(text.value("tessera_connections_total", "tessera_connections_total"), 9);
}

TEST_F(OpsServerTest, RendersSvgLikeTheCli) {
    startCpu();
    const Reply reply =
        request(port(), http::verb::post, "/v1/render?width=96&backend=cpu", kSvg, "image/svg+xml");
    ASSERT_EQ(reply.status, 200u) << reply.body;
    EXPECT_EQ(reply.contentType, "image/png");
    const std::string expected =
        cliPng("page.svg", kSvg, [](cli::RenderRequest& r) { r.width = 96; });
    expectSamePixels(reply.body, expected);
    EXPECT_EQ(reply.body, expected); // same encoder, same bytes
    // Sniffed: no Content-Type at all.
    EXPECT_EQ(request(port(), http::verb::post, "/v1/render?width=96", kSvg).body, expected);
}

TEST_F(OpsServerTest, RendersJsonAndWireDisplayListsLikeTheCli) {
    startCpu();
    const dl::DisplayList list = testing::sampleList(100, 80);
    const std::string json = dl::writeJson(list);
    const Reply reply =
        request(port(), http::verb::post, "/v1/render?dpi=144", json, "application/json");
    ASSERT_EQ(reply.status, 200u) << reply.body;
    const std::string expected =
        cliPng("list.json", json, [](cli::RenderRequest& r) { r.dpi = 144.0f; });
    expectSamePixels(reply.body, expected);
    EXPECT_EQ(decode(reply.body, "size.png").width(), 200u);

    auto wire = wire::encodeDisplayList(list);
    ASSERT_TRUE(wire.isOk());
    const Reply binary =
        request(port(), http::verb::post, "/v1/render?dpi=144",
                std::string(wire->begin(), wire->end()), "application/x-tessera-display-list");
    ASSERT_EQ(binary.status, 200u) << binary.body;
    EXPECT_EQ(binary.body, reply.body);
}

TEST_F(OpsServerTest, BadRequestsGetJsonErrors) {
    startCpu();
    const Reply bad = request(port(), http::verb::post, "/v1/render", "{\"tessera\": 1, \"nope\"",
                              "application/json");
    EXPECT_EQ(bad.status, 400u);
    EXPECT_EQ(bad.contentType, "application/json");
    EXPECT_EQ(bad.body.rfind("{\"code\":\"Parse\",\"message\":\"", 0), 0u) << bad.body;
    const Reply query = request(port(), http::verb::post, "/v1/render?width=0", kSvg);
    EXPECT_EQ(query.status, 400u);
    EXPECT_NE(query.body.find("InvalidArgument"), std::string::npos) << query.body;
    EXPECT_EQ(request(port(), http::verb::post, "/v1/render", "not a document").status, 400u);
    EXPECT_EQ(request(port(), http::verb::get, "/nowhere").status, 404u);
    const Reply method = request(port(), http::verb::get, "/v1/render");
    EXPECT_EQ(method.status, 405u);
    EXPECT_EQ(method.allow, "POST");
    EXPECT_EQ(request(port(), http::verb::post, "/metrics").status, 405u);
    // The server is still serving.
    EXPECT_EQ(request(port(), http::verb::get, "/healthz").status, 200u);
}

TEST_F(OpsServerTest, OversizedBodyIs413) {
    OpsLimits limits;
    limits.maxBodyBytes = 1024;
    startCpu(limits);
    const Reply reply =
        request(port(), http::verb::post, "/v1/render", std::string(1025, ' '), "image/svg+xml");
    EXPECT_EQ(reply.status, 413u);
    EXPECT_NE(reply.body.find("LimitExceeded"), std::string::npos);
    EXPECT_EQ(request(port(), http::verb::post, "/v1/render?width=8", kSvg).status, 200u);
}

TEST_F(OpsServerTest, KeepAliveServesSeveralRequestsOnOneConnection) {
    startCpu();
    net::io_context io;
    beast::tcp_stream stream(io);
    stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port()));
    beast::flat_buffer buffer;
    for (const char* target : {"/healthz", "/metrics", "/healthz"}) {
        http::request<http::string_body> req(http::verb::get, target, 11);
        req.set(http::field::host, "127.0.0.1");
        http::write(stream, req);
        http::response<http::string_body> res;
        http::read(stream, buffer, res);
        EXPECT_EQ(res.result_int(), 200u) << target;
        EXPECT_TRUE(res.keep_alive());
    }
}

TEST_F(OpsServerTest, ConnectionsOverTheLimitGet503) {
    OpsLimits limits;
    limits.maxConnections = 1;
    startCpu(limits);
    net::io_context io;
    beast::tcp_stream held(io);
    held.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port()));
    http::request<http::string_body> req(http::verb::get, "/healthz", 11);
    http::write(held, req);
    beast::flat_buffer buffer;
    http::response<http::string_body> res;
    http::read(held, buffer, res); // the held connection is registered and served
    EXPECT_EQ(res.result_int(), 200u);
    const Reply refused = request(port(), http::verb::get, "/healthz");
    EXPECT_EQ(refused.status, 503u);
    EXPECT_EQ(refused.retryAfter, "1");
}

TEST_F(OpsServerTest, IdleConnectionsTimeOut) {
    OpsLimits limits;
    limits.requestTimeoutMs = 50;
    startCpu(limits);
    net::io_context io;
    beast::tcp_stream idle(io);
    idle.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port()));
    const timeval hangGuard{10, 0}; // a blocking read below must not hang the test
    ::setsockopt(idle.socket().native_handle(), SOL_SOCKET, SO_RCVTIMEO, &hangGuard,
                 sizeof hangGuard);
    char byte = 0;
    beast::error_code ec;
    idle.socket().read_some(net::buffer(&byte, 1), ec);
    EXPECT_TRUE(ec == net::error::eof || ec == net::error::connection_reset) << ec.message();
}

TEST_F(OpsServerTest, FullQueueIs503WithRetryAfter) {
    auto gate = std::make_shared<testing::RenderGate>(false);
    SchedulerConfig config;
    config.queue.classes[0].maxQueuedJobs = 1;
    startScheduler(testing::gatedCpuFactory(gate), config);
    startServer();
    // One job on the worker (blocked at the gate), one queued: the interactive queue is full.
    testing::JobWatcher running, queued;
    const dl::DisplayList list = testing::sampleList();
    ASSERT_TRUE(mScheduler->submit(1, testing::sizedParams(16, 16, 16), list, running.callbacks())
                    .status.isOk());
    ASSERT_TRUE(gate->waitForCalls(1));
    ASSERT_TRUE(mScheduler->submit(1, testing::sizedParams(16, 16, 16), list, queued.callbacks())
                    .status.isOk());
    const Reply reply = request(port(), http::verb::post, "/v1/render?width=16",
                                dl::writeJson(list), "application/json");
    EXPECT_EQ(reply.status, 503u);
    EXPECT_NE(reply.body.find("\"code\":\"Busy\""), std::string::npos) << reply.body;
    ASSERT_FALSE(reply.retryAfter.empty());
    EXPECT_GE(std::stoi(reply.retryAfter), 1);
    gate->open();
    running.waitDone();
    queued.waitDone();
}

TEST_F(OpsServerTest, StopClosesThePort) {
    startCpu();
    EXPECT_EQ(request(port(), http::verb::get, "/healthz").status, 200u);
    const uint16_t bound = port();
    mServer->stop();
    mServer->stop(); // idempotent
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    EXPECT_THROW(request(bound, http::verb::get, "/healthz"), boost::system::system_error);
}

TEST(OpsServerStartTest, RefusesBadAddresses) {
    net::io_context io;
    Scheduler scheduler({}, createBackendRendererFactory(render::BackendKind::kCpu, {1}));
    for (const char* bad : {"127.0.0.1", "nohost:80", "127.0.0.1:99999", "[::1]:x"}) {
        auto server = startOpsServer(io, bad, scheduler, {});
        ASSERT_FALSE(server.isOk()) << bad;
        EXPECT_EQ(server.status().code(), ErrorCode::kInvalidArgument) << bad;
    }
}

} // namespace
} // namespace tessera::server
