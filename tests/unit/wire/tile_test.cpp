#include "tessera/wire/tile.h"
#include "wire_test_util.h"

namespace tessera::wire {
namespace {

using testing::expectError;
using testing::mustOk;

TileHeader rgbaHeader() {
    TileHeader h;
    h.jobId = 9;
    h.tileIndex = 3;
    h.rect = {256, -16, 5, 3};
    h.channels = 4;
    h.backend = "cpu";
    h.strideBytes = 24; // 4 bytes of padding per row
    return h;
}

void expectSameHeader(const TileHeader& a, const TileHeader& b) {
    EXPECT_EQ(a.jobId, b.jobId);
    EXPECT_EQ(a.tileIndex, b.tileIndex);
    EXPECT_EQ(std::tie(a.rect.x, a.rect.y, a.rect.width, a.rect.height),
              std::tie(b.rect.x, b.rect.y, b.rect.width, b.rect.height));
    EXPECT_EQ(a.format, b.format);
    EXPECT_EQ(a.channels, b.channels);
    EXPECT_EQ(a.backend, b.backend);
    EXPECT_EQ(a.strideBytes, b.strideBytes);
}

TEST(Tile, RoundTripsWithPixelsViewedInPlace) {
    const TileHeader h = rgbaHeader();
    const auto pixels = testing::patternBytes(h.pixelBytes());
    const auto payload = mustOk(encodeTilePayload(h, pixels));
    const TileView view = mustOk(decodeTile(payload));
    expectSameHeader(view.header, h);
    ASSERT_EQ(view.pixels.size(), pixels.size());
    EXPECT_TRUE(std::equal(view.pixels.begin(), view.pixels.end(), pixels.begin()));
    EXPECT_EQ(view.pixels.data(), payload.data() + (payload.size() - pixels.size()));
}

TEST(Tile, PrefixThenPixelsIsOneFrame) {
    TileHeader h = rgbaHeader();
    h.format = render::PixelFormat::kNChannel8;
    h.channels = 7;
    h.strideBytes = 35;
    h.backend = "gpu";
    const auto pixels = testing::patternBytes(h.pixelBytes(), 9);
    std::vector<uint8_t> stream = mustOk(encodeTileFramePrefix(h, 9));
    stream.insert(stream.end(), pixels.begin(), pixels.end());
    FrameReader reader;
    reader.append(stream);
    auto next = reader.next();
    ASSERT_TRUE(next.isOk() && next->has_value()) << next.status().toString();
    EXPECT_EQ((*next)->header.messageType(), MessageType::kTile);
    EXPECT_EQ((*next)->header.requestId, 9u);
    EXPECT_EQ((*next)->payload, mustOk(encodeTilePayload(h, pixels)));
    const TileView view = mustOk(decodeTile((*next)->payload));
    expectSameHeader(view.header, h);
    EXPECT_TRUE(std::equal(view.pixels.begin(), view.pixels.end(), pixels.begin()));
}

TEST(Tile, HeaderConsistencyIsChecked) {
    TileHeader h = rgbaHeader();
    h.channels = 5;
    expectError(checkTileHeader(h), ErrorCode::kInvalidArgument, "an RGBA8 tile has 4 channels");
    h = rgbaHeader();
    h.format = render::PixelFormat::kNChannel8;
    h.channels = kMaxTileChannels + 1;
    h.strideBytes = 1000;
    expectError(checkTileHeader(h), ErrorCode::kInvalidArgument, "an NChannel tile has 5..32");
    h = rgbaHeader();
    h.strideBytes = 19;
    expectError(checkTileHeader(h), ErrorCode::kInvalidArgument,
                "stride of 19 bytes is under the 20");
    h = rgbaHeader();
    h.rect.height = 0;
    expectError(checkTileHeader(h), ErrorCode::kInvalidArgument, "tile rectangle is empty");
    h = rgbaHeader();
    h.backend = std::string(kMaxNameBytes + 1, 'b');
    expectError(checkTileHeader(h), ErrorCode::kLimitExceeded, "kMaxNameBytes");
    h = rgbaHeader();
    h.format = static_cast<render::PixelFormat>(9);
    expectError(checkTileHeader(h), ErrorCode::kInvalidArgument, "unknown pixel format 9");
}

TEST(Tile, PixelCountMustMatchTheHeader) {
    const TileHeader h = rgbaHeader();
    expectError(encodeTilePayload(h, testing::patternBytes(h.pixelBytes() - 1)),
                ErrorCode::kInvalidArgument, "tile has 71 pixel bytes, its header says 72");
    auto payload = mustOk(encodeTilePayload(h, testing::patternBytes(h.pixelBytes())));
    payload.pop_back();
    expectError(decodeTile(payload), ErrorCode::kProtocol, "tile carries 71 pixel bytes");
    payload.push_back(0);
    payload.push_back(0);
    expectError(decodeTile(payload), ErrorCode::kProtocol, "tile carries 73 pixel bytes");
}

TEST(Tile, BrokenPrefixesAreProtocolErrors) {
    expectError(decodeTile(std::vector<uint8_t>{1, 0}), ErrorCode::kProtocol,
                "shorter than its length prefix");
    expectError(decodeTile(std::vector<uint8_t>{0xFF, 0xFF, 0, 0, 1, 2}), ErrorCode::kProtocol,
                "runs past the payload");
    const TileHeader h = rgbaHeader();
    auto payload = mustOk(encodeTilePayload(h, testing::patternBytes(h.pixelBytes())));
    payload[0] -= 4; // the prefix no longer covers the whole header buffer
    expectError(decodeTile(payload), ErrorCode::kProtocol, "");
}

TEST(Tile, FramePrefixRespectsTheFrameLimit) {
    const TileHeader h = rgbaHeader();
    const size_t headerBytes = mustOk(encodeTileHeader(h)).size();
    EXPECT_TRUE(encodeTileFramePrefix(h, 1, {uint32_t(headerBytes + h.pixelBytes())}).isOk());
    expectError(encodeTileFramePrefix(h, 1, {uint32_t(headerBytes + h.pixelBytes() - 1)}),
                ErrorCode::kLimitExceeded, "maxFrameBytes");
}

} // namespace
} // namespace tessera::wire
