#pragma once
/// \file
/// Raster formats the display list does not carry encoded (GIF, WebP): decoded here, through
/// the codec module (OpenImageIO), into raw 8-bit RGBA samples (straight alpha), the first frame
/// of an animation.

#include "tessera/dl/limits.h"
#include "tessera/dl/status.h"
#include "tessera/dl/types.h"

#include <cstdint>
#include <span>

namespace tessera::import::svg {

/// Decodes `bytes` (a file of OpenImageIO format `format`: "gif", "webp") into a raw RGBA8
/// image, checking its size against `limits` before decoding. Errors: kInvalidArgument (not a
/// readable file), kLimitExceeded, and codecs()'s errors. Never throws.
[[nodiscard]] Result<dl::Image> decodeRaster(std::span<const uint8_t> bytes, const char* format,
                                             const dl::Limits& limits);

} // namespace tessera::import::svg
