#include "fake_server.h"
#include "sample_lists.h"
#include "tessera/client/connection.h"
#include "tessera/client/tile_assembler.h"

#include <cstring>
#include <future>
#include <gtest/gtest.h>

namespace tessera::client {
namespace {

using testing::FakeServer;
using testing::FakeSession;

dl::DisplayList sampleList() { return dl::testing::mustValidate(dl::testing::simpleData()); }

/// Reads one SubmitJob (skipping nothing else) and returns its request id, 0 on failure.
uint64_t readSubmit(FakeSession& session, wire::JobParams* params = nullptr) {
    auto frame = session.readFrame();
    EXPECT_TRUE(frame.has_value());
    if (!frame) return 0;
    EXPECT_EQ(frame->header.messageType(), wire::MessageType::kSubmitJob);
    auto job = wire::decodeSubmitJob(frame->payload);
    EXPECT_TRUE(job.isOk()) << job.status().toString();
    if (!job) session.close(); // the client's wait() then ends kIo instead of hanging
    if (!job) return 0;
    if (params) *params = job->params;
    return frame->header.requestId;
}

std::unique_ptr<Connection> mustConnect(const FakeServer& server) {
    auto connection = Connection::connect(server.address(), {"secret", "test", 2000});
    EXPECT_TRUE(connection.isOk()) << connection.status().toString();
    return connection ? std::move(connection).value() : nullptr;
}

TEST(ServerAddressTest, ParsesUnixAndTcp) {
    auto unix = parseServerAddress("unix:/run/t.sock");
    ASSERT_TRUE(unix.isOk());
    EXPECT_EQ(unix->path, "/run/t.sock");
    auto tcp = parseServerAddress("tcp:[::1]:7000");
    ASSERT_TRUE(tcp.isOk());
    EXPECT_EQ(tcp->host, "::1");
    EXPECT_EQ(tcp->port, 7000);
    EXPECT_EQ(tcp->toString(), "tcp:[::1]:7000");
    EXPECT_EQ(parseServerAddress("tcp:host:0").status().code(), ErrorCode::kInvalidArgument);
    EXPECT_EQ(parseServerAddress("http://x").status().code(), ErrorCode::kInvalidArgument);
}

TEST(ConnectionTest, HelloCarriesTokenAndGetsWelcome) {
    wire::Hello seen;
    FakeServer server([&](FakeSession& s) {
        auto hello = s.readFrame();
        ASSERT_TRUE(hello.has_value());
        seen = *wire::decodeHello(hello->payload);
        wire::Welcome welcome;
        welcome.serverName = "fake";
        s.send(welcome, hello->header.requestId);
    });
    auto connection = mustConnect(server);
    ASSERT_NE(connection, nullptr);
    EXPECT_EQ(connection->welcome().serverName, "fake");
    EXPECT_EQ(seen.token, "secret");
    EXPECT_EQ(seen.clientName, "test");
    EXPECT_FALSE(seen.versions.empty());
}

TEST(ConnectionTest, RefusedHelloIsUnauthenticated) {
    FakeServer server([](FakeSession& s) {
        auto hello = s.readFrame();
        ASSERT_TRUE(hello.has_value());
        wire::Error error{ErrorCode::kUnauthenticated, "wrong token"};
        s.send(error, hello->header.requestId);
        s.close();
    });
    auto connection = Connection::connect(server.address(), {"bad", "test", 2000});
    ASSERT_FALSE(connection.isOk());
    EXPECT_EQ(connection.status().code(), ErrorCode::kUnauthenticated);
    EXPECT_NE(connection.status().message().find("wrong token"), std::string::npos);
}

TEST(ConnectionTest, NoServerIsIo) {
    auto connection = Connection::connect("unix:/tmp/tessera-no-such-socket", {});
    ASSERT_FALSE(connection.isOk());
    EXPECT_EQ(connection.status().code(), ErrorCode::kIo);
}

TEST(ConnectionTest, SilentServerTimesOutAsIo) {
    FakeServer server([](FakeSession&) {});
    auto connection = Connection::connect(server.address(), {"", "test", 200});
    ASSERT_FALSE(connection.isOk());
    EXPECT_EQ(connection.status().code(), ErrorCode::kIo);
}

/// A 40×24 output in 16-pixel tiles: 3 × 2 tiles, edge tiles clipped.
std::vector<render::PixelRect> gridRects() {
    std::vector<render::PixelRect> rects;
    for (int32_t y = 0; y < 24; y += 16)
        for (int32_t x = 0; x < 40; x += 16)
            rects.push_back({x, y, uint32_t(std::min(16, 40 - x)), uint32_t(std::min(16, 24 - y))});
    return rects;
}

TEST(ConnectionTest, TilesOutOfOrderAreAssembled) {
    wire::JobParams seenParams;
    FakeServer server([&](FakeSession& s) {
        s.welcome();
        const uint64_t id = readSubmit(s, &seenParams);
        const auto rects = gridRects();
        s.send(wire::Progress{0, uint32_t(rects.size())}, id);
        const uint32_t order[] = {4, 0, 5, 2, 1, 3};
        uint32_t done = 0;
        for (uint32_t index : order) {
            s.sendTile(id, index, rects[index]);
            s.send(wire::Progress{++done, uint32_t(rects.size())}, id);
        }
        s.send(wire::JobDone{ErrorCode::kOk, "", done}, id);
    });
    auto connection = mustConnect(server);
    ASSERT_NE(connection, nullptr);
    TileAssembler assembler(40, 24);
    uint32_t accepted = 0, lastDone = 0;
    JobHandlers handlers;
    handlers.onAccepted = [&](uint32_t total) { accepted = total; };
    handlers.onTile = [&](const wire::TileView& tile) {
        EXPECT_TRUE(assembler.paste(tile).isOk());
    };
    handlers.onProgress = [&](uint32_t done, uint32_t) {
        lastDone = done;
        return true;
    };
    wire::JobParams params;
    params.width = 40;
    params.height = 24;
    params.tileSize = 16;
    auto result = connection->submit(params, sampleList(), handlers);
    ASSERT_TRUE(result.isOk()) << result.status().toString();
    EXPECT_TRUE(result->status.isOk());
    EXPECT_EQ(result->tiles, 6u);
    EXPECT_EQ(accepted, 6u);
    EXPECT_EQ(lastDone, 6u);
    EXPECT_EQ(result->backendsUsed, (std::vector<std::string>{"cpu", "gpu"}));
    EXPECT_GT(result->firstTileMs, 0.0);
    EXPECT_GE(result->totalMs, result->firstTileMs);
    EXPECT_EQ(seenParams.width, 40u);
    EXPECT_EQ(seenParams.tileSize, 16u);
    EXPECT_EQ(assembler.pixelsCovered(), 960u);
    for (uint32_t y = 0; y < 24; ++y)
        for (uint32_t x = 0; x < 40; ++x) {
            const auto want = testing::patternPixel(x, y);
            ASSERT_EQ(0, std::memcmp(assembler.image().pixel(x, y), want.data(), 4))
                << x << "," << y;
        }
}

TEST(ConnectionTest, BusyCarriesRetryAfter) {
    FakeServer server([](FakeSession& s) {
        s.welcome();
        s.send(wire::Busy{250}, readSubmit(s));
    });
    auto connection = mustConnect(server);
    ASSERT_NE(connection, nullptr);
    auto result = connection->submit({}, sampleList());
    ASSERT_TRUE(result.isOk());
    EXPECT_EQ(result->status.code(), ErrorCode::kBusy);
    EXPECT_EQ(result->retryAfterMs, 250u);
    EXPECT_TRUE(result->retryable);
    EXPECT_FALSE(result->accepted);
}

TEST(ConnectionTest, ValidationErrorNamesCommand) {
    FakeServer server([](FakeSession& s) {
        s.welcome();
        s.send(
            wire::Error{ErrorCode::kInvalidArgument, "command 3 (fillPath): path out of range", 3},
            readSubmit(s));
    });
    auto connection = mustConnect(server);
    ASSERT_NE(connection, nullptr);
    auto result = connection->submit({}, sampleList());
    ASSERT_TRUE(result.isOk());
    EXPECT_EQ(result->status.code(), ErrorCode::kInvalidArgument);
    EXPECT_EQ(result->commandIndex, 3u);
    EXPECT_NE(result->status.message().find("command 3"), std::string::npos);
    // The connection stays usable after a content error.
    EXPECT_TRUE(connection->health().isOk());
}

TEST(ConnectionTest, ProgressReturningFalseCancels) {
    uint64_t cancelled = 0;
    FakeServer server([&](FakeSession& s) {
        s.welcome();
        const uint64_t id = readSubmit(s);
        s.send(wire::Progress{0, 4}, id);
        auto frame = s.readFrame();
        ASSERT_TRUE(frame.has_value());
        ASSERT_EQ(frame->header.messageType(), wire::MessageType::kCancel);
        cancelled = wire::decodeCancel(frame->payload)->jobId;
        s.send(wire::JobDone{ErrorCode::kCancelled, "cancelled", 0}, id);
    });
    auto connection = mustConnect(server);
    ASSERT_NE(connection, nullptr);
    JobHandlers handlers;
    handlers.onProgress = [](uint32_t, uint32_t) { return false; };
    auto id = connection->start({}, sampleList(), handlers);
    ASSERT_TRUE(id.isOk());
    auto result = connection->wait(*id);
    ASSERT_TRUE(result.isOk());
    EXPECT_EQ(result->status.code(), ErrorCode::kCancelled);
    EXPECT_EQ(cancelled, *id);
}

TEST(ConnectionTest, CancelFromAnotherThread) {
    FakeServer server([](FakeSession& s) {
        s.welcome();
        const uint64_t id = readSubmit(s);
        s.send(wire::Progress{0, 4}, id);
        auto frame = s.readFrame();
        if (frame && frame->header.messageType() == wire::MessageType::kCancel)
            s.send(wire::JobDone{ErrorCode::kCancelled, "cancelled", 0}, id);
    });
    auto connection = mustConnect(server);
    ASSERT_NE(connection, nullptr);
    std::promise<void> accepted;
    JobHandlers handlers;
    handlers.onAccepted = [&](uint32_t) { accepted.set_value(); };
    auto id = connection->start({}, sampleList(), handlers);
    ASSERT_TRUE(id.isOk());
    std::thread canceller([&] {
        accepted.get_future().wait();
        EXPECT_TRUE(connection->cancel(*id).isOk());
    });
    auto result = connection->wait(*id);
    canceller.join();
    ASSERT_TRUE(result.isOk());
    EXPECT_EQ(result->status.code(), ErrorCode::kCancelled);
}

TEST(ConnectionTest, ServerClosingMidJobIsIo) {
    FakeServer server([](FakeSession& s) {
        s.welcome();
        const uint64_t id = readSubmit(s);
        s.send(wire::Progress{0, 6}, id);
        s.sendTile(id, 0, {0, 0, 16, 16});
        s.close();
    });
    auto connection = mustConnect(server);
    ASSERT_NE(connection, nullptr);
    auto result = connection->submit({}, sampleList());
    ASSERT_FALSE(result.isOk());
    EXPECT_EQ(result.status().code(), ErrorCode::kIo);
    EXPECT_NE(result.status().message().find("closed"), std::string::npos);
    EXPECT_EQ(connection->submit({}, sampleList()).status().code(), ErrorCode::kIo);
}

TEST(ConnectionTest, DrainThenCloseIsUnavailable) {
    FakeServer server([](FakeSession& s) {
        s.welcome();
        const uint64_t id = readSubmit(s);
        s.send(wire::Progress{0, 6}, id);
        s.send(wire::Drain{1000, "shutting down"}, 0);
        s.close();
    });
    auto connection = mustConnect(server);
    ASSERT_NE(connection, nullptr);
    auto result = connection->submit({}, sampleList());
    ASSERT_FALSE(result.isOk());
    EXPECT_EQ(result.status().code(), ErrorCode::kUnavailable);
    EXPECT_TRUE(connection->isDraining());
    EXPECT_EQ(connection->start({}, sampleList()).status().code(), ErrorCode::kUnavailable);
}

TEST(ConnectionTest, PipelinedJobsAnsweredInAnyOrder) {
    FakeServer server([](FakeSession& s) {
        s.welcome();
        const uint64_t first = readSubmit(s);
        const uint64_t second = readSubmit(s);
        s.send(wire::Progress{0, 1}, second);
        s.send(wire::JobDone{ErrorCode::kOk, "", 0}, second);
        s.send(wire::Busy{5}, first);
    });
    auto connection = mustConnect(server);
    ASSERT_NE(connection, nullptr);
    auto first = connection->start({}, sampleList());
    auto second = connection->start({}, sampleList());
    ASSERT_TRUE(first.isOk() && second.isOk());
    EXPECT_NE(*first, *second);
    auto secondResult = connection->wait(*second);
    auto firstResult = connection->wait(*first);
    ASSERT_TRUE(firstResult.isOk() && secondResult.isOk());
    EXPECT_TRUE(secondResult->status.isOk());
    EXPECT_EQ(firstResult->status.code(), ErrorCode::kBusy);
}

TEST(ConnectionTest, PingAndUpload) {
    FakeServer server([](FakeSession& s) {
        s.welcome();
        auto ping = s.readFrame();
        ASSERT_TRUE(ping.has_value());
        s.send(wire::Pong{wire::decodePing(ping->payload)->nonce}, ping->header.requestId);
        auto upload = s.readFrame();
        ASSERT_TRUE(upload.has_value());
        auto resource = wire::decodeUploadResource(upload->payload);
        ASSERT_TRUE(resource.isOk());
        s.send(wire::UploadAck{wire::sha256(resource->bytes)}, upload->header.requestId);
    });
    auto connection = mustConnect(server);
    ASSERT_NE(connection, nullptr);
    auto rtt = connection->ping();
    ASSERT_TRUE(rtt.isOk()) << rtt.status().toString();
    EXPECT_GE(*rtt, 0.0);
    const std::vector<uint8_t> bytes = {1, 2, 3, 4};
    auto hash = connection->upload(wire::ResourceKind::kImage, bytes);
    ASSERT_TRUE(hash.isOk()) << hash.status().toString();
    EXPECT_EQ(*hash, wire::sha256(bytes));
}

TEST(TileAssemblerTest, RefusesTilesOutsideOrTwice) {
    TileAssembler assembler(8, 8);
    std::vector<uint8_t> pixels(4 * 4 * 4, 9);
    wire::TileView tile{
        {1, 0, {4, 4, 4, 4}, render::PixelFormat::kRgba8Premultiplied, 4, "cpu", 16}, pixels};
    EXPECT_TRUE(assembler.paste(tile).isOk());
    EXPECT_EQ(assembler.paste(tile).code(), ErrorCode::kInvalidArgument);
    tile.header.tileIndex = 1;
    tile.header.rect = {6, 6, 4, 4};
    EXPECT_EQ(assembler.paste(tile).code(), ErrorCode::kInvalidArgument);
    EXPECT_EQ(assembler.image().pixel(4, 4)[0], 9);
    EXPECT_EQ(assembler.image().pixel(3, 3)[0], 0);
}

} // namespace
} // namespace tessera::client
