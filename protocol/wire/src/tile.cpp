// Tile frames (tile.h): a size-prefixed TileHeader, then raw pixel rows.
#include "tessera/wire/tile.h"

#include "codec_internal.h"
#include "tessera/wire/messages.h"

namespace tessera::wire {
namespace {

using detail::invalid;

constexpr size_t kPrefixBytes = sizeof(flatbuffers::uoffset_t);

uint32_t readLength(std::span<const uint8_t> bytes) {
    return uint32_t{bytes[0]} | uint32_t{bytes[1]} << 8 | uint32_t{bytes[2]} << 16 |
           uint32_t{bytes[3]} << 24;
}

Status readHeader(const fb::TileHeader& in, TileHeader& out) {
    out.jobId = in.job_id();
    out.tileIndex = in.tile_index();
    if (in.rect() != nullptr)
        out.rect = {in.rect()->x(), in.rect()->y(), in.rect()->width(), in.rect()->height()};
    out.format = detail::castEnum<render::PixelFormat>(in.format());
    out.channels = in.channels();
    out.strideBytes = in.stride_bytes();
    const flatbuffers::String* backend = in.backend();
    if (backend != nullptr && backend->size() > kMaxNameBytes)
        return detail::limitExceeded("kMaxNameBytes", kMaxNameBytes, backend->size(),
                                     "bytes of backend name");
    out.backend = backend == nullptr ? std::string() : backend->str();
    return checkTileHeader(out);
}

} // namespace

Status checkTileHeader(const TileHeader& h) {
    if (h.rect.isEmpty()) return invalid("tile rectangle is empty");
    if (h.format == render::PixelFormat::kRgba8Premultiplied) {
        if (h.channels != 4)
            return invalid("an RGBA8 tile has 4 channels, not " + std::to_string(h.channels));
    } else if (render::isNChannel(h.format)) {
        if (h.channels < 5 || h.channels > kMaxTileChannels)
            return invalid("an NChannel tile has 5.." + std::to_string(kMaxTileChannels) +
                           " channels, not " + std::to_string(h.channels));
    } else {
        return invalid("unknown pixel format " + std::to_string(unsigned(h.format)));
    }
    const uint64_t rowBytes =
        uint64_t{h.rect.width} * h.channels * render::bytesPerChannel(h.format);
    if (h.strideBytes < rowBytes)
        return invalid("stride of " + std::to_string(h.strideBytes) + " bytes is under the " +
                       std::to_string(rowBytes) + " bytes of a row");
    // A stride over 2^32 bytes would let stride × height overflow; no tile is that wide.
    if (h.strideBytes > UINT32_MAX) return invalid("stride is over 4 GiB");
    if (h.backend.size() > kMaxNameBytes)
        return detail::limitExceeded("kMaxNameBytes", kMaxNameBytes, h.backend.size(),
                                     "bytes of backend name");
    return Status::ok();
}

Result<std::vector<uint8_t>> encodeTileHeader(const TileHeader& h) {
    TESSERA_RETURN_IF_ERROR(checkTileHeader(h));
    flatbuffers::FlatBufferBuilder b;
    const auto backend = detail::stringOrNone(b, h.backend);
    const fb::PixelRect rect(h.rect.x, h.rect.y, h.rect.width, h.rect.height);
    b.FinishSizePrefixed(fb::CreateTileHeader(b, h.jobId, h.tileIndex, &rect,
                                              detail::castEnum<fb::PixelFormat>(h.format),
                                              h.channels, backend, h.strideBytes));
    return detail::finishedBytes(b);
}

Result<std::vector<uint8_t>> encodeTileFramePrefix(const TileHeader& h, uint64_t requestId,
                                                   const FrameLimits& limits, uint16_t version) {
    Result<std::vector<uint8_t>> tileHeader = encodeTileHeader(h);
    if (!tileHeader.isOk()) return tileHeader.status();
    const uint64_t payload = tileHeader->size() + h.pixelBytes();
    if (payload > limits.maxFrameBytes)
        return detail::limitExceeded("maxFrameBytes", limits.maxFrameBytes, payload,
                                     "bytes of tile payload");
    FrameHeader frame;
    frame.version = version;
    frame.type = static_cast<uint16_t>(MessageType::kTile);
    frame.payloadBytes = static_cast<uint32_t>(payload);
    frame.requestId = requestId;
    const auto head = encodeFrameHeader(frame);
    std::vector<uint8_t> out(head.begin(), head.end());
    out.insert(out.end(), tileHeader->begin(), tileHeader->end());
    return out;
}

Result<std::vector<uint8_t>> encodeTilePayload(const TileHeader& h,
                                               std::span<const uint8_t> pixels) {
    Result<std::vector<uint8_t>> out = encodeTileHeader(h);
    if (!out.isOk()) return out.status();
    if (pixels.size() != h.pixelBytes())
        return invalid("tile has " + std::to_string(pixels.size()) +
                       " pixel bytes, its header says " + std::to_string(h.pixelBytes()));
    out->insert(out->end(), pixels.begin(), pixels.end());
    return out;
}

Result<TileView> decodeTile(std::span<const uint8_t> payload) {
    return detail::catchAllocationFailure("decoding a tile", [&]() -> Result<TileView> {
        if (payload.size() < kPrefixBytes)
            return Status(ErrorCode::kProtocol, "tile payload shorter than its length prefix");
        const uint64_t headerBytes = kPrefixBytes + uint64_t{readLength(payload)};
        if (headerBytes > payload.size())
            return Status(ErrorCode::kProtocol, "tile header runs past the payload");
        if (headerBytes > detail::kMaxFlatBufferBytes)
            return Status(ErrorCode::kProtocol, "tile header is too large to verify");
        const detail::AlignedPayload aligned(payload.first(static_cast<size_t>(headerBytes)));
        const std::span<const uint8_t> bytes = aligned.bytes();
        flatbuffers::Verifier verifier(bytes.data(), bytes.size(),
                                       flatbuffers::Verifier::Options{});
        if (!verifier.VerifySizePrefixedBuffer<fb::TileHeader>(nullptr))
            return Status(ErrorCode::kProtocol, "tile header failed FlatBuffers verification");
        TileView view;
        TESSERA_RETURN_IF_ERROR(detail::withContext(
            readHeader(*flatbuffers::GetSizePrefixedRoot<fb::TileHeader>(bytes.data()),
                       view.header),
            "tile header: "));
        view.pixels = payload.subspan(static_cast<size_t>(headerBytes));
        if (view.pixels.size() != view.header.pixelBytes())
            return Status(ErrorCode::kProtocol, "tile carries " +
                                                    std::to_string(view.pixels.size()) +
                                                    " pixel bytes, its header says " +
                                                    std::to_string(view.header.pixelBytes()));
        return view;
    });
}

} // namespace tessera::wire
