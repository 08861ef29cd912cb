#pragma once
/// \file
/// Exact 8-bit conversions between premultiplied and straight alpha, used where pixels leave or
/// enter the premultiplied world (DESIGN: pixel conventions). Pure functions, thread-safe.

#include <cstdint>

namespace tessera::imageio {

/// round(value / 255) for value in [0, 255 × 255], exactly (the classic two-shift form is exact
/// over that range: Blinn, "Three Wrongs Make a Right", 1995).
constexpr uint8_t div255(uint32_t value) {
    const uint32_t t = value + 128u;
    return static_cast<uint8_t>((t + (t >> 8)) >> 8);
}

/// Premultiplied component of a straight component `c` under alpha `a`: round(c × a / 255).
constexpr uint8_t premultiply(uint8_t c, uint8_t a) { return div255(uint32_t(c) * a); }

/// Straight component of a premultiplied component `c` under alpha `a`: round(c × 255 / a),
/// clamped to 255 (a premultiplied component above its alpha is out of gamut). Alpha 0 gives 0.
constexpr uint8_t unpremultiply(uint8_t c, uint8_t a) {
    if (a == 0) return 0;
    const uint32_t s = (uint32_t(c) * 255u + a / 2u) / a;
    return static_cast<uint8_t>(s > 255u ? 255u : s);
}

/// Converts `pixelCount` RGBA8 pixels in place from premultiplied to straight alpha.
void unpremultiplyPixels(uint8_t* rgba, uint64_t pixelCount);

/// Converts `pixelCount` RGBA8 pixels in place from straight to premultiplied alpha; pixels with
/// alpha 0 become all zero.
void premultiplyPixels(uint8_t* rgba, uint64_t pixelCount);

} // namespace tessera::imageio
