#include "tessera/wire/frame.h"
#include "wire_test_util.h"

#include <random>

namespace tessera::wire {
namespace {

using testing::expectError;
using testing::patternBytes;

std::vector<uint8_t> frameBytes(MessageType type, uint64_t requestId, size_t payloadBytes,
                                const FrameLimits& limits = {}) {
    return testing::mustOk(encodeFrame(type, requestId, patternBytes(payloadBytes), limits));
}

/// Feeds `stream` in the given chunk sizes (cycled) and collects every frame.
std::vector<Frame> readAll(FrameReader& reader, const std::vector<uint8_t>& stream,
                           const std::vector<size_t>& chunks) {
    std::vector<Frame> frames;
    size_t at = 0;
    for (size_t k = 0; at < stream.size(); ++k) {
        const size_t n = std::min(chunks[k % chunks.size()], stream.size() - at);
        reader.append(std::span<const uint8_t>(stream).subspan(at, n));
        at += n;
        for (;;) {
            auto next = reader.next();
            EXPECT_TRUE(next.isOk()) << next.status().toString();
            if (!next.isOk() || !next->has_value()) break;
            frames.push_back(std::move(**next));
        }
    }
    return frames;
}

TEST(FrameHeader, EncodesLittleEndianInTheDocumentedLayout) {
    FrameHeader h;
    h.version = 0x0102;
    h.type = 0x0304;
    h.flags = 0x05060708;
    h.payloadBytes = 0x090A0B0C;
    h.requestId = 0x1112131415161718ull;
    const std::array<uint8_t, 24> expected = {'T',  'S',  'R',  'A',  0x02, 0x01, 0x04, 0x03,
                                              0x08, 0x07, 0x06, 0x05, 0x0C, 0x0B, 0x0A, 0x09,
                                              0x18, 0x17, 0x16, 0x15, 0x14, 0x13, 0x12, 0x11};
    EXPECT_EQ(encodeFrameHeader(h), expected);
    EXPECT_EQ(decodeFrameHeader(expected), h);
}

TEST(FrameHeader, ChecksEveryField) {
    FrameHeader good;
    good.type = static_cast<uint16_t>(MessageType::kPing);
    EXPECT_TRUE(checkFrameHeader(good, {}).isOk());
    FrameHeader h = good;
    h.magic = 0x41525355;
    expectError(checkFrameHeader(h, {}), ErrorCode::kProtocol, "bad frame magic 0x41525355");
    h = good;
    h.version = kMaxProtocolVersion + 1;
    expectError(checkFrameHeader(h, {}), ErrorCode::kProtocol,
                "unsupported protocol version " + std::to_string(kMaxProtocolVersion + 1));
    h.version = 0;
    expectError(checkFrameHeader(h, {}), ErrorCode::kProtocol, "unsupported protocol version 0");
    h = good;
    h.type = 0;
    expectError(checkFrameHeader(h, {}), ErrorCode::kProtocol, "unknown message type 0");
    h.type = kLastMessageType + 1;
    expectError(checkFrameHeader(h, {}), ErrorCode::kProtocol, "unknown message type 15");
    h = good;
    h.flags = 1;
    expectError(checkFrameHeader(h, {}), ErrorCode::kProtocol, "unknown frame flags");
}

TEST(FrameHeader, PayloadLimitIsInclusive) {
    FrameHeader h;
    h.type = static_cast<uint16_t>(MessageType::kUploadResource);
    h.payloadBytes = 1000;
    EXPECT_TRUE(checkFrameHeader(h, {1000}).isOk());
    expectError(checkFrameHeader(h, {999}), ErrorCode::kProtocol,
                "payload of 1000 bytes is over maxFrameBytes (999)");
}

TEST(FrameHeader, HandshakeTypesAlwaysAcceptVersionOne) {
    FrameHeader h;
    h.version = kHandshakeVersion;
    for (MessageType t : {MessageType::kHello, MessageType::kWelcome, MessageType::kError}) {
        h.type = static_cast<uint16_t>(t);
        EXPECT_TRUE(checkFrameHeader(h, {}, kHandshakeVersion).isOk()) << messageTypeName(t);
    }
}

TEST(FrameHeader, EveryTypeHasAName) {
    for (uint16_t t = kFirstMessageType; t <= kLastMessageType; ++t)
        EXPECT_STRNE(messageTypeName(static_cast<MessageType>(t)), "Unknown") << t;
    EXPECT_STREQ(messageTypeName(static_cast<MessageType>(99)), "Unknown");
}

TEST(EncodeFrame, RejectsPayloadOverTheLimit) {
    expectError(encodeFrame(MessageType::kPing, 1, patternBytes(11), {10}),
                ErrorCode::kLimitExceeded, "over maxFrameBytes (10)");
    EXPECT_EQ(testing::mustOk(encodeFrame(MessageType::kPing, 1, patternBytes(10), {10})).size(),
              kFrameHeaderBytes + 10);
}

TEST(FrameReader, ReadsFramesDeliveredByteByByte) {
    std::vector<uint8_t> stream;
    for (size_t i = 0; i < 3; ++i) {
        const auto f = frameBytes(MessageType::kPing, 100 + i, 7 * i);
        stream.insert(stream.end(), f.begin(), f.end());
    }
    FrameReader reader;
    const std::vector<Frame> frames = readAll(reader, stream, {1});
    ASSERT_EQ(frames.size(), 3u);
    for (size_t i = 0; i < 3; ++i) {
        EXPECT_EQ(frames[i].header.requestId, 100 + i);
        EXPECT_EQ(frames[i].header.messageType(), MessageType::kPing);
        EXPECT_EQ(frames[i].payload, patternBytes(7 * i));
    }
    EXPECT_EQ(reader.bufferedBytes(), 0u);
}

TEST(FrameReader, ReadsManyFramesFromOneAppendAndRandomSplits) {
    std::mt19937 rng(7);
    std::vector<uint8_t> stream;
    std::vector<size_t> sizes;
    for (int i = 0; i < 50; ++i) {
        sizes.push_back(std::uniform_int_distribution<size_t>(0, 3000)(rng));
        const auto f = frameBytes(MessageType::kUploadResource, i, sizes.back());
        stream.insert(stream.end(), f.begin(), f.end());
    }
    for (const std::vector<size_t>& chunks : std::vector<std::vector<size_t>>{
             {stream.size()}, {23, 1, 4096, 5}, {24}, {25, 7}, {1 << 20}}) {
        FrameReader reader;
        const std::vector<Frame> frames = readAll(reader, stream, chunks);
        ASSERT_EQ(frames.size(), sizes.size());
        for (size_t i = 0; i < sizes.size(); ++i) {
            EXPECT_EQ(frames[i].header.requestId, i);
            EXPECT_EQ(frames[i].payload, patternBytes(sizes[i]));
            EXPECT_EQ(reinterpret_cast<uintptr_t>(frames[i].payload.data()) % 8, 0u);
        }
    }
}

TEST(FrameReader, HandsOverLargeFramesAndKeepsReading) {
    std::vector<uint8_t> stream = frameBytes(MessageType::kUploadResource, 1, 3 << 20);
    const auto small = frameBytes(MessageType::kPing, 2, 8);
    FrameReader reader;
    std::vector<Frame> frames = readAll(reader, stream, {65536});
    stream = small;
    std::vector<Frame> more = readAll(reader, stream, {5});
    ASSERT_EQ(frames.size(), 1u);
    ASSERT_EQ(more.size(), 1u);
    EXPECT_EQ(frames[0].payload, patternBytes(3 << 20));
    EXPECT_EQ(reinterpret_cast<uintptr_t>(frames[0].payload.data()) % 8, 0u);
    EXPECT_EQ(more[0].header.requestId, 2u);
    EXPECT_EQ(more[0].payload, patternBytes(8));
    EXPECT_EQ(reader.bufferedBytes(), 0u);
}

TEST(FrameReader, WaitsForATruncatedPayload) {
    const auto f = frameBytes(MessageType::kPing, 5, 100);
    FrameReader reader;
    reader.append(std::span<const uint8_t>(f).first(kFrameHeaderBytes + 99));
    auto next = reader.next();
    ASSERT_TRUE(next.isOk()) << next.status().toString();
    EXPECT_FALSE(next->has_value());
    EXPECT_EQ(reader.bufferedBytes(), kFrameHeaderBytes + 99);
    reader.append(std::span<const uint8_t>(f).last(1));
    next = reader.next();
    ASSERT_TRUE(next.isOk() && next->has_value());
    EXPECT_EQ((*next)->payload.size(), 100u);
}

TEST(FrameReader, FailsOnABadHeaderBeforeItsPayloadArrives) {
    struct Case {
        const char* name;
        size_t offset; ///< byte of the header to change
        uint8_t value;
        const char* fragment;
    };
    const Case cases[] = {
        {"magic", 0, 'X', "bad frame magic"},
        {"version", 4, 9, "unsupported protocol version 9"},
        {"type", 6, 0, "unknown message type 0"},
        {"flags", 11, 0x80, "unknown frame flags"},
        {"length", 15, 0x7F, "over maxFrameBytes"},
    };
    for (const Case& c : cases) {
        auto f = frameBytes(MessageType::kPing, 1, 8);
        f[c.offset] = c.value;
        FrameReader reader;
        reader.append(std::span<const uint8_t>(f).first(kFrameHeaderBytes)); // header only
        auto next = reader.next();
        expectError(next, ErrorCode::kProtocol, c.fragment);
        // The failure is sticky: more bytes do not revive the stream.
        reader.append(std::span<const uint8_t>(f).subspan(kFrameHeaderBytes));
        expectError(reader.next(), ErrorCode::kProtocol, c.fragment);
        EXPECT_EQ(reader.bufferedBytes(), kFrameHeaderBytes) << c.name;
    }
}

TEST(FrameReader, OversizedLengthFailsAtLimitPlusOne) {
    const FrameLimits limits{64};
    FrameHeader h;
    h.type = static_cast<uint16_t>(MessageType::kUploadResource);
    h.payloadBytes = 65;
    FrameReader reader(limits);
    reader.append(encodeFrameHeader(h));
    expectError(reader.next(), ErrorCode::kProtocol,
                "payload of 65 bytes is over maxFrameBytes (64)");
    FrameReader atLimit(limits);
    const auto f = frameBytes(MessageType::kUploadResource, 2, 64, limits);
    atLimit.append(f);
    auto next = atLimit.next();
    ASSERT_TRUE(next.isOk() && next->has_value());
}

TEST(FrameReader, RequiredVersionIsEnforcedExceptForTheHandshake) {
    FrameHeader h;
    h.version = kHandshakeVersion;
    h.type = static_cast<uint16_t>(MessageType::kHello);
    FrameReader reader;
    reader.requireVersion(kMaxProtocolVersion);
    reader.append(encodeFrameHeader(h));
    auto next = reader.next();
    ASSERT_TRUE(next.isOk()) << next.status().toString();
    EXPECT_TRUE(next->has_value());
}

} // namespace
} // namespace tessera::wire
