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
    if (h.format != render::PixelFormat::kRgba8Premultiplied || h.channels != 4)
        return invalid(tile, "not RGBA8 premultiplied");
    const render::PixelRect& r = h.rect;
    if (r.x < 0 || r.y < 0 || uint64_t(r.x) + r.width > mImage.width() ||
        uint64_t(r.y) + r.height > mImage.height())
        return invalid(tile, "rect outside the " + std::to_string(mImage.width()) + "x" +
                                 std::to_string(mImage.height()) + " output");
    if (h.strideBytes < uint64_t(r.width) * 4 || tile.pixels.size() < h.pixelBytes())
        return invalid(tile, "pixels shorter than the rect");
    // Sized on demand: an index is only a name here, the rect says where the pixels go.
    if (h.tileIndex >= mSeen.size()) {
        if (h.tileIndex > uint64_t(mImage.width()) * mImage.height())
            return invalid(tile, "index out of range");
        mSeen.resize(size_t(h.tileIndex) + 1, false);
    }
    if (mSeen[h.tileIndex]) return invalid(tile, "received twice");
    mSeen[h.tileIndex] = true;
    const size_t rowBytes = size_t(r.width) * 4;
    for (uint32_t row = 0; row < r.height; ++row) {
        uint8_t* to = mImage.data() + (size_t(r.y + row) * mImage.width() + size_t(r.x)) * 4;
        std::memcpy(to, tile.pixels.data() + size_t(row) * h.strideBytes, rowBytes);
    }
    ++mTilesPasted;
    mPixelsCovered += uint64_t(r.width) * r.height;
    return Status::ok();
}

} // namespace tessera::client
