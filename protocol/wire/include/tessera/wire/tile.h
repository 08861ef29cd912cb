#pragma once
/// \file
/// Tile frames: one rendered tile, server → client.
///
/// The payload of a kTile frame is a size-prefixed FlatBuffers TileHeader (a little-endian u32
/// length, then that many bytes), followed directly by the raw pixels: `rect.height` rows of
/// `strideBytes` bytes each, top to bottom, in `format`. The pixels never pass through
/// FlatBuffers: the server writes the prefix (frame header + tile header) and then the pixel
/// rows straight from the render target (writev), and the client reads them in place.

#include "tessera/dl/status.h"
#include "tessera/render/render_target.h"
#include "tessera/render/renderer.h"
#include "tessera/wire/frame.h"

#include <span>
#include <string>
#include <vector>

namespace tessera::wire {

/// Channels of one pixel: 4 for RGBA8, CMYK + spots + alpha for NChannel8, at most this.
inline constexpr uint32_t kMaxTileChannels = 32;

/// What precedes a tile's pixels.
struct TileHeader {
    static constexpr MessageType kType = MessageType::kTile;
    uint64_t jobId = 0;     ///< the request id of the job's SubmitJob
    uint32_t tileIndex = 0; ///< row-major index of the tile in the job's tile grid
    render::PixelRect rect; ///< output pixels this tile covers
    render::PixelFormat format = render::PixelFormat::kRgba8Premultiplied;
    uint32_t channels = 4;    ///< bytes per pixel
    std::string backend;      ///< which backend rendered it: "cpu", "gpu", ...
    uint64_t strideBytes = 0; ///< bytes from one row to the next; >= rect.width × channels

    /// Bytes of pixels that follow the header: strideBytes × rect.height.
    uint64_t pixelBytes() const { return strideBytes * rect.height; }
};

/// A decoded tile frame: the header, and the pixels as a view into the payload (no copy).
struct TileView {
    TileHeader header;
    std::span<const uint8_t> pixels;
};

/// Checks a header's own consistency: non-empty rect; channels 4 for kRgba8Premultiplied and
/// 5..kMaxTileChannels for kNChannel8; stride >= width × channels; backend name at most
/// kMaxNameBytes; pixel bytes computable without overflow. Errors: kInvalidArgument.
Status checkTileHeader(const TileHeader& header);

/// The size-prefixed TileHeader buffer alone. Errors: those of checkTileHeader().
[[nodiscard]] Result<std::vector<uint8_t>> encodeTileHeader(const TileHeader& header);

/// What goes on the socket before the pixels: the frame header (type kTile, payload length =
/// tile header + pixelBytes()) and the size-prefixed tile header. Send this, then exactly
/// header.pixelBytes() bytes of pixels. Errors: checkTileHeader()'s; kLimitExceeded when the
/// payload is over `limits`.
[[nodiscard]] Result<std::vector<uint8_t>>
encodeTileFramePrefix(const TileHeader& header, uint64_t requestId, const FrameLimits& limits = {},
                      uint16_t version = kMaxProtocolVersion);

/// A whole tile payload (tile header + a copy of `pixels`), for tests and small tiles.
/// Errors: checkTileHeader()'s; kInvalidArgument when pixels.size() != header.pixelBytes().
[[nodiscard]] Result<std::vector<uint8_t>> encodeTilePayload(const TileHeader& header,
                                                             std::span<const uint8_t> pixels);

/// Splits a tile payload into header and pixels; the pixels view `payload`, which must outlive
/// the result. Errors: kProtocol (bad length prefix, header fails verification, pixel bytes
/// differ from pixelBytes()), kInvalidArgument (checkTileHeader()).
[[nodiscard]] Result<TileView> decodeTile(std::span<const uint8_t> payload);

} // namespace tessera::wire
