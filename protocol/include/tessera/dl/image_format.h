#pragma once
/// \file
/// The byte layout of an image's raw samples and what an encoded image file decodes to, shared
/// by the validator (which checks sizes before anything is decoded) and the image decoder in
/// render_common (which checks them again before it reads pixels).

#include "tessera/dl/status.h"
#include "tessera/dl/types.h"

#include <cstdint>
#include <span>

namespace tessera::dl {

/// Bytes of one raw image row: ceil(width × samplesPerPixel × bitsPerComponent / 8), each row
/// starting on a byte boundary (PDF §8.9.5). Exact for every width, samplesPerPixel <= 2^16
/// and bitsPerComponent <= 16 (the product stays below 2^52).
constexpr uint64_t rawImageRowBytes(uint32_t width, uint32_t samplesPerPixel,
                                    uint32_t bitsPerComponent) {
    return (uint64_t{width} * samplesPerPixel * bitsPerComponent + 7) / 8;
}

/// Whether `bits` is a raw sample depth the display list carries: 1, 2, 4, 8 or 16.
constexpr bool isImageBitDepth(uint32_t bits) {
    return bits == 1 || bits == 2 || bits == 4 || bits == 8 || bits == 16;
}

/// What an encoded image file (PNG, JPEG, TIFF) decodes to, read from its header alone.
struct EncodedImageHeader {
    uint32_t width = 0, height = 0;
    uint32_t colorComponents = 0; ///< 1 gray, 3 RGB, 4 CMYK
    bool hasAlpha = false;        ///< one alpha channel after the color components
    uint32_t bitsPerSample = 8;   ///< of the decoded samples: 8, or 16 for 16-bit files
    bool cmykJpeg = false;        ///< a CMYK (or YCCK) JPEG, which OpenImageIO 2.4 cannot decode

    uint32_t channels() const { return colorComponents + (hasAlpha ? 1u : 0u); }
    /// width × height × channels × bytes per sample (no overflow: both sides < 2^32).
    uint64_t decodedBytes() const {
        return uint64_t{width} * height * channels() * (bitsPerSample / 8);
    }
};

/// Reads the header of the file in `bytes`, which must be of `encoding` (not kRaw), through
/// OpenImageIO, decoding no pixels. Errors: kInvalidArgument when the bytes are not a readable
/// file of that encoding; kUnsupported for sample formats other than 1..16-bit unsigned
/// integers and channel layouts other than gray, RGB or CMYK with at most one alpha channel.
/// Thread-safe; never throws.
[[nodiscard]] Result<EncodedImageHeader> readEncodedImageHeader(ImageEncoding encoding,
                                                                std::span<const uint8_t> bytes);

} // namespace tessera::dl
