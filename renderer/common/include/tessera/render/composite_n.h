#pragma once
/// \file
/// Normal (source-over) compositing of N-channel pixels, 8 or 16 bits per channel: the NChannel
/// working format (CMYK + spots + alpha, subtractive channels complemented) of the CPU backend.
///
/// The same math as composite.h (PDF 32000-1 §11.3.3, B(cb, cs) = cs, premultiplied): the source
/// is scaled by the coverage (shape), s' = s·cov, then r = s' + (1 − s'.a)·d for every channel,
/// alpha (the last channel) included. With 8-bit samples every step rounds as div255 does, so a
/// 4-channel 8-bit pixel gives the bytes of composite.h exactly. 16-bit: coverage 0..255 is
/// widened to 0..65535 (×257) and products round as div65535.
///
/// Subtractive pixels (paper §5.1): the destination stores each ink complemented as
/// Y = 1 − α·ink (cleared to 1 with alpha 0: "color 1, alpha 0"), the source is given as the
/// premultiplied complement S = α·(1 − ink). Then r = S + (1 − α)·Y is exactly
/// 1 − (α·ink + (1 − α)·α_d·ink_d): the additive formula composites subtractive ink unchanged,
/// and the readback is 1 − Y. A layer stored as Y composites through S = Y − (1 − α)
/// (compositeComplementedLayerN).
///
/// `Channels` is the channel count when known at compile time (the common CMYK+A = 5), or 0 for
/// a run-time `channels`. Precondition: the source is valid premultiplied (each color sample <=
/// its alpha). Reentrant; no state.

#include "tessera/render/composite.h"

#include <cstddef>
#include <cstdint>
#include <cstring>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace tessera::render {

/// round(x / 65535) for 0 <= x <= 65535² (every intermediate stays under 2^32).
inline uint32_t div65535(uint32_t x) { return (x + 32768 + ((x + 32768) >> 16)) >> 16; }

template <typename T> struct SampleTraits;
template <> struct SampleTraits<uint8_t> {
    static constexpr uint32_t kMax = 255;
    static uint32_t widenCoverage(uint32_t c) { return c; }
    static uint32_t mul(uint32_t a, uint32_t b) { return div255(a * b); }
};
template <> struct SampleTraits<uint16_t> {
    static constexpr uint32_t kMax = 65535;
    static uint32_t widenCoverage(uint32_t c) { return c * 257; }
    static uint32_t mul(uint32_t a, uint32_t b) { return div65535(a * b); }
};

namespace detail {

template <int Channels> struct ChannelCount {
    explicit ChannelCount(uint32_t) {}
    static constexpr uint32_t value() { return uint32_t(Channels); }
};
template <> struct ChannelCount<0> {
    explicit ChannelCount(uint32_t n) : n(n) {}
    uint32_t value() const { return n; }
    uint32_t n;
};

#if defined(__AVX2__)
/// div255 on sixteen 16-bit lanes, x <= 65025: composite.h's rounding.
inline __m256i div255x16(__m256i x) {
    // (h + (h >> 8)) >> 8 with h = x + 128 is (h · 257) >> 16, the high half of one multiply:
    // the two differ by (h mod 256) / 65536, which never crosses an integer (checked for every
    // x <= 65407), so one multiply replaces a shift and an add.
    return _mm256_mulhi_epu16(_mm256_add_epi16(x, _mm256_set1_epi16(128)), _mm256_set1_epi16(257));
}

/// p[i] = pattern[i] + div255(p[i] · inverse) for `samples` bytes, 32 at a time in 16-bit
/// lanes (the scalar loop's 32-bit products take four times the instructions); returns the
/// bytes done.
inline size_t solidSpanRow8(uint8_t* p, const uint8_t* pattern, size_t samples, uint32_t inverse) {
    const __m256i inv = _mm256_set1_epi16(int16_t(inverse));
    size_t i = 0;
    for (; i + 32 <= samples; i += 32) {
        const __m256i d = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + i));
        const __m256i lo =
            div255x16(_mm256_mullo_epi16(_mm256_cvtepu8_epi16(_mm256_castsi256_si128(d)), inv));
        const __m256i hi = div255x16(
            _mm256_mullo_epi16(_mm256_cvtepu8_epi16(_mm256_extracti128_si256(d, 1)), inv));
        const __m256i scaled = _mm256_permute4x64_epi64(_mm256_packus_epi16(lo, hi), 0xD8);
        const __m256i s = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(pattern + i));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(p + i), _mm256_add_epi8(s, scaled));
    }
    return i;
}

/// div255 on eight 16-bit lanes, x <= 65025.
inline __m128i div255x8(__m128i x) {
    return _mm_mulhi_epu16(_mm_add_epi16(x, _mm_set1_epi16(128)), _mm_set1_epi16(257));
}

/// compositeSrcOverSolidMaskN's pixels of 8-bit samples, one pixel a step in 16-bit lanes:
/// W = 8 lanes for n <= 8, W = 16 for n <= 16. A step reads and writes W bytes; those past
/// the pixel are written back as read (the next pixel's, done after it). Returns the pixels
/// done: every pixel whose W bytes lie inside the run, so nothing past the run is touched.
template <uint32_t W>
inline uint32_t solidMaskRow8(uint8_t* dst, const uint8_t* coverage, uint32_t count, uint32_t n,
                              const uint8_t* src) {
    static_assert(W == 8 || W == 16);
    const size_t bytes = size_t(count) * n;
    if (bytes < W) return 0;
    const auto pixels = uint32_t((bytes - W) / n + 1);
    alignas(16) uint8_t color[16] = {};
    alignas(32) int16_t keep[16]; // all ones: a lane past the pixel, kept as read
    for (uint32_t c = 0; c < 16; ++c) {
        color[c] = c < n ? src[c] : 0;
        keep[c] = c < n ? 0 : -1;
    }
    const uint32_t alpha = src[n - 1];
    if constexpr (W == 8) {
        const __m128i s =
            _mm_cvtepu8_epi16(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(color)));
        const __m128i k = _mm_load_si128(reinterpret_cast<const __m128i*>(keep));
        for (uint32_t i = 0; i < pixels; ++i) {
            const uint32_t cov = coverage[i];
            if (cov == 0) continue;
            uint8_t* p = dst + size_t(i) * n;
            const auto inverse = int16_t(255 - div255(alpha * cov));
            const __m128i d =
                _mm_cvtepu8_epi16(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)));
            const __m128i r =
                _mm_add_epi16(div255x8(_mm_mullo_epi16(s, _mm_set1_epi16(int16_t(cov)))),
                              div255x8(_mm_mullo_epi16(d, _mm_set1_epi16(inverse))));
            const __m128i out = _mm_blendv_epi8(r, d, k);
            _mm_storel_epi64(reinterpret_cast<__m128i*>(p), _mm_packus_epi16(out, out));
        }
    } else {
        const __m256i s =
            _mm256_cvtepu8_epi16(_mm_load_si128(reinterpret_cast<const __m128i*>(color)));
        const __m256i k = _mm256_load_si256(reinterpret_cast<const __m256i*>(keep));
        for (uint32_t i = 0; i < pixels; ++i) {
            const uint32_t cov = coverage[i];
            if (cov == 0) continue;
            uint8_t* p = dst + size_t(i) * n;
            const auto inverse = int16_t(255 - div255(alpha * cov));
            const __m256i d =
                _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
            const __m256i r =
                _mm256_add_epi16(div255x16(_mm256_mullo_epi16(s, _mm256_set1_epi16(int16_t(cov)))),
                                 div255x16(_mm256_mullo_epi16(d, _mm256_set1_epi16(inverse))));
            const __m256i out = _mm256_blendv_epi8(r, d, k);
            _mm_storeu_si128(
                reinterpret_cast<__m128i*>(p),
                _mm_packus_epi16(_mm256_castsi256_si128(out), _mm256_extracti128_si256(out, 1)));
        }
    }
    return pixels;
}
#endif

/// `count` copies of the `pixelBytes`-byte `pixel` at `dst`: the pixel once, then doubled in
/// place (a memcpy of a run-time size per pixel would be a library call per pixel).
inline void fillPixels(uint8_t* dst, const uint8_t* pixel, size_t pixelBytes, size_t count) {
    if (count == 0) return;
    const size_t bytes = count * pixelBytes;
    std::memcpy(dst, pixel, pixelBytes);
    for (size_t filled = pixelBytes; filled < bytes; filled *= 2)
        std::memcpy(dst + filled, dst, filled < bytes - filled ? filled : bytes - filled);
}

/// `Width` bytes from src + at to dst + at: a fixed-size move, one or two instructions.
template <size_t Width> inline void moveAt(uint8_t* dst, const uint8_t* src, size_t at) {
    std::memcpy(dst + at, src + at, Width);
}

/// memcpy for the short copies of a span: fixed-size moves, the last one overlapping, instead
/// of the string instruction a variable-size memcpy is inlined as (slow to start for a few
/// dozen bytes).
inline void copyShort(uint8_t* dst, const uint8_t* src, size_t bytes) {
    if (bytes >= 32) {
        for (size_t at = 0; at + 32 <= bytes; at += 32)
            moveAt<32>(dst, src, at);
        moveAt<32>(dst, src, bytes - 32);
    } else if (bytes >= 16) {
        moveAt<16>(dst, src, 0);
        moveAt<16>(dst, src, bytes - 16);
    } else if (bytes >= 8) {
        moveAt<8>(dst, src, 0);
        moveAt<8>(dst, src, bytes - 8);
    } else if (bytes >= 4) {
        moveAt<4>(dst, src, 0);
        moveAt<4>(dst, src, bytes - 4);
    } else {
        for (size_t i = 0; i < bytes; ++i)
            dst[i] = src[i];
    }
}

/// A copy of `bytes` bytes of any length: copyShort's fixed-size moves up to kShortCopy bytes
/// (a lazy layer's block of columns), the library's memcpy beyond, whose wider loop is faster
/// once its call and dispatch are paid (a tile's whole rows).
inline void copyBytes(uint8_t* dst, const uint8_t* src, size_t bytes) {
    constexpr size_t kShortCopy = 256;
    if (bytes <= kShortCopy) return copyShort(dst, src, bytes);
    std::memcpy(dst, src, bytes);
}

/// `count` pixels at `dst` from `pattern`, which holds `patternPixels` copies of one pixel of
/// `pixelBytes` bytes: a pattern's worth at a time through copyShort. For the many short runs
/// of one color (a paint's spans), where fillPixels' doubling pays a library call per step and
/// reads back what it has just written.
inline void fillFromPattern(uint8_t* dst, const uint8_t* pattern, size_t pixelBytes,
                            size_t patternPixels, size_t count) {
    for (size_t done = 0; done < count; done += patternPixels) {
        const size_t pixels = count - done < patternPixels ? count - done : patternPixels;
        copyShort(dst + done * pixelBytes, pattern, pixels * pixelBytes);
    }
}

} // namespace detail

/// A solid color scaled by one coverage and repeated into a pattern of kPixels pixels, kept
/// between spans of one paint: most spans are at full coverage, and rebuilding the pattern for
/// each of them cost as much as compositing it.
template <typename T> struct SolidSpanPattern {
    static constexpr uint32_t kPixels = 32;
    static constexpr uint32_t kNone = ~0u;
    uint32_t coverage = kNone; ///< what `samples` is built for; kNone = nothing yet
    uint32_t inverse = 0;      ///< max − the scaled alpha
    uint32_t pixels = 0;       ///< pixels of `samples` filled so far, up to kPixels
    bool transparent = false;  ///< the scaled source is all zero: spans are no-ops
    T scaled[64];              ///< the source times the coverage
    T samples[kPixels * 64];
};

/// `count` pixels of `channels` samples at `dst`, each composited with `src` (premultiplied,
/// alpha last) at constant `coverage` (0..255). `pattern` caches the scaled source for the
/// next span of the same paint; it must start empty for each source color (`src`, `channels`).
template <typename T, int Channels = 0>
inline void compositeSrcOverSolidSpanN(T* dst, uint32_t count, uint32_t channels, const T* src,
                                       uint32_t coverage, SolidSpanPattern<T>& pattern) {
    using S = SampleTraits<T>;
    using P = SolidSpanPattern<T>;
    const uint32_t n = detail::ChannelCount<Channels>(channels).value();
    if (pattern.coverage != coverage) {
        const uint32_t cov = S::widenCoverage(coverage);
        bool any = false;
        for (uint32_t c = 0; c < n; ++c) {
            pattern.scaled[c] = T(S::mul(src[c], cov));
            any |= pattern.scaled[c] != 0;
        }
        pattern.coverage = coverage;
        pattern.inverse = S::kMax - pattern.scaled[n - 1];
        pattern.transparent = !any;
        pattern.pixels = 0;
    }
    if (pattern.transparent) return;
    // Filled as far as this span needs: a short span at a coverage of its own (an edge) pays
    // for its own pixels only.
    for (const uint32_t needed = count < P::kPixels ? count : P::kPixels; pattern.pixels < needed;
         ++pattern.pixels)
        for (uint32_t c = 0; c < n; ++c)
            pattern.samples[size_t(pattern.pixels) * n + c] = pattern.scaled[c];
    // The span is one flat run of samples: every sample is pattern[i] + inverse·p[i] (or
    // pattern[i] when opaque), a loop the compiler vectorizes whatever the channel count.
    const uint32_t inverse = pattern.inverse;
    for (uint32_t done = 0; done < count; done += P::kPixels) {
        const size_t samples = size_t(count - done < P::kPixels ? count - done : P::kPixels) * n;
        T* p = dst + size_t(done) * n;
        if (inverse == 0) {
            detail::copyShort(reinterpret_cast<uint8_t*>(p),
                              reinterpret_cast<const uint8_t*>(pattern.samples),
                              samples * sizeof(T));
            continue;
        }
        size_t i = 0;
#if defined(__AVX2__)
        if constexpr (sizeof(T) == 1)
            i = detail::solidSpanRow8(p, pattern.samples, samples, inverse);
#endif
        for (; i < samples; ++i)
            p[i] = T(pattern.samples[i] + S::mul(p[i], inverse));
    }
}

/// As above without a pattern kept between calls.
template <typename T, int Channels = 0>
inline void compositeSrcOverSolidSpanN(T* dst, uint32_t count, uint32_t channels, const T* src,
                                       uint32_t coverage) {
    SolidSpanPattern<T> pattern;
    compositeSrcOverSolidSpanN<T, Channels>(dst, count, channels, src, coverage, pattern);
}

/// As compositeSrcOverSolidSpanN with pixel i at coverage[i] (0..255).
template <typename T, int Channels = 0>
inline void compositeSrcOverSolidMaskN(T* dst, const uint8_t* coverage, uint32_t count,
                                       uint32_t channels, const T* src) {
    using S = SampleTraits<T>;
    const uint32_t n = detail::ChannelCount<Channels>(channels).value();
    uint32_t i = 0;
#if defined(__AVX2__)
    // The antialiased edges of every fill: a pixel a step instead of a sample a step.
    if constexpr (sizeof(T) == 1) {
        if (n <= 8)
            i = detail::solidMaskRow8<8>(dst, coverage, count, n, src);
        else if (n <= 16)
            i = detail::solidMaskRow8<16>(dst, coverage, count, n, src);
    }
#endif
    for (; i < count; ++i) {
        const uint32_t cov = S::widenCoverage(coverage[i]);
        if (cov == 0) continue;
        T* p = dst + size_t(i) * n;
        const uint32_t inverse = S::kMax - S::mul(src[n - 1], cov);
        for (uint32_t c = 0; c < n; ++c)
            p[c] = T(S::mul(src[c], cov) + S::mul(p[c], inverse));
    }
}

/// `count` premultiplied source pixels composited over `dst`, each scaled by `opacity`
/// (0..255): a transparency group's result with its constant opacity.
template <typename T, int Channels = 0>
inline void compositeSrcOverImageN(T* dst, const T* src, uint32_t count, uint32_t channels,
                                   uint32_t opacity) {
    using S = SampleTraits<T>;
    const uint32_t n = detail::ChannelCount<Channels>(channels).value();
    const uint32_t o = S::widenCoverage(opacity);
    for (uint32_t i = 0; i < count; ++i) {
        const T* s = src + size_t(i) * n;
        T* p = dst + size_t(i) * n;
        const uint32_t alpha = S::mul(s[n - 1], o);
        if (alpha == 0) {
            bool any = false;
            for (uint32_t c = 0; c + 1 < n; ++c)
                any |= s[c] != 0;
            if (!any) continue;
        }
        const uint32_t inverse = S::kMax - alpha;
        for (uint32_t c = 0; c < n; ++c)
            p[c] = T(S::mul(s[c], o) + S::mul(p[c], inverse));
    }
}

/// A complemented layer (inks stored Y = 1 − α·ink, alpha last) over a complemented `dst`, each
/// pixel scaled by `opacity` (0..255): the layer's S = Y − (1 − α) is the source (see the file
/// comment), so the result stays in the complemented form.
template <typename T, int Channels = 0>
inline void compositeComplementedLayerN(T* dst, const T* src, uint32_t count, uint32_t channels,
                                        uint32_t opacity) {
    using S = SampleTraits<T>;
    const uint32_t n = detail::ChannelCount<Channels>(channels).value();
    const uint32_t o = S::widenCoverage(opacity);
    for (uint32_t i = 0; i < count; ++i) {
        const T* s = src + size_t(i) * n;
        T* p = dst + size_t(i) * n;
        const uint32_t layerAlpha = s[n - 1];
        if (layerAlpha == 0) continue; // nothing painted here (Y = 1, α = 0)
        const uint32_t alpha = S::mul(layerAlpha, o);
        const uint32_t inverse = S::kMax - alpha;
        const uint32_t offset = S::kMax - layerAlpha; // 1 − α
        for (uint32_t c = 0; c + 1 < n; ++c) {
            const uint32_t premultiplied = s[c] >= offset ? s[c] - offset : 0;
            p[c] = T(S::mul(premultiplied, o) + S::mul(p[c], inverse));
        }
        p[n - 1] = T(alpha + S::mul(p[n - 1], inverse));
    }
}

/// `count` premultiplied source pixels composited over `dst`, pixel i scaled by coverage[i]
/// (0..255): a shaded fill through its coverage.
template <typename T, int Channels = 0>
inline void compositeSrcOverImageMaskN(T* dst, const T* src, const uint8_t* coverage,
                                       uint32_t count, uint32_t channels) {
    using S = SampleTraits<T>;
    const uint32_t n = detail::ChannelCount<Channels>(channels).value();
    for (uint32_t i = 0; i < count; ++i) {
        const uint32_t cov = S::widenCoverage(coverage[i]);
        if (cov == 0) continue;
        const T* s = src + size_t(i) * n;
        T* p = dst + size_t(i) * n;
        const uint32_t inverse = S::kMax - S::mul(s[n - 1], cov);
        for (uint32_t c = 0; c < n; ++c)
            p[c] = T(S::mul(s[c], cov) + S::mul(p[c], inverse));
    }
}

} // namespace tessera::render
