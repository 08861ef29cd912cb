#pragma once
/// \file
/// Test helpers: image files written into memory (the codec module; libjpeg for CMYK JPEG, which
/// OpenImageIO 2.4 cannot write), for dl::Image records with an encoding.

#include <cstdint>
#include <string>
#include <vector>

namespace tessera::testing {

/// `samples` (width × height × channels, row 0 first, 8 or 16 bits as `bits` says; 16-bit values
/// in native order) as a `format` file ("png", "tiff", "jpeg"). `alpha`: the last channel is
/// straight alpha. `cmyk` (TIFF only): the 4 (or 5 with alpha) channels are separated inks.
std::vector<uint8_t> encodeImage(const std::string& format, uint32_t width, uint32_t height,
                                 uint32_t channels, const void* samples, uint32_t bits = 8,
                                 bool alpha = false, bool cmyk = false);

inline std::vector<uint8_t> encodeImage(const std::string& format, uint32_t width, uint32_t height,
                                        uint32_t channels, const std::vector<uint8_t>& samples,
                                        bool alpha = false, bool cmyk = false) {
    return encodeImage(format, width, height, channels, samples.data(), 8, alpha, cmyk);
}

/// A CMYK JPEG of ink amounts `inks` (width × height × 4, 255 = full ink), stored the way
/// Photoshop stores them (inverted, with the Adobe APP14 marker); quality 100, no subsampling.
std::vector<uint8_t> encodeCmykJpeg(uint32_t width, uint32_t height,
                                    const std::vector<uint8_t>& inks);

} // namespace tessera::testing
