#include "tessera/client/tile_assembler.h"

#include <cstring>

namespace tessera::client {
namespace {

Status invalid(const wire::TileView& tile, const std::string& why) {
    return {ErrorCode::kInvalidArgument,
            "tile " + std::to_string(tile.header.tileIndex) + ": " + why};
}

} // namespace

Status TileAssembler::paste(const wire::TileView& tile) {
    const wire::TileHeader& h = tile.header;
    const render::RenderTarget target = mNChannel ? mNImage.target() : mImage.target();
    if (h.format != target.format || h.channels != target.channels())
        return invalid(tile, "format or channel count differs from the job's output");
    const render::PixelRect& r = h.rect;
    if (r.x < 0 || r.y < 0 || uint64_t(r.x) + r.width > target.width ||
        uint64_t(r.y) + r.height > target.height)
        return invalid(tile, "rect outside the " + std::to_string(target.width) + "x" +
                                 std::to_string(target.height) + " output");
    const size_t pixelBytes = target.bytesPerPixel();
    if (h.strideBytes < uint64_t(r.width) * pixelBytes || tile.pixels.size() < h.pixelBytes())
        return invalid(tile, "pixels shorter than the rect");
    // Sized on demand: an index is only a name here, the rect says where the pixels go.
    if (h.tileIndex >= mSeen.size()) {
        if (h.tileIndex > uint64_t(target.width) * target.height)
            return invalid(tile, "index out of range");
        mSeen.resize(size_t(h.tileIndex) + 1, false);
    }
    if (mSeen[h.tileIndex]) return invalid(tile, "received twice");
    mSeen[h.tileIndex] = true;
    const size_t rowBytes = size_t(r.width) * pixelBytes;
    for (uint32_t row = 0; row < r.height; ++row) {
        uint8_t* to = target.row(uint32_t(r.y) + row) + size_t(r.x) * pixelBytes;
        std::memcpy(to, tile.pixels.data() + size_t(row) * h.strideBytes, rowBytes);
    }
    ++mTilesPasted;
    mPixelsCovered += uint64_t(r.width) * r.height;
    return Status::ok();
}

} // namespace tessera::client
