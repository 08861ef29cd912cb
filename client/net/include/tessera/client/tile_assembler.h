#pragma once
/// \file
/// TileAssembler: pastes tiles (RGBA8 premultiplied, or NChannel 8/16 bit), arriving in any
/// order, into one image.

#include "tessera/render/render_target.h"
#include "tessera/wire/tile.h"

#include <cstdint>
#include <vector>

namespace tessera::client {

/// Owns the output image and remembers which tiles were pasted. Not thread-safe (the
/// connection calls handlers from one thread).
class TileAssembler {
  public:
    /// An all-zero (transparent) `width` × `height` RGBA8 image, output pixel space.
    TileAssembler(uint32_t width, uint32_t height) : mImage(width, height) {}
    /// An all-zero NChannel image (CMYK + `spots` + alpha, `depth` 8 or 16 bits).
    TileAssembler(uint32_t width, uint32_t height, std::vector<std::string> spots, uint32_t depth)
        : mNChannel(true), mNImage(width, height, std::move(spots), depth) {}

    /// Copies the tile's rows into place. Errors: kInvalidArgument when the format or channel
    /// count differs from the image's, the rect lies outside the image, the pixels are short,
    /// or the tile index was pasted before.
    [[nodiscard]] Status paste(const wire::TileView& tile);

    /// Tiles pasted so far.
    uint32_t tilesPasted() const { return mTilesPasted; }
    /// Output pixels covered so far (tiles do not overlap, so this is a sum).
    uint64_t pixelsCovered() const { return mPixelsCovered; }

    const render::RgbaImage& image() const { return mImage; }
    /// Moves the image out; the assembler is empty afterwards.
    render::RgbaImage takeImage() { return std::move(mImage); }
    /// The NChannel image (NChannel assemblers only), moved out.
    render::NChannelImage takeNChannelImage() { return std::move(mNImage); }

  private:
    bool mNChannel = false;
    render::RgbaImage mImage;
    render::NChannelImage mNImage;
    std::vector<bool> mSeen; ///< by tile index, grown on demand
    uint32_t mTilesPasted = 0;
    uint64_t mPixelsCovered = 0;
};

} // namespace tessera::client
