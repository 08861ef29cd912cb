#include "tessera/wire/messages.h"
#include "wire_test_util.h"

namespace tessera::wire {
namespace {

using testing::expectError;
using testing::mustOk;

/// encode → frame → FrameReader → decode, checking the frame header on the way.
template <typename M, typename Decode> M throughFrame(const M& message, Decode decode) {
    const std::vector<uint8_t> frame = mustOk(encodeMessageFrame(message, 77));
    FrameReader reader;
    reader.append(frame);
    auto next = reader.next();
    EXPECT_TRUE(next.isOk() && next->has_value());
    const Frame& f = **next;
    EXPECT_EQ(f.header.messageType(), M::kType);
    EXPECT_EQ(f.header.requestId, 77u);
    return mustOk(decode(f.payload));
}

template <typename M, typename Decode> void expectRoundTrip(const M& message, Decode decode) {
    EXPECT_TRUE(throughFrame(message, decode) == message) << messageTypeName(M::kType);
}

TEST(Messages, HelloRoundTrips) {
    expectRoundTrip(Hello{{1, 7, 3}, std::string("s3cret\0x", 8), "tessera-load/0.1"}, decodeHello);
    expectRoundTrip(Hello{}, decodeHello);
}

TEST(Messages, WelcomeRoundTrips) {
    Welcome w;
    w.version = 1;
    w.serverName = "tesserad@gpu-3";
    w.maxFrameBytes = 12345;
    w.displayListLimits.maxCommands = 17;
    w.displayListLimits.maxImageBytes = 1ull << 40;
    w.displayListLimits.maxOutputPixels = 99;
    w.jobLimits.maxSpots = 5;
    w.jobLimits.maxOutputPixels = 1ull << 35;
    w.jobLimits.minTileSize = 32;
    const Welcome out = throughFrame(w, decodeWelcome);
    EXPECT_EQ(out.version, w.version);
    EXPECT_EQ(out.serverName, w.serverName);
    EXPECT_EQ(out.maxFrameBytes, w.maxFrameBytes);
    const dl::Limits &a = out.displayListLimits, &b = w.displayListLimits;
    EXPECT_EQ(std::tie(a.maxCommands, a.maxVerbs, a.maxPoints, a.maxNestingDepth, a.maxSubListDepth,
                       a.maxDashes, a.maxImageDimension, a.maxImagePixels, a.maxImageBytes,
                       a.maxColorants, a.maxFunctionSamples, a.maxMeshVertices, a.maxResources,
                       a.maxOutputPixels),
              std::tie(b.maxCommands, b.maxVerbs, b.maxPoints, b.maxNestingDepth, b.maxSubListDepth,
                       b.maxDashes, b.maxImageDimension, b.maxImagePixels, b.maxImageBytes,
                       b.maxColorants, b.maxFunctionSamples, b.maxMeshVertices, b.maxResources,
                       b.maxOutputPixels));
    const JobLimits &c = out.jobLimits, &d = w.jobLimits;
    EXPECT_EQ(std::tie(c.maxOutputDimension, c.maxOutputPixels, c.minTileSize, c.maxTileSize,
                       c.maxSpots, c.maxIdempotencyKeyBytes, c.maxDeadlineMs),
              std::tie(d.maxOutputDimension, d.maxOutputPixels, d.minTileSize, d.maxTileSize,
                       d.maxSpots, d.maxIdempotencyKeyBytes, d.maxDeadlineMs));
}

TEST(Messages, ControlMessagesRoundTrip) {
    expectRoundTrip(Progress{3, 10}, decodeProgress);
    expectRoundTrip(JobDone{ErrorCode::kOk, "", 12}, decodeJobDone);
    expectRoundTrip(JobDone{ErrorCode::kCancelled, "deadline exceeded", 3}, decodeJobDone);
    expectRoundTrip(Error{ErrorCode::kInvalidArgument, "command 4 (fillPath): bad", 4, false, 0},
                    decodeError);
    expectRoundTrip(Error{ErrorCode::kBusy, "queue full", dl::kNone, true, 250}, decodeError);
    expectRoundTrip(Busy{1500}, decodeBusy);
    expectRoundTrip(Cancel{0xFFFFFFFFFFFFull}, decodeCancel);
    expectRoundTrip(UploadResource{ResourceKind::kIccProfile, testing::patternBytes(1000)},
                    decodeUploadResource);
    expectRoundTrip(UploadResource{ResourceKind::kImage, {}}, decodeUploadResource);
    expectRoundTrip(UploadAck{sha256(testing::patternBytes(9))}, decodeUploadAck);
    expectRoundTrip(Ping{0x0123456789ABCDEFull}, decodePing);
    expectRoundTrip(Pong{42}, decodePong);
    expectRoundTrip(Drain{30000, "rolling restart"}, decodeDrain);
}

TEST(Messages, HandshakeFramesGoOutAsTheHandshakeVersion) {
    const auto frame = mustOk(encodeMessageFrame(Hello{{1}, "", "c"}, 1));
    EXPECT_EQ(decodeFrameHeader(frame).version, kHandshakeVersion);
}

TEST(Messages, TextLimitsAtLimitAndLimitPlusOne) {
    EXPECT_TRUE(decodeHello(encode(Hello{{1}, std::string(kMaxTokenBytes, 't'), ""})).isOk());
    expectError(decodeHello(encode(Hello{{1}, std::string(kMaxTokenBytes + 1, 't'), ""})),
                ErrorCode::kLimitExceeded, "kMaxTokenBytes (4096) exceeded: 4097 bytes of token");
    EXPECT_TRUE(decodeHello(encode(Hello{{1}, "", std::string(kMaxNameBytes, 'n')})).isOk());
    expectError(decodeHello(encode(Hello{{1}, "", std::string(kMaxNameBytes + 1, 'n')})),
                ErrorCode::kLimitExceeded, "kMaxNameBytes (256) exceeded");
    EXPECT_TRUE(
        decodeHello(encode(Hello{std::vector<uint16_t>(kMaxOfferedVersions, 1), "", ""})).isOk());
    expectError(
        decodeHello(encode(Hello{std::vector<uint16_t>(kMaxOfferedVersions + 1, 1), "", ""})),
        ErrorCode::kLimitExceeded, "kMaxOfferedVersions (64) exceeded: 65 versions");
    Error e{ErrorCode::kInternal, std::string(kMaxMessageBytes, 'm'), dl::kNone, false, 0};
    EXPECT_TRUE(decodeError(encode(e)).isOk());
    e.message += 'm';
    expectError(decodeError(encode(e)), ErrorCode::kLimitExceeded, "kMaxMessageBytes (65536)");
    expectError(decodeDrain(encode(Drain{0, std::string(kMaxMessageBytes + 1, 'd')})),
                ErrorCode::kLimitExceeded, "kMaxMessageBytes");
    expectError(decodeWelcome(encode(Welcome{1, std::string(kMaxNameBytes + 1, 's'), 1, {}, {}})),
                ErrorCode::kLimitExceeded, "kMaxNameBytes");
    expectError(
        decodeJobDone(encode(JobDone{ErrorCode::kOk, std::string(kMaxMessageBytes + 1, 'j'), 0})),
        ErrorCode::kLimitExceeded, "kMaxMessageBytes");
}

TEST(Messages, InconsistentContentIsRefused) {
    expectError(decodeError(encode(Error{ErrorCode::kOk, "", dl::kNone, false, 0})),
                ErrorCode::kProtocol, "an error with code Ok");
    expectError(decodeProgress(encode(Progress{5, 4})), ErrorCode::kProtocol,
                "done (5) is over total (4)");
}

TEST(Messages, EmptyAndForeignPayloadsAreErrorsNotCrashes) {
    const std::vector<uint8_t> empty;
    expectError(decodeHello(empty), ErrorCode::kProtocol,
                "Hello payload failed FlatBuffers verification");
    expectError(decodePing(empty), ErrorCode::kProtocol, "Ping payload");
    // Another type's payload either fails verification or reads as some value: never a crash.
    const auto upload =
        mustOk(encode(UploadResource{ResourceKind::kImage, testing::patternBytes(64)}));
    (void)decodeHello(upload);
    (void)decodeWelcome(upload);
    (void)decodeError(upload);
    (void)decodeDrain(upload);
    (void)decodeUploadAck(upload);
}

TEST(Messages, UnknownResourceKindIsRefused) {
    auto payload = mustOk(encode(UploadResource{ResourceKind::kIccProfile, {1, 2, 3}}));
    // Find the kind byte (1) in the table and make it 7: still a valid buffer, bad content.
    bool changed = false;
    for (size_t i = 4; i < payload.size() && !changed; ++i) {
        auto copy = payload;
        copy[i] = 7;
        auto decoded = decodeUploadResource(copy);
        if (!decoded.isOk() &&
            decoded.status().message().find("unknown resource kind 7") != std::string::npos)
            changed = true;
    }
    EXPECT_TRUE(changed);
}

TEST(Negotiation, PicksTheHighestCommonVersion) {
    const std::vector<uint16_t> server = {1, 2, 3};
    EXPECT_EQ(mustOk(negotiateVersion(std::vector<uint16_t>{5, 2, 1}, server)), 2);
    EXPECT_EQ(mustOk(negotiateVersion(supportedVersions(), supportedVersions())),
              kMaxProtocolVersion);
    expectError(negotiateVersion(std::vector<uint16_t>{4, 9}, server), ErrorCode::kProtocol,
                "no common protocol version (client offers [4, 9]");
    expectError(negotiateVersion({}, server), ErrorCode::kProtocol, "no common protocol version");
}

TEST(ErrorHelpers, CommandIndexComesFromTheValidatorMessage) {
    EXPECT_EQ(commandIndexOf(Status(ErrorCode::kInvalidArgument, "command 12 (fillPath): x")), 12u);
    EXPECT_EQ(commandIndexOf(Status(
                  ErrorCode::kUnbalanced,
                  "main list: 1 clips/groups left open; command 3 (pushClipPath): never closed")),
              3u);
    EXPECT_EQ(
        commandIndexOf(Status(ErrorCode::kInvalidArgument, "path 2: first verb must be moveTo")),
        dl::kNone);
    EXPECT_EQ(commandIndexOf(Status(ErrorCode::kInvalidArgument, "command 99999999999 (x)")),
              dl::kNone);
    EXPECT_EQ(commandIndexOf(Status(ErrorCode::kInvalidArgument, "command ")), dl::kNone);
    const Error e = errorFromStatus(Status(ErrorCode::kBusy, "full"), true, 100);
    EXPECT_EQ(e, (Error{ErrorCode::kBusy, "full", dl::kNone, true, 100}));
    EXPECT_EQ(statusFromError(e).code(), ErrorCode::kBusy);
    EXPECT_EQ(statusFromError(e).message(), "full");
}

} // namespace
} // namespace tessera::wire
