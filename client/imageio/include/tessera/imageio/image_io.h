#pragma once
/// \file
/// Image files in and out, through OpenImageIO only (DESIGN: one place reads and writes images).

#include "tessera/render/render_target.h"

#include <cstdint>
#include <string>
#include <vector>

namespace tessera::imageio {

/// Writes a premultiplied RGBA8 image to `path`; the format follows the extension (PNG, TIFF,
/// ...). PNG gets straight (un-premultiplied) RGBA, as PNG requires. Errors: kIo.
Status writeImage(const std::string& path, const render::RgbaImage& premultiplied);

/// Encodes a premultiplied RGBA8 image as PNG bytes in memory, exactly as writeImage() writes a
/// .png file (straight RGBA, same rounding). Thread-safe. Errors: kIo, kOutOfMemory.
Result<std::vector<uint8_t>> encodePng(const render::RgbaImage& premultiplied);

/// Reads any image OpenImageIO reads into premultiplied RGBA8: gray becomes RGB, a missing
/// alpha channel becomes opaque, 16-bit and float inputs are rounded. Errors: kIo, kNotFound.
Result<render::RgbaImage> readImage(const std::string& path);

} // namespace tessera::imageio
