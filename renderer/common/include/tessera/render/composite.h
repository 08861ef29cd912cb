#pragma once
/// \file
/// Normal (source-over) compositing of a solid premultiplied RGBA8 color, for the CPU backend.
///
/// PDF 32000-1 §11.3.3 with B(cb, cs) = cs, in premultiplied form (§11.3.6 for shape times
/// opacity): the source is first scaled by the pixel's coverage (shape), s' = s·cov, then
///     r = s' + (1 - s'.a)·d        for each of the four channels (alpha included).
/// All products of two 8-bit values are divided by 255 with exact rounding (div255), so results
/// equal round(x / 255) per step. Pixels are 4 bytes R, G, B, A in memory; the math treats the
/// four channels alike, so any channel order with alpha last works.
///
/// Precondition for every function: the source is valid premultiplied (each color byte <=
/// alpha), which keeps every result <= 255 whatever dst holds. Reentrant; no state.

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace tessera::render {

/// round(x / 255) for 0 <= x <= 255·255 (exact: x / 255 is never a half).
inline uint32_t div255(uint32_t x) { return (x + 128 + ((x + 128) >> 8)) >> 8; }

namespace detail {

/// The four 8-bit channels packed in `p`, each times f / 255 with div255's rounding, f <= 255.
/// Two channels per 16-bit lane: c·f + 128 + ((c·f + 128) >> 8) <= 65407 never carries across.
inline uint32_t scalePacked(uint32_t p, uint32_t f) {
    uint32_t rb = (p & 0x00FF00FFu) * f + 0x00800080u;
    rb = ((rb + ((rb >> 8) & 0x00FF00FFu)) >> 8) & 0x00FF00FFu;
    uint32_t ag = ((p >> 8) & 0x00FF00FFu) * f + 0x00800080u;
    ag = (ag + ((ag >> 8) & 0x00FF00FFu)) & 0xFF00FF00u;
    return rb | ag;
}

inline uint32_t loadPixel(const uint8_t* p) {
    uint32_t v;
    std::memcpy(&v, p, 4);
    return v;
}

inline void storePixel(uint8_t* p, uint32_t v) { std::memcpy(p, &v, 4); }

} // namespace detail

/// Composites `premulSrc` (R, G, B, A premultiplied) over the one pixel at `dst` with
/// `coverage` in 0..255 (0 leaves dst unchanged, 255 is full coverage).
inline void compositeSrcOverSolid(uint8_t* dst, const uint8_t premulSrc[4], uint32_t coverage) {
    const uint32_t src = detail::scalePacked(detail::loadPixel(premulSrc), coverage);
    const uint32_t inverse = 255 - div255(premulSrc[3] * coverage);
    detail::storePixel(dst, src + detail::scalePacked(detail::loadPixel(dst), inverse));
}

/// compositeSrcOverSolid for `count` consecutive pixels with one coverage. An opaque source at
/// full coverage is a plain 32-bit fill; a source that ends up fully transparent is a no-op.
inline void compositeSrcOverSolidSpan(uint8_t* dst, uint32_t count, const uint8_t premulSrc[4],
                                      uint32_t coverage) {
    const uint32_t src = detail::scalePacked(detail::loadPixel(premulSrc), coverage);
    const uint32_t inverse = 255 - div255(premulSrc[3] * coverage);
    if (inverse == 0) {
        for (size_t i = 0; i < count; ++i) detail::storePixel(dst + 4 * i, src);
        return;
    }
    if (src == 0) return;
    for (size_t i = 0; i < count; ++i) {
        uint8_t* p = dst + 4 * i;
        detail::storePixel(p, src + detail::scalePacked(detail::loadPixel(p), inverse));
    }
}

/// compositeSrcOverSolid for `count` consecutive pixels, pixel i with coverage[i] (0..255).
inline void compositeSrcOverSolidMask(uint8_t* dst, const uint8_t* coverage, uint32_t count,
                                      const uint8_t premulSrc[4]) {
    const uint32_t src = detail::loadPixel(premulSrc), alpha = premulSrc[3];
    for (size_t i = 0; i < count; ++i) {
        uint8_t* p = dst + 4 * i;
        const uint32_t c = coverage[i];
        const uint32_t s = detail::scalePacked(src, c), inverse = 255 - div255(alpha * c);
        detail::storePixel(p, s + detail::scalePacked(detail::loadPixel(p), inverse));
    }
}

/// Composites `count` premultiplied RGBA8 source pixels over `dst`, each scaled by `opacity`
/// (0..255): a transparency group's result composited with its constant opacity.
inline void compositeSrcOverImage(uint8_t* dst, const uint8_t* src, uint32_t count,
                                  uint32_t opacity) {
    for (size_t i = 0; i < count; ++i) {
        const uint32_t s = detail::scalePacked(detail::loadPixel(src + 4 * i), opacity);
        if (s == 0) continue;
        uint8_t* p = dst + 4 * i;
        const uint32_t inverse = 255 - (s >> 24);
        detail::storePixel(p, s + detail::scalePacked(detail::loadPixel(p), inverse));
    }
}

} // namespace tessera::render
