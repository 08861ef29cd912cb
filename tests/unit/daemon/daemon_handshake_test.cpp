// The session handshake and protocol errors (PROTOCOL.md §1, and the malformed-frame rule):
// each bad client gets an Error (or a close) and the daemon keeps serving the next one.

#include "daemon_test_client.h"

namespace tessera::server::test {
namespace {

using wire::MessageType;

/// The Error in `frame`, checked to be one.
wire::Error errorOf(const std::optional<wire::Frame>& frame) {
    EXPECT_TRUE(frame.has_value());
    if (!frame) return {};
    EXPECT_EQ(frame->header.messageType(), MessageType::kError);
    Result<wire::Error> error = wire::decodeError(frame->payload);
    EXPECT_TRUE(error.isOk());
    return error.isOk() ? *error : wire::Error{};
}

TEST_F(DaemonTest, HelloOverUnixAndTcpGetsWelcome) {
    startDaemon();
    for (const bool tcp : {false, true}) {
        std::unique_ptr<TestClient> client = tcp ? connectTcp() : connect();
        ASSERT_NE(client, nullptr);
        std::optional<wire::Welcome> welcome = client->hello();
        ASSERT_TRUE(welcome.has_value());
        EXPECT_EQ(welcome->version, wire::kMaxProtocolVersion);
        EXPECT_EQ(welcome->serverName, "tesserad");
        EXPECT_EQ(welcome->maxFrameBytes, mConfig.maxFrameBytes);
    }
    EXPECT_NE(mDaemon->endpoints().at(1).address.port, 0);
}

TEST_F(DaemonTest, PingIsAnsweredWithTheSameNonce) {
    startDaemon();
    auto client = welcomed();
    ASSERT_TRUE(client->send(wire::Ping{0xfeedu}, 42));
    std::optional<wire::Frame> frame = client->receive();
    ASSERT_TRUE(frame.has_value());
    ASSERT_EQ(frame->header.messageType(), MessageType::kPong);
    EXPECT_EQ(frame->header.requestId, 42u);
    EXPECT_EQ(wire::decodePong(frame->payload)->nonce, 0xfeedu);
}

TEST_F(DaemonTest, WrongOrMissingTokenIsUnauthenticatedThenClosed) {
    mConfig.token = "0123456789abcdef-secret";
    startDaemon();
    for (const std::string token : {"", "0123456789abcdef-secreT", "short"}) {
        auto client = connect();
        ASSERT_TRUE(client->send(wire::Hello{wire::supportedVersions(), token, "t"}, 5));
        const wire::Error error = errorOf(client->receive());
        EXPECT_EQ(error.code, ErrorCode::kUnauthenticated) << token;
        EXPECT_TRUE(client->waitForClose());
    }
    auto good = connect();
    EXPECT_TRUE(good->hello(mConfig.token).has_value());
    EXPECT_GE(mDaemon->stats().handshakeFailures, 3u);
    expectStillServing();
}

TEST_F(DaemonTest, NoHelloIsClosedAfterTheTimeout) {
    startDaemon();
    auto client = connect();
    EXPECT_TRUE(client->waitForClose(std::chrono::seconds(5)));
    expectStillServing();
}

TEST_F(DaemonTest, AnotherFrameBeforeHelloIsAProtocolError) {
    startDaemon();
    auto client = connect();
    ASSERT_TRUE(client->send(wire::Ping{1}, 7));
    const wire::Error error = errorOf(client->receive());
    EXPECT_EQ(error.code, ErrorCode::kProtocol);
    EXPECT_TRUE(client->waitForClose());
    expectStillServing();
}

TEST_F(DaemonTest, NoCommonVersionIsAProtocolError) {
    startDaemon();
    auto client = connect();
    ASSERT_TRUE(client->send(wire::Hello{{999}, "", "future"}, 3));
    EXPECT_EQ(errorOf(client->receive()).code, ErrorCode::kProtocol);
    EXPECT_TRUE(client->waitForClose());
    expectStillServing();
}

TEST_F(DaemonTest, GarbageFirstBytesAreAProtocolErrorThenClosed) {
    startDaemon();
    auto client = connect();
    const std::string garbage = "GET / HTTP/1.1\r\nHost: tesserad\r\n\r\n";
    ASSERT_TRUE(
        client->sendRaw({reinterpret_cast<const uint8_t*>(garbage.data()), garbage.size()}));
    std::optional<wire::Frame> frame = client->receive();
    EXPECT_EQ(errorOf(frame).code, ErrorCode::kProtocol);
    EXPECT_EQ(frame->header.requestId, 0u);
    EXPECT_TRUE(client->waitForClose());
    expectStillServing();
}

TEST_F(DaemonTest, WrongMagicAndOversizedLengthAreProtocolErrors) {
    mConfig.maxFrameBytes = 1u << 20;
    startDaemon();
    wire::FrameHeader badMagic;
    badMagic.magic = 0x12345678u;
    badMagic.type = uint16_t(MessageType::kHello);
    wire::FrameHeader oversized;
    oversized.type = uint16_t(MessageType::kHello);
    oversized.payloadBytes = mConfig.maxFrameBytes + 1;
    for (const wire::FrameHeader& header : {badMagic, oversized}) {
        auto client = connect();
        ASSERT_TRUE(client->sendRaw(wire::encodeFrameHeader(header)));
        EXPECT_EQ(errorOf(client->receive()).code, ErrorCode::kProtocol);
        EXPECT_TRUE(client->waitForClose());
    }
    EXPECT_GE(mDaemon->stats().protocolErrors, 2u);
    expectStillServing();
}

TEST_F(DaemonTest, UnauthenticatedClientCannotSendALargeFrame) {
    // Before the hello, frames are capped at 16 KiB whatever maxFrameBytes allows, so a client
    // without a token cannot make the daemon buffer megabytes.
    startDaemon();
    wire::FrameHeader big;
    big.type = uint16_t(MessageType::kHello);
    big.payloadBytes = (16u << 10) + 1;
    auto client = connect();
    ASSERT_TRUE(client->sendRaw(wire::encodeFrameHeader(big)));
    const wire::Error refused = errorOf(client->receive());
    EXPECT_EQ(refused.code, ErrorCode::kProtocol);
    EXPECT_NE(refused.message.find("payload of"), std::string::npos) << refused.message;
    EXPECT_TRUE(client->waitForClose());
    // After the hello the configured maximum applies: a 1 MiB frame is read whole (and then
    // refused as a malformed Ping, not for its size).
    auto welcomed = this->welcomed();
    ASSERT_TRUE(welcomed->sendRaw(
        *wire::encodeFrame(MessageType::kPing, 5, std::vector<uint8_t>(1u << 20, 0))));
    const wire::Error malformed = errorOf(welcomed->receive());
    EXPECT_EQ(malformed.code, ErrorCode::kProtocol);
    EXPECT_EQ(malformed.message.find("payload of"), std::string::npos) << malformed.message;
}

TEST_F(DaemonTest, MalformedPayloadAfterHelloIsAProtocolError) {
    startDaemon();
    auto client = welcomed();
    const std::vector<uint8_t> junk(40, 0xab);
    Result<std::vector<uint8_t>> frame = wire::encodeFrame(MessageType::kSubmitJob, 11, junk);
    ASSERT_TRUE(client->sendRaw(*frame));
    std::optional<wire::Frame> reply = client->receive();
    EXPECT_EQ(errorOf(reply).code, ErrorCode::kProtocol);
    EXPECT_EQ(reply->header.requestId, 11u);
    EXPECT_TRUE(client->waitForClose());
    expectStillServing();
}

TEST_F(DaemonTest, ConnectionsOverTheLimitAreClosedAtOnce) {
    mConfig.maxConnections = 1;
    startDaemon();
    auto first = welcomed();
    auto second = connect();
    ASSERT_NE(second, nullptr);
    EXPECT_TRUE(second->waitForClose());
    first.reset();
    // The first one's close is asynchronous; the slot frees shortly after.
    for (int i = 0; i < 200 && mDaemon->stats().connectionsOpen != 0; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    expectStillServing();
}

} // namespace
} // namespace tessera::server::test
