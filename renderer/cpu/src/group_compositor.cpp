#include "group_compositor.h"

#include "tessera/dl/assert.h"
#include "tessera/render/composite.h"
#include "tessera/render/composite_n.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace tessera::cpu {

void compositeRow(const PixelCodec& codec, dl::BlendMode mode, const SurfaceRow& row,
                  uint32_t count, const float* src, const float* shape, uint64_t keepInks) {
    const uint32_t n = codec.channels();
    const uint32_t bytes = codec.pixelBytes();
    const render::blend::ChannelLayout layout = codec.layout();
    float dst[64], knocked[64], unshaped[64], before[64];
    for (uint32_t i = 0; i < count; ++i, src += n) {
        const float f = shape[i];
        if (f <= 0.0f) continue;
        // A transparent source changes nothing unless it knocks out or adds to a shape.
        if (src[n - 1] <= 0.0f && !row.knockout && row.shape == nullptr) continue;
        uint8_t* pixel = row.pixels + size_t(i) * bytes;
        codec.loadSurface(pixel, dst);
        if (keepInks != 0) std::copy(dst, dst + n, before);
        if (!row.knockout) {
            render::blend::compositePixel(mode, layout, dst, src);
            if (row.alpha) row.alpha[i] += src[n - 1] - row.alpha[i] * src[n - 1];
        } else if (row.backdrop == nullptr) {
            // Over a transparent initial backdrop (an isolated knockout group) every mode gives
            // the element itself, q = α / f, so the lerp below is r = src + (1 − f)·prev.
            for (uint32_t c = 0; c < n; ++c)
                dst[c] = src[c] + (1.0f - f) * dst[c];
            if (row.alpha) row.alpha[i] = src[n - 1] + (1.0f - f) * row.alpha[i];
        } else {
            // The element without its shape, q = α / f, over the initial backdrop (§11.4.6),
            // then lerped in by the shape: r = (1 − f)·prev + f·(q over backdrop).
            const float inv = 1.0f / f;
            for (uint32_t c = 0; c < n; ++c)
                unshaped[c] = std::min(1.0f, src[c] * inv);
            if (row.backdrop)
                codec.loadSurface(row.backdrop + size_t(i) * bytes, knocked);
            else
                std::fill(knocked, knocked + n, 0.0f);
            render::blend::compositePixel(mode, layout, knocked, unshaped);
            for (uint32_t c = 0; c < n; ++c)
                dst[c] += f * (knocked[c] - dst[c]);
            if (row.alpha) row.alpha[i] += f * (unshaped[n - 1] - row.alpha[i]);
        }
        if (row.shape) row.shape[i] += f - row.shape[i] * f;
        // A kept channel keeps its stored ink Y = P + (1 − α) as the alpha changes.
        for (uint64_t keep = keepInks; keep != 0; keep &= keep - 1) {
            const int c = __builtin_ctzll(keep);
            if (uint32_t(c) + 1 < n) dst[c] = before[c] + dst[n - 1] - before[n - 1];
        }
        codec.storeSurface(dst, pixel);
    }
}

namespace {

using dl::BlendMode;

/// composite.h's div255 on the non-negative products here.
inline int32_t div255(int32_t x) { return int32_t(render::div255(uint32_t(x))); }

/// T = A·Ad·B(cb, cs) in units of 1/255² for premultiplied bytes S, D with alphas A, Ad
/// (cb = D / Ad, cs = S / A), for the modes of hasIntegerBlend (§11.3.5.2, Table 136).
template <BlendMode M> inline int32_t blendTerm(int32_t s, int32_t d, int32_t a, int32_t ad) {
    if constexpr (M == BlendMode::kNormal) return ad * s;
    if constexpr (M == BlendMode::kMultiply) return s * d;
    if constexpr (M == BlendMode::kScreen) return a * d + ad * s - s * d;
    if constexpr (M == BlendMode::kDarken) return std::min(a * d, ad * s);
    if constexpr (M == BlendMode::kLighten) return std::max(a * d, ad * s);
    if constexpr (M == BlendMode::kDifference) return std::abs(a * d - ad * s);
    if constexpr (M == BlendMode::kExclusion) return a * d + ad * s - 2 * s * d;
    if constexpr (M == BlendMode::kHardLight) {
        // cs <= 1/2: Multiply(cb, 2cs); else Screen(cb, 2cs − 1), where
        // A·Ad·(2cs − 1) = Ad·(2S − A).
        if (2 * s <= a) return 2 * s * d;
        const int32_t x = 2 * s - a;
        return a * d + ad * x - d * x;
    }
    // Overlay is HardLight with backdrop and source swapped (Table 136).
    if constexpr (M == BlendMode::kOverlay) return blendTerm<BlendMode::kHardLight>(d, s, ad, a);
    return 0;
}

/// The channel count of a pixel: `Channels` when fixed at compile time, else `n`.
template <uint32_t Channels> inline uint32_t channelCount(uint32_t n) {
    return render::detail::ChannelCount<int(Channels)>(n).value();
}

/// The premultiplied source `s` (colors, alpha a = s[colors]) blended into the surface pixel
/// `dst`: R = ((255 − A)·D + (255 − Ad)·S + T) / 255 with T = blendTerm, αr = A ∪ Ad.
template <BlendMode M, bool NChannel, uint32_t Channels>
inline void blendPixel8(render::blend::ChannelLayout layout, uint32_t n, uint8_t* dst,
                        const int32_t* s) {
    n = channelCount<Channels>(n);
    const uint32_t colors = n - 1;
    const bool spotsBlend = render::blend::appliesToSpots(M);
    const int32_t a = s[colors], ad = dst[colors];
    const int32_t ra = a + ad - div255(a * ad);
    for (uint32_t c = 0; c < colors; ++c) {
        // Surface form to premultiplied: NChannel stores Y = P + (1 − α).
        const int32_t d = NChannel ? std::max(0, int32_t(dst[c]) - (255 - ad)) : dst[c];
        const int32_t t = c < layout.process || spotsBlend
                              ? blendTerm<M>(s[c], d, a, ad)
                              : blendTerm<BlendMode::kNormal>(s[c], d, a, ad);
        const int32_t sum = std::clamp((255 - a) * d + (255 - ad) * s[c] + t, 0, 255 * 255);
        const int32_t r = std::min(div255(sum), ra);
        dst[c] = uint8_t(NChannel ? r + (255 - ra) : r);
    }
    dst[colors] = uint8_t(ra);
}

/// Multiply in NChannel's surface form, where it is a product. A surface byte is the
/// premultiplied additive value over white, Y = P + (1 − α); put S = Ys − (1 − A) and
/// D = Yd − (1 − Ad) into R = (1 − A)·D + (1 − Ad)·S + S·D (§11.3.5.2's Multiply term S·D) and
/// Yr = R + (1 − αr), with (1 − αr) = (1 − A)(1 − Ad): every other term cancels and Yr = Ys·Yd.
/// Multiply applies to spots too (blend::appliesToSpots), so every ink byte takes it; alpha is
/// the union. The layer's premultiplied ink is scaled by the opacity as layerRow8 does.
/// Yr >= 1 − αr holds after rounding (div255 is monotonic and has no ties), so the result is
/// valid premultiplied ink.
template <uint32_t Channels>
void multiplyLayerRow8(uint32_t n, uint8_t* dst, const uint8_t* layer, uint32_t count,
                       int32_t uniform, const uint8_t* cover) {
    static_assert(render::blend::appliesToSpots(BlendMode::kMultiply));
    n = channelCount<Channels>(n);
    const uint32_t colors = n - 1;
    for (uint32_t i = 0; i < count; ++i, dst += n, layer += n) {
        const int32_t opacity = cover != nullptr ? cover[i] : uniform;
        const int32_t alphaL = layer[colors], a = div255(alphaL * opacity);
        if (a == 0) continue; // the isolated group painted nothing here
        for (uint32_t c = 0; c < colors; ++c) {
            const int32_t p = std::max(0, int32_t(layer[c]) - (255 - alphaL));
            const int32_t ys = div255(p * opacity) + 255 - a;
            dst[c] = uint8_t(div255(ys * dst[c]));
        }
        const int32_t ad = dst[colors];
        dst[colors] = uint8_t(a + ad - div255(a * ad));
    }
}

/// The layer compositor's scalar loop: `count` layer pixels (surface form) over `dst`, each
/// scaled by `uniform`, or by its own `cover` byte where `cover` is not null (a paint's shape).
template <BlendMode M, bool NChannel, uint32_t Channels>
void layerRow8(const render::blend::ChannelLayout layout, uint32_t n, uint8_t* dst,
               const uint8_t* layer, uint32_t count, int32_t uniform, const uint8_t* cover) {
    if constexpr (NChannel && M == BlendMode::kMultiply)
        return multiplyLayerRow8<Channels>(n, dst, layer, count, uniform, cover);
    n = channelCount<Channels>(n);
    const uint32_t colors = n - 1;
    int32_t s[Channels != 0 ? Channels : 64];
    for (uint32_t i = 0; i < count; ++i, dst += n, layer += n) {
        const int32_t opacity = cover != nullptr ? cover[i] : uniform;
        const int32_t alphaL = layer[colors];
        s[colors] = div255(alphaL * opacity);
        // Every premultiplied component is at most its alpha: where the scaled alpha is 0 the
        // source is, and an isolated group adds nothing where it painted nothing.
        if (s[colors] == 0) continue;
        for (uint32_t c = 0; c < colors; ++c) {
            const int32_t p = NChannel ? std::max(0, int32_t(layer[c]) - (255 - alphaL)) : layer[c];
            s[c] = div255(p * opacity);
        }
        blendPixel8<M, NChannel, Channels>(layout, n, dst, s);
    }
}

#if defined(__AVX2__)
using render::detail::div255x16;

/// blendTerm on sixteen 16-bit lanes (four RGBA pixels). The arithmetic wraps modulo 2^16
/// where a partial sum may exceed it; the sum the caller forms is at most 255² for valid
/// premultiplied pixels, so it comes out exact.
template <BlendMode M> inline __m256i blendTermX16(__m256i s, __m256i d, __m256i a, __m256i ad) {
    const __m256i sd = _mm256_mullo_epi16(s, d);
    const __m256i ads = _mm256_mullo_epi16(ad, s), ad_ = _mm256_mullo_epi16(a, d);
    if constexpr (M == BlendMode::kNormal) return ads;
    if constexpr (M == BlendMode::kMultiply) return sd;
    if constexpr (M == BlendMode::kScreen) return _mm256_sub_epi16(_mm256_add_epi16(ad_, ads), sd);
    if constexpr (M == BlendMode::kDarken) return _mm256_min_epu16(ad_, ads);
    if constexpr (M == BlendMode::kLighten) return _mm256_max_epu16(ad_, ads);
    if constexpr (M == BlendMode::kDifference)
        return _mm256_sub_epi16(_mm256_max_epu16(ad_, ads), _mm256_min_epu16(ad_, ads));
    if constexpr (M == BlendMode::kExclusion)
        return _mm256_sub_epi16(_mm256_add_epi16(ad_, ads), _mm256_add_epi16(sd, sd));
    if constexpr (M == BlendMode::kHardLight) {
        const __m256i s2 = _mm256_add_epi16(s, s);
        const __m256i x = _mm256_sub_epi16(s2, a);
        const __m256i screen = _mm256_sub_epi16(_mm256_add_epi16(ad_, _mm256_mullo_epi16(ad, x)),
                                                _mm256_mullo_epi16(d, x));
        const __m256i multiply = _mm256_add_epi16(sd, sd);
        return _mm256_blendv_epi8(
            screen, multiply, _mm256_cmpgt_epi16(_mm256_add_epi16(a, _mm256_set1_epi16(1)), s2));
    }
    // Overlay is HardLight with backdrop and source swapped (Table 136).
    if constexpr (M == BlendMode::kOverlay) return blendTermX16<BlendMode::kHardLight>(d, s, ad, a);
    return _mm256_setzero_si256();
}

/// Four RGBA pixels in 16-bit lanes: the layer's (scaled by opacity) over the surface's.
template <BlendMode M> inline __m256i layerX16(__m256i layer, __m256i d, __m256i opacity) {
    // Each pixel's alpha (word 3 of 4) into all four of its words.
    const __m256i spread = _mm256_setr_epi8(6, 7, 6, 7, 6, 7, 6, 7, 14, 15, 14, 15, 14, 15, 14, 15,
                                            6, 7, 6, 7, 6, 7, 6, 7, 14, 15, 14, 15, 14, 15, 14, 15);
    const __m256i k255 = _mm256_set1_epi16(255);
    const __m256i s = div255x16(_mm256_mullo_epi16(layer, opacity));
    const __m256i a = _mm256_shuffle_epi8(s, spread);
    const __m256i ad = _mm256_shuffle_epi8(d, spread);
    // The alpha words take Normal's term, A·Ad, so that they come out as the union.
    const __m256i alphaWords = _mm256_set1_epi64x(int64_t(0xFFFF000000000000ull));
    const __m256i t =
        _mm256_blendv_epi8(blendTermX16<M>(s, d, a, ad), _mm256_mullo_epi16(ad, s), alphaWords);
    const __m256i sum =
        _mm256_add_epi16(_mm256_add_epi16(_mm256_mullo_epi16(_mm256_sub_epi16(k255, a), d),
                                          _mm256_mullo_epi16(_mm256_sub_epi16(k255, ad), s)),
                         t);
    const __m256i r = div255x16(sum);
    return _mm256_min_epu16(r, _mm256_shuffle_epi8(r, spread));
}

/// layerRow8 for RGBA, eight pixels at a time, the last ones (fewer than eight) one at a time:
/// the same bytes, the whole row. `Solid`: `layer` is eight pixels of one color (solidChunk's),
/// used for every eight. `Covered`: each pixel scaled by its cover byte, as layerRow8's `cover`.
template <BlendMode M, bool Solid, bool Covered>
void layerRowRgbaAvx2Loop(uint8_t* dst, const uint8_t* layer, uint32_t count, int32_t opacity,
                          const uint8_t* cover) {
    const __m256i uniform = _mm256_set1_epi16(int16_t(opacity));
    const __m256i alphaBytes = _mm256_set1_epi32(int32_t(0xFF000000u));
    // Eight cover bytes to the words of pixels 0–3 and of pixels 4–7.
    const __m128i lowPixels = _mm_setr_epi8(0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3);
    const __m128i highPixels = _mm_setr_epi8(4, 4, 4, 4, 5, 5, 5, 5, 6, 6, 6, 6, 7, 7, 7, 7);
    // A solid layer is loaded once, before any store (see forEachChunk).
    const __m256i solid = Solid ? _mm256_loadu_si256(reinterpret_cast<const __m256i*>(layer))
                                : _mm256_setzero_si256();
    // Eight layer pixels l over eight surface pixels d, each scaled by its cover byte (or the
    // opacity): the new surface pixels.
    auto eight = [&](__m256i l, __m256i d, const uint8_t* covers) {
        __m256i oLow = uniform, oHigh = uniform;
        if constexpr (Covered) {
            const __m128i c = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(covers));
            oLow = _mm256_cvtepu8_epi16(_mm_shuffle_epi8(c, lowPixels));
            oHigh = _mm256_cvtepu8_epi16(_mm_shuffle_epi8(c, highPixels));
        }
        const __m256i lo = layerX16<M>(_mm256_cvtepu8_epi16(_mm256_castsi256_si128(l)),
                                       _mm256_cvtepu8_epi16(_mm256_castsi256_si128(d)), oLow);
        const __m256i hi = layerX16<M>(_mm256_cvtepu8_epi16(_mm256_extracti128_si256(l, 1)),
                                       _mm256_cvtepu8_epi16(_mm256_extracti128_si256(d, 1)), oHigh);
        return _mm256_permute4x64_epi64(_mm256_packus_epi16(lo, hi), 0xD8);
    };
    uint32_t i = 0;
    for (; i + 8 <= count; i += 8) {
        const __m256i l =
            Solid ? solid : _mm256_loadu_si256(reinterpret_cast<const __m256i*>(layer + 4 * i));
        if (!Solid && _mm256_testz_si256(l, alphaBytes)) continue; // nothing painted here
        __m256i* out = reinterpret_cast<__m256i*>(dst + 4 * i);
        _mm256_storeu_si256(out, eight(l, _mm256_loadu_si256(out), Covered ? cover + i : nullptr));
    }
    if (i == count) return;
    // The last pixels (fewer than eight) in the scalar loop: masked stores are microcoded on
    // some CPUs (AMD), and slower than a few pixels done one at a time. A solid layer's eight
    // pixels serve them all.
    render::blend::ChannelLayout layout;
    layout.colors = 3;
    layout.process = 3;
    layerRow8<M, false, 4>(layout, 4, dst + 4 * i, layer + (Solid ? 0 : 4 * i), count - i, opacity,
                           Covered ? cover + i : nullptr);
}

/// layerRowRgbaAvx2Loop with or without covers, the choice made once per row.
template <BlendMode M, bool Solid = false>
void layerRowRgbaAvx2(uint8_t* dst, const uint8_t* layer, uint32_t count, int32_t opacity,
                      const uint8_t* cover) {
    if (cover != nullptr)
        return layerRowRgbaAvx2Loop<M, Solid, true>(dst, layer, count, opacity, cover);
    layerRowRgbaAvx2Loop<M, Solid, false>(dst, layer, count, opacity, nullptr);
}

/// NChannel8 pixels of n bytes (2 <= n <= 16) taken sixteen bytes at a time: the floor(16 / n)
/// whole pixels a 16-byte chunk holds, the rest of its bytes (the next pixel's first ones) left
/// as they are. Per byte: where its pixel's alpha is, whether it is that alpha, and whether it
/// takes the mode's term (a process ink, or any ink when the mode applies to spots) or Normal's.
/// The row loops take it by value: a local copy, which their stores through uint8_t pointers
/// cannot alias, keeps the tables in registers (by reference, every chunk reloaded them).
struct NChannelChunks {
    NChannelChunks(uint32_t n, uint32_t process, bool spotsBlend)
        : pixels(16 / n), bytes(pixels * n) {
        alignas(16) uint8_t alphaIndex[16], isAlpha[16], unused[16], pixelIndex[16];
        alignas(16) uint16_t modeTerm[16];
        for (uint32_t b = 0; b < 16; ++b) {
            const uint32_t c = b % n;
            alphaIndex[b] = b < bytes ? uint8_t(b - c + n - 1) : 0x80; // 0x80: pshufb gives 0
            pixelIndex[b] = b < bytes ? uint8_t(b / n) : 0x80;
            isAlpha[b] = b < bytes && c == n - 1 ? 0xFF : 0;
            unused[b] = b < bytes ? 0 : 0xFF;
            modeTerm[b] = b < bytes && c + 1 < n && (c < process || spotsBlend) ? 0xFFFF : 0;
        }
        alpha = _mm_load_si128(reinterpret_cast<const __m128i*>(alphaIndex));
        alphaBytes = _mm_load_si128(reinterpret_cast<const __m128i*>(isAlpha));
        unusedBytes = _mm_load_si128(reinterpret_cast<const __m128i*>(unused));
        pixelOf = _mm_load_si128(reinterpret_cast<const __m128i*>(pixelIndex));
        modeWords = _mm256_load_si256(reinterpret_cast<const __m256i*>(modeTerm));
    }
    uint32_t pixels, bytes;
    __m128i alpha, alphaBytes, unusedBytes;
    __m128i pixelOf; ///< each byte's pixel in the chunk: a pixel's cover byte to its bytes
    __m256i modeWords;
};

/// The chunk tables of a layout, built once per (channels, spotsBlend) for the CMYK process
/// inks, which every NChannel layout has; `process` other than 4 builds them anew.
template <typename F> void withChunks(uint32_t n, uint32_t process, bool spotsBlend, F&& f) {
    static const auto kTables = [] {
        std::vector<NChannelChunks> tables;
        for (uint32_t channels = 0; channels <= 16; ++channels)
            for (const bool spots : {false, true})
                tables.emplace_back(std::max(channels, 2u), 4, spots);
        return tables;
    }();
    if (process == 4) return f(kTables[n * 2 + (spotsBlend ? 1 : 0)]);
    f(NChannelChunks(n, process, spotsBlend));
}

/// One pixel of `n` bytes repeated over `out` (32 bytes) as the vector loops' solid layer: the
/// whole pixels one 16-byte NChannel chunk holds (the rest zero), or eight RGBA pixels (n = 4).
template <uint32_t Channels = 0> void solidChunk(const uint8_t* pixel, uint32_t n, uint8_t* out) {
    const uint32_t size = channelCount<Channels>(n);
    const uint32_t bytes = size == 4 ? 32 : 16;
    std::memset(out, 0, bytes);
    for (uint32_t b = 0; b + size <= bytes; b += size) // fixed-size moves when Channels is
        std::memcpy(out + b, pixel, size);
}

/// Surface form Y → premultiplied P = max(0, Y − (255 − α)) per ink byte; alpha bytes as they are.
inline __m128i premultipliedBytes(__m128i y, __m128i alpha, const NChannelChunks& k) {
    return _mm_subs_epu8(y,
                         _mm_andnot_si128(k.alphaBytes, _mm_xor_si128(alpha, _mm_set1_epi8(-1))));
}
/// premultipliedBytes of two chunks, one per 128-bit lane (`alphaBytes`: k.alphaBytes in both).
inline __m256i premultipliedBytes(__m256i y, __m256i alpha, __m256i alphaBytes) {
    return _mm256_subs_epu8(
        y, _mm256_andnot_si256(alphaBytes, _mm256_xor_si256(alpha, _mm256_set1_epi8(-1))));
}

/// Runs `chunk(l, aL, y, o)` over a row's 16-byte chunks: l the source's bytes, aL each byte's
/// pixel alpha, y the destination's, o the opacity of each byte's pixel in 16-bit lanes
/// (`uniform`, or with `Covered` the pixel's cover byte); it returns the destination's new
/// bytes. Chunks where the source painted nothing are skipped, unless `Solid` (a knockout
/// element paints even where it is transparent). Each chunk's destination is loaded before the
/// previous chunk is stored, which overlaps it by the bytes past the whole pixels: a load after
/// an overlapping store waits for that store to land (it cannot be forwarded).
/// - `Solid`: `src` is one chunk, the whole pixels of one color (solidChunk's), for every chunk.
/// - `Channels`: n when fixed at compile time (the tail's copies are fixed-size moves), else 0.
/// - `PadTail`: the last pixels (fewer than 16 bytes) go as one chunk through a copy padded with
///   transparent source pixels; else they are left to the caller.
/// Returns the pixels done.
template <bool Solid, uint32_t Channels, bool Covered, bool PadTail, typename F>
uint32_t forEachChunkLoop(const NChannelChunks& k, uint32_t n, uint8_t* dst, const uint8_t* src,
                          uint32_t count, int32_t uniform, const uint8_t* cover, F&& chunk) {
    n = channelCount<Channels>(n);
    const size_t end = size_t(count) * n;
    const __m256i same = _mm256_set1_epi16(int16_t(uniform));
    // The chunk's cover bytes (at most 8 pixels: n >= 2), read whole where 8 are there.
    auto opacity = [&](uint32_t i) {
        if constexpr (!Covered) return same;
        __m128i c;
        if (i + 8 <= count) {
            c = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(cover + i));
        } else {
            uint8_t last[8] = {};
            for (uint32_t p = i; p < count; ++p)
                last[p - i] = cover[p];
            c = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(last));
        }
        return _mm256_cvtepu8_epi16(_mm_shuffle_epi8(c, k.pixelOf));
    };
    auto at = [](uint8_t* p, size_t offset) { return reinterpret_cast<__m128i*>(p + offset); };
    auto from = [](const uint8_t* p, size_t offset) {
        return reinterpret_cast<const __m128i*>(p + offset);
    };
    size_t done = 0;
    uint32_t pixel = 0;
    // A solid chunk is loaded once, before any store: what the chunk computes from it alone
    // (with a uniform opacity) is then computed once, out of the loop.
    const __m128i solid = Solid ? _mm_loadu_si128(from(src, 0)) : _mm_setzero_si128();
    if (end >= 16) {
        __m128i y = _mm_loadu_si128(at(dst, 0));
        for (size_t offset = 0;; offset += k.bytes, pixel += k.pixels) {
            const bool more = offset + k.bytes + 16 <= end;
            const __m128i next = more ? _mm_loadu_si128(at(dst, offset + k.bytes)) : y;
            const __m128i l = Solid ? solid : _mm_loadu_si128(from(src, offset));
            const __m128i aL = _mm_shuffle_epi8(l, k.alpha);
            if (Solid || !_mm_testz_si128(aL, aL))
                _mm_storeu_si128(at(dst, offset), chunk(l, aL, y, opacity(pixel)));
            if (!more) {
                done = offset + k.bytes;
                pixel += k.pixels;
                break;
            }
            y = next;
        }
    }
    // Fewer than 16 bytes are left: at most floor(15 / n) pixels, which one chunk holds.
    const size_t rest = end - done;
    if (rest == 0 || !PadTail) return pixel;
    alignas(16) uint8_t d[16] = {}, l[16] = {};
    for (size_t b = 0; b < rest; b += n) { // a pixel at a time: fixed-size moves
        std::memcpy(d + b, dst + done + b, n);
        std::memcpy(l + b, src + (Solid ? 0 : done) + b, n);
    }
    const __m128i lv = _mm_load_si128(from(l, 0));
    const __m128i aL = _mm_shuffle_epi8(lv, k.alpha);
    if (!Solid && _mm_testz_si128(aL, aL)) return count;
    _mm_store_si128(at(d, 0), chunk(lv, aL, _mm_load_si128(at(d, 0)), opacity(pixel)));
    for (size_t b = 0; b < rest; b += n)
        std::memcpy(dst + done + b, d + b, n);
    return count;
}

/// forEachChunkLoop with or without covers (`cover` null or not), the choice made once per row.
/// `PadTail` false leaves the last pixels to the caller's scalar loop: cheaper than a padded
/// chunk, whose byte copies stall on store forwarding, where the row is long or the math is.
template <bool Solid = false, uint32_t Channels = 0, bool PadTail = true, typename F>
uint32_t forEachChunk(const NChannelChunks& k, uint32_t n, uint8_t* dst, const uint8_t* src,
                      uint32_t count, int32_t uniform, const uint8_t* cover, F&& chunk) {
    if (cover != nullptr)
        return forEachChunkLoop<Solid, Channels, true, PadTail>(k, n, dst, src, count, uniform,
                                                                cover, chunk);
    return forEachChunkLoop<Solid, Channels, false, PadTail>(k, n, dst, src, count, uniform,
                                                             nullptr, chunk);
}

/// A chunk's new bytes from 16-bit `result` lanes: the destination `y` stays where the source's
/// scaled alpha `a` is 0 (it painted nothing there) and past the whole pixels.
inline __m128i packKeeping(__m256i result, __m256i a, __m128i y, const NChannelChunks& k) {
    const __m128i packed =
        _mm_packus_epi16(_mm256_castsi256_si128(result), _mm256_extracti128_si256(result, 1));
    const __m256i transparent = _mm256_cmpeq_epi16(a, _mm256_setzero_si256());
    const __m128i keep =
        _mm_or_si128(k.unusedBytes, _mm_packs_epi16(_mm256_castsi256_si128(transparent),
                                                    _mm256_extracti128_si256(transparent, 1)));
    return _mm_blendv_epi8(packed, y, keep);
}

/// layerRow8 for NChannel8 (n <= 16), a 16-byte chunk at a time: the same bytes as the scalar
/// loop, the whole row. `Solid`: forEachChunk's (`layer` is one chunk of one color); `cover`:
/// as layerRow8's.
template <BlendMode M, bool Solid = false, uint32_t Channels = 0>
void layerRowNChannelAvx2(NChannelChunks k, uint32_t n, uint8_t* dst, const uint8_t* layer,
                          uint32_t count, int32_t opacity, const uint8_t* cover) {
    const __m256i k255 = _mm256_set1_epi16(255);
    if constexpr (M == BlendMode::kMultiply) // multiplyLayerRow8: Yr = Ys·Yd, alpha the union
        return (void)forEachChunk<Solid, Channels>(
            k, n, dst, layer, count, opacity, cover,
            [&](__m128i l, __m128i aL, __m128i y, __m256i o) {
                const __m256i a = div255x16(_mm256_mullo_epi16(_mm256_cvtepu8_epi16(aL), o));
                const __m256i s = div255x16(
                    _mm256_mullo_epi16(_mm256_cvtepu8_epi16(premultipliedBytes(l, aL, k)), o));
                const __m256i ys = _mm256_add_epi16(s, _mm256_sub_epi16(k255, a));
                const __m256i yd = _mm256_cvtepu8_epi16(y);
                const __m256i ad = _mm256_cvtepu8_epi16(_mm_shuffle_epi8(y, k.alpha));
                const __m256i ra =
                    _mm256_sub_epi16(_mm256_add_epi16(a, ad), div255x16(_mm256_mullo_epi16(a, ad)));
                const __m256i result = _mm256_blendv_epi8(div255x16(_mm256_mullo_epi16(ys, yd)), ra,
                                                          _mm256_cvtepi8_epi16(k.alphaBytes));
                return packKeeping(result, a, y, k);
            });
    return (void)forEachChunk<Solid, Channels>(
        k, n, dst, layer, count, opacity, cover, [&](__m128i l, __m128i aL, __m128i y, __m256i o) {
            const __m128i ad8 = _mm_shuffle_epi8(y, k.alpha);
            const __m256i s = div255x16(
                _mm256_mullo_epi16(_mm256_cvtepu8_epi16(premultipliedBytes(l, aL, k)), o));
            const __m256i d = _mm256_cvtepu8_epi16(premultipliedBytes(y, ad8, k));
            const __m256i a = div255x16(_mm256_mullo_epi16(_mm256_cvtepu8_epi16(aL), o));
            const __m256i ad = _mm256_cvtepu8_epi16(ad8);
            const __m256i t = _mm256_blendv_epi8(_mm256_mullo_epi16(ad, s),
                                                 blendTermX16<M>(s, d, a, ad), k.modeWords);
            const __m256i sum = _mm256_add_epi16(
                _mm256_add_epi16(_mm256_mullo_epi16(_mm256_sub_epi16(k255, a), d),
                                 _mm256_mullo_epi16(_mm256_sub_epi16(k255, ad), s)),
                t);
            const __m256i ra =
                _mm256_sub_epi16(_mm256_add_epi16(a, ad), div255x16(_mm256_mullo_epi16(a, ad)));
            const __m256i r = _mm256_min_epu16(div255x16(sum), ra);
            // Back to surface form: inks r + (255 − αr), alpha αr.
            const __m256i offset =
                _mm256_andnot_si256(_mm256_cvtepi8_epi16(k.alphaBytes), _mm256_sub_epi16(k255, ra));
            return packKeeping(_mm256_add_epi16(r, offset), a, y, k);
        });
}

/// Multiply of an NChannel8 layer over a surface row as a product of bytes, 32 at a time: with
/// every alpha byte complemented (x' = 255 − x), multiplyLayerRow8 at opacity 255 is
/// r' = div255(s'·d') byte by byte. Inks are Yr = Ys·Yd already; for alpha,
/// 255 − div255((255 − A)(255 − Ad)) = A + Ad − div255(A·Ad) exactly (the integer terms do not
/// move the rounding), the union. So the bytes are multiplyLayerRow8's, and no byte needs
/// another's: no pixel alignment, any n. `src`: the layer's `count` pixels; or, where
/// `pattern` is not null, one pixel for all in this primed form (Ys, alpha 255 − A) as
/// primedPattern lays it out. A transparent layer is all 255 primed (Y = 255, 255 − 0):
/// r' = d', skipped.
void multiplyBytesAvx2(uint8_t* dst, const uint8_t* src, const uint8_t* pattern, uint32_t n,
                       uint32_t count) {
    // Per byte, whether it is an alpha byte: n-periodic, read from the phase a 32-byte block
    // starts at, built once per n.
    struct Periodic {
        alignas(32) uint8_t bytes[32 + 64];
    };
    static const auto kAlphaMasks = [] {
        std::vector<Periodic> masks(65);
        for (uint32_t k = 1; k <= 64; ++k)
            for (uint32_t b = 0; b < 32 + k; ++b)
                masks[k].bytes[b] = b % k == k - 1 ? 0xFF : 0;
        return masks;
    }();
    const uint8_t* alphaMask = kAlphaMasks[n].bytes;
    const bool solid = pattern != nullptr;
    const size_t end = size_t(count) * n;
    const uint32_t step = 32 % n;
    const __m256i ones = _mm256_set1_epi8(-1);
    auto block = [&](uint8_t* to, const uint8_t* from, uint32_t phase) {
        const __m256i primed =
            _mm256_loadu_si256(reinterpret_cast<const __m256i*>(alphaMask + phase));
        const __m256i l =
            solid ? _mm256_loadu_si256(reinterpret_cast<const __m256i*>(pattern + phase))
                  : _mm256_xor_si256(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(from)),
                                     primed);
        if (!solid && _mm256_testc_si256(l, ones)) return; // the layer is empty here
        __m256i* out = reinterpret_cast<__m256i*>(to);
        const __m256i d = _mm256_xor_si256(_mm256_loadu_si256(out), primed);
        const __m256i lo =
            div255x16(_mm256_mullo_epi16(_mm256_cvtepu8_epi16(_mm256_castsi256_si128(l)),
                                         _mm256_cvtepu8_epi16(_mm256_castsi256_si128(d))));
        const __m256i hi =
            div255x16(_mm256_mullo_epi16(_mm256_cvtepu8_epi16(_mm256_extracti128_si256(l, 1)),
                                         _mm256_cvtepu8_epi16(_mm256_extracti128_si256(d, 1))));
        const __m256i r = _mm256_permute4x64_epi64(_mm256_packus_epi16(lo, hi), 0xD8);
        _mm256_storeu_si256(out, _mm256_xor_si256(r, primed));
    };
    size_t offset = 0;
    uint32_t phase = 0;
    for (; offset + 32 <= end; offset += 32) {
        block(dst + offset, src + offset, phase);
        phase += step;
        if (phase >= n) phase -= n;
    }
    if (offset == end) return;
    // The last bytes through a padded copy: transparent layer bytes (primed 255) after them.
    alignas(32) uint8_t d[32] = {}, l[32];
    const size_t rest = end - offset;
    for (size_t b = 0; b < 32; ++b)
        l[b] = b < rest && !solid ? src[offset + b] : uint8_t(alphaMask[phase + b] ? 0 : 255);
    for (size_t b = 0; b < rest; ++b)
        d[b] = dst[offset + b];
    block(d, l, phase);
    for (size_t b = 0; b < rest; ++b)
        dst[offset + b] = d[b];
}

/// knockoutRow8 for NChannel8 (n <= 16) and a solid color, a 16-byte chunk at a time: the same
/// bytes, the whole row. `chunk`: the color's whole pixels in source form, one chunk's worth.
/// With f each pixel's cover, r = s·f + (1 − f)·d in premultiplied form, αr likewise and each
/// ink at most αr; f = 0 leaves the pixel (r = d). Chunks are never skipped: a transparent
/// element still knocks out.
template <uint32_t Channels>
uint32_t knockoutRowNChannelAvx2(NChannelChunks k, uint32_t n, uint8_t* dst, const uint8_t* chunk,
                                 uint32_t count, const uint8_t* cover) {
    const __m256i k255 = _mm256_set1_epi16(255);
    return forEachChunk<true, Channels, false>(
        k, n, dst, chunk, count, 255, cover, [&](__m128i l, __m128i aL, __m128i y, __m256i o) {
            const __m128i ad8 = _mm_shuffle_epi8(y, k.alpha);
            const __m256i keep = _mm256_sub_epi16(k255, o);
            const __m256i d = _mm256_cvtepu8_epi16(premultipliedBytes(y, ad8, k));
            const __m256i t =
                _mm256_add_epi16(div255x16(_mm256_mullo_epi16(_mm256_cvtepu8_epi16(l), o)),
                                 div255x16(_mm256_mullo_epi16(d, keep)));
            const __m256i ra =
                _mm256_add_epi16(div255x16(_mm256_mullo_epi16(_mm256_cvtepu8_epi16(aL), o)),
                                 div255x16(_mm256_mullo_epi16(_mm256_cvtepu8_epi16(ad8), keep)));
            const __m256i r = _mm256_min_epu16(t, ra);
            // Back to surface form: inks r + (255 − αr), alpha αr.
            const __m256i offset =
                _mm256_andnot_si256(_mm256_cvtepi8_epi16(k.alphaBytes), _mm256_sub_epi16(k255, ra));
            const __m256i result = _mm256_add_epi16(r, offset);
            const __m128i packed = _mm_packus_epi16(_mm256_castsi256_si128(result),
                                                    _mm256_extracti128_si256(result, 1));
            return _mm_blendv_epi8(packed, y, k.unusedBytes);
        });
}

/// A solid layer pixel primed for multiplyBytesAvx2 (scaled by `opacity`: Ys per ink, 255 − A
/// for alpha), repeated over 32 + n bytes so that a block can start at any phase.
void primedPattern(const uint8_t* pixel, uint32_t n, int32_t opacity, uint8_t* out) {
    const int32_t alpha = pixel[n - 1], a = div255(alpha * opacity);
    for (uint32_t c = 0; c + 1 < n; ++c)
        out[c] =
            uint8_t(div255(std::max(0, int32_t(pixel[c]) - (255 - alpha)) * opacity) + 255 - a);
    out[n - 1] = uint8_t(255 - a);
    for (uint32_t b = n; b < 32 + n; ++b)
        out[b] = out[b - n];
}

/// compositeComplementedLayerN for NChannel8 (n <= 16), two 16-byte chunks a step: the same
/// bytes; returns the pixels done (the last few are the caller's).
uint32_t complementedLayerRowAvx2(NChannelChunks k, uint32_t n, uint8_t* dst, const uint8_t* src,
                                  uint32_t count, int32_t opacity) {
    const __m256i k255 = _mm256_set1_epi16(255), o = _mm256_set1_epi16(int16_t(opacity));
    // r = S·o + Y·(255 − α·o) on 16-bit words, with S = Y_layer − (255 − α) (alpha: S = α);
    // where the layer's alpha is 0 (and past the whole pixels) S = 0 and r = Y. `Full`:
    // opacity 255, where S·o / 255 = S and α·o / 255 = α exactly (div255 rounds), so two
    // products and their divisions drop out: the same bytes.
    auto words = [&]<bool Full>(__m256i s, __m256i a, __m256i y) {
        if constexpr (Full)
            return _mm256_add_epi16(s, div255x16(_mm256_mullo_epi16(y, _mm256_sub_epi16(k255, a))));
        const __m256i inverse = _mm256_sub_epi16(k255, div255x16(_mm256_mullo_epi16(a, o)));
        return _mm256_add_epi16(div255x16(_mm256_mullo_epi16(s, o)),
                                div255x16(_mm256_mullo_epi16(y, inverse)));
    };
    auto row = [&]<bool Full>() {
        // Two chunks a step, one in each 128-bit lane: the byte work (alpha spread, premultiply,
        // the test for an empty layer, the pack) is done once for both, and the words are
        // unpacked in lane instead of widened across lanes. Where one of the two is empty its
        // words come out as Y: no branch for it. The next pair's destination is loaded before
        // this pair is stored, as forEachChunkLoop does.
        const size_t end = size_t(count) * n, step = k.bytes;
        const __m256i alpha = _mm256_broadcastsi128_si256(k.alpha);
        const __m256i alphaBytes = _mm256_broadcastsi128_si256(k.alphaBytes);
        const __m256i zero = _mm256_setzero_si256();
        auto load2 = [&](const uint8_t* p) {
            return _mm256_loadu2_m128i(reinterpret_cast<const __m128i*>(p + step),
                                       reinterpret_cast<const __m128i*>(p));
        };
        size_t offset = 0;
        if (step + 16 <= end) {
            __m256i y = load2(dst);
            for (;;) {
                const bool more = offset + 3 * step + 16 <= end;
                const __m256i next = more ? load2(dst + offset + 2 * step) : y;
                const __m256i l = load2(src + offset);
                const __m256i aL = _mm256_shuffle_epi8(l, alpha);
                if (!_mm256_testz_si256(aL, aL)) {
                    const __m256i p = premultipliedBytes(l, aL, alphaBytes);
                    const __m256i lo = words.template operator()<Full>(
                        _mm256_unpacklo_epi8(p, zero), _mm256_unpacklo_epi8(aL, zero),
                        _mm256_unpacklo_epi8(y, zero));
                    const __m256i hi = words.template operator()<Full>(
                        _mm256_unpackhi_epi8(p, zero), _mm256_unpackhi_epi8(aL, zero),
                        _mm256_unpackhi_epi8(y, zero));
                    const __m256i r = _mm256_packus_epi16(lo, hi);
                    _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + offset),
                                     _mm256_castsi256_si128(r));
                    _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + offset + step),
                                     _mm256_extracti128_si256(r, 1));
                }
                offset += 2 * step;
                if (!more) break;
                y = next;
            }
        }
        // The last chunk or two, a chunk a step.
        const uint32_t pixels = uint32_t(offset / n);
        return pixels + forEachChunk<false, 0, false>(
                            k, n, dst + offset, src + offset, count - pixels, opacity, nullptr,
                            [&](__m128i l, __m128i aL, __m128i y, __m256i) {
                                const __m256i r = words.template operator()<Full>(
                                    _mm256_cvtepu8_epi16(premultipliedBytes(l, aL, k)),
                                    _mm256_cvtepu8_epi16(aL), _mm256_cvtepu8_epi16(y));
                                return _mm_packus_epi16(_mm256_castsi256_si128(r),
                                                        _mm256_extracti128_si256(r, 1));
                            });
    };
    return opacity == 255 ? row.template operator()<true>() : row.template operator()<false>();
}
#endif

/// `count` source-form pixels (premultiplied; NChannel the premultiplied complement) as
/// surface-form ones at `out`, a layer for the layer compositor: NChannel stores Y = P + (1 − α).
/// Scaled by a cover byte f there (div255 of each sample by f), a layer pixel is the source
/// pixel scaled by f, as a paint's compositing takes it.
void surfaceFromSource8(const PixelCodec& codec, const uint8_t* src, uint32_t count, uint8_t* out) {
    const uint32_t n = codec.channels();
    if (!codec.nchannel()) {
        std::memcpy(out, src, size_t(count) * n);
        return;
    }
    for (uint32_t i = 0; i < count; ++i, src += n, out += n) {
        const uint8_t offset = uint8_t(255 - src[n - 1]);
        for (uint32_t c = 0; c + 1 < n; ++c)
            out[c] = uint8_t(src[c] + offset);
        out[n - 1] = src[n - 1];
    }
}

/// The element of an isolated knockout group over what earlier elements left, lerped by its
/// shape f (§11.4.6 over a transparent initial backdrop, whatever the mode): r = s·f + (1 − f)·r.
template <bool NChannel, uint32_t Channels>
void knockoutRow8(uint32_t n, uint8_t* dst, const uint8_t* src, size_t srcStep,
                  const uint8_t* cover, uint32_t count) {
    n = channelCount<Channels>(n);
    if constexpr (!NChannel) {
        // RGBA: both terms scale every channel by one factor, so they go two channels to a
        // 32-bit word (composite.h's scalePacked, div255's rounding), and the sum needs no clamp:
        // each scaled color stays at most its scaled alpha.
        // f = 0 leaves the pixel as it was (d·255 / 255 = d): no branch, so the loop vectorizes.
        auto lerp = [&](uint32_t s, uint32_t f, uint8_t* d) {
            render::detail::storePixel(
                d, render::detail::scalePacked(s, f) +
                       render::detail::scalePacked(render::detail::loadPixel(d), 255 - f));
        };
        if (srcStep == 0) {
            const uint32_t color = render::detail::loadPixel(src);
            for (uint32_t i = 0; i < count; ++i)
                lerp(color, cover[i], dst + 4 * i);
        } else {
            for (uint32_t i = 0; i < count; ++i)
                lerp(render::detail::loadPixel(src + i * srcStep), cover[i], dst + 4 * i);
        }
        return;
    }
    // NChannel: the surface stores Y = P + (1 − α), so the lerp goes through P.
    const uint32_t colors = n - 1;
    int32_t r[Channels != 0 ? Channels : 64];
    for (uint32_t i = 0; i < count; ++i, dst += n, src += srcStep) {
        const int32_t f = cover[i];
        if (f == 0) continue;
        const int32_t ad = dst[colors], keep = 255 - f;
        const int32_t ra = div255(src[colors] * f) + div255(ad * keep);
        for (uint32_t c = 0; c < colors; ++c) {
            const int32_t d = std::max(0, int32_t(dst[c]) - (255 - ad));
            r[c] = std::min(div255(src[c] * f) + div255(d * keep), ra);
        }
        for (uint32_t c = 0; c < colors; ++c)
            dst[c] = uint8_t(r[c] + (255 - ra));
        dst[colors] = uint8_t(ra);
    }
}

/// Calls f.template operator()<NChannel, Channels>() for the codec's layout.
template <typename F> void withLayout8(const PixelCodec& codec, F&& f) {
    if (!codec.nchannel()) return f.template operator()<false, 4>();
    withChannelCount(codec.channels(), [&]<uint32_t N>() { f.template operator()<true, N>(); });
}

/// Calls f.template operator()<M>() for a mode of hasIntegerBlend.
template <typename F> void withIntegerMode(dl::BlendMode mode, F&& f) {
    switch (mode) {
    case BlendMode::kNormal: return f.template operator()<BlendMode::kNormal>();
    case BlendMode::kMultiply: return f.template operator()<BlendMode::kMultiply>();
    case BlendMode::kScreen: return f.template operator()<BlendMode::kScreen>();
    case BlendMode::kOverlay: return f.template operator()<BlendMode::kOverlay>();
    case BlendMode::kDarken: return f.template operator()<BlendMode::kDarken>();
    case BlendMode::kLighten: return f.template operator()<BlendMode::kLighten>();
    case BlendMode::kHardLight: return f.template operator()<BlendMode::kHardLight>();
    case BlendMode::kDifference: return f.template operator()<BlendMode::kDifference>();
    case BlendMode::kExclusion: return f.template operator()<BlendMode::kExclusion>();
    default: TESSERA_CHECK(false); // precondition: hasIntegerBlend(mode)
    }
}

} // namespace

bool hasIntegerBlend(dl::BlendMode mode) {
    switch (mode) {
    case BlendMode::kNormal:
    case BlendMode::kMultiply:
    case BlendMode::kScreen:
    case BlendMode::kOverlay:
    case BlendMode::kDarken:
    case BlendMode::kLighten:
    case BlendMode::kHardLight:
    case BlendMode::kDifference:
    case BlendMode::kExclusion: return true;
    default: return false;
    }
}

namespace {

/// layerRow8 with every layer pixel `pixel`: over a row of it, a stretch at a time. Not inlined:
/// its 16 KiB row would make every caller's frame probe and touch four pages of stack.
template <BlendMode M, bool NChannel, uint32_t Channels>
[[gnu::noinline]] void solidLayerRow8(const PixelCodec& codec, uint8_t* dst, const uint8_t* pixel,
                                      uint32_t count, int32_t opacity, const uint8_t* cover) {
    constexpr uint32_t kStretch = 256;
    alignas(32) uint8_t row[kStretch * 64];
    const uint32_t n = codec.pixelBytes();
    render::detail::fillPixels(row, pixel, n, std::min(kStretch, count));
    for (uint32_t done = 0; done < count; done += kStretch)
        layerRow8<M, NChannel, Channels>(codec.layout(), codec.channels(), dst + size_t(done) * n,
                                         row, std::min(kStretch, count - done), opacity,
                                         cover != nullptr ? cover + done : nullptr);
}

/// The layer compositor behind every integer caller: `count` layer pixels (surface form), or
/// with `solid` the one pixel `layer` for all of them, over `dst`, each scaled by `opacity`, or
/// by its own `cover` byte where `cover` is not null (a paint's shape). The vector loops where
/// there is AVX2 and a pixel fits their chunk (unless `vector` is false), which give the
/// scalar loop's bytes.
void layerRow(const PixelCodec& codec, dl::BlendMode mode, uint8_t* dst, const uint8_t* layer,
              bool solid, uint32_t count, uint32_t opacity, const uint8_t* cover,
              bool vector = true) {
    const uint32_t n = codec.pixelBytes();
    if (count == 0 || (solid && layer[n - 1] == 0)) return; // nothing painted: nothing added
    withIntegerMode(mode, [&]<BlendMode M>() {
        withLayout8(codec, [&]<bool NChannel, uint32_t Channels>() {
            const auto o = int32_t(opacity);
#if defined(__AVX2__)
            if constexpr (NChannel && M == BlendMode::kMultiply) {
                // A product of bytes where every pixel's factor is known without its cover: a
                // layer at opacity 255, or one color at one opacity (primed once).
                if (vector && cover == nullptr && (solid || o == 255)) {
                    if (!solid) return multiplyBytesAvx2(dst, layer, nullptr, n, count);
                    alignas(32) uint8_t pattern[32 + 64];
                    primedPattern(layer, n, o, pattern);
                    return multiplyBytesAvx2(dst, nullptr, pattern, n, count);
                }
            }
            if constexpr (!NChannel) {
                if (vector && !solid) return layerRowRgbaAvx2<M>(dst, layer, count, o, cover);
                if (vector) {
                    alignas(32) uint8_t eight[32];
                    solidChunk(layer, 4, eight);
                    return layerRowRgbaAvx2<M, true>(dst, eight, count, o, cover);
                }
            } else if (vector && n <= 16) {
                return withChunks(n, codec.layout().process, render::blend::appliesToSpots(M),
                                  [&](const NChannelChunks& k) {
                                      if (!solid)
                                          return layerRowNChannelAvx2<M, false, Channels>(
                                              k, n, dst, layer, count, o, cover);
                                      alignas(32) uint8_t chunk[32]; // solidChunk's size
                                      solidChunk<Channels>(layer, n, chunk);
                                      layerRowNChannelAvx2<M, true, Channels>(k, n, dst, chunk,
                                                                              count, o, cover);
                                  });
            }
#endif
            if (!solid)
                return layerRow8<M, NChannel, Channels>(codec.layout(), codec.channels(), dst,
                                                        layer, count, o, cover);
            solidLayerRow8<M, NChannel, Channels>(codec, dst, layer, count, o, cover);
        });
    });
}

} // namespace

void compositeLayerRow8(const PixelCodec& codec, dl::BlendMode mode, uint8_t* dst,
                        const uint8_t* layer, uint32_t count, uint32_t opacity) {
    layerRow(codec, mode, dst, layer, false, count, opacity, nullptr);
}

void detail::compositeKnockoutRow8Scalar(const PixelCodec& codec, uint8_t* dst, const uint8_t* src,
                                         size_t srcStep, const uint8_t* cover, uint32_t count) {
    withLayout8(codec, [&]<bool NChannel, uint32_t Channels>() {
        knockoutRow8<NChannel, Channels>(codec.channels(), dst, src, srcStep, cover, count);
    });
}

void detail::compositeLayerRow8Scalar(const PixelCodec& codec, dl::BlendMode mode, uint8_t* dst,
                                      const uint8_t* layer, uint32_t count, uint32_t opacity,
                                      const uint8_t* cover) {
    layerRow(codec, mode, dst, layer, false, count, opacity, cover, /*vector=*/false);
}

void compositeComplementedLayerRow8(uint8_t* dst, const uint8_t* src, uint32_t count,
                                    uint32_t channels, uint32_t opacity) {
#if defined(__AVX2__)
    // Whole chunks in the vector loop, the last pixels in the scalar one.
    if (channels <= 16) {
        uint32_t done = 0;
        withChunks(channels, 4, false, [&](const NChannelChunks& chunks) {
            done = complementedLayerRowAvx2(chunks, channels, dst, src, count, int32_t(opacity));
        });
        dst += size_t(done) * channels;
        src += size_t(done) * channels;
        count -= done;
    }
#endif
    withChannelCount(channels, [&]<uint32_t N>() {
        render::compositeComplementedLayerN<uint8_t, int(N)>(dst, src, count, channels, opacity);
    });
}

bool hasIntegerPaint(dl::BlendMode mode, const SurfaceRow& row, uint64_t keepInks) {
    if (keepInks != 0 || row.alpha != nullptr || row.shape != nullptr) return false;
    return row.knockout ? row.backdrop == nullptr : hasIntegerBlend(mode);
}

namespace {

/// An NChannel shaded row as a layer in surface form, a stretch at a time. Not inlined: its
/// 16 KiB stretch would make compositePaintRow8's frame probe and touch four pages of stack.
[[gnu::noinline]] void shadedLayerRow8(const PixelCodec& codec, dl::BlendMode mode, uint8_t* dst,
                                       const uint8_t* src, uint32_t count, const uint8_t* cover) {
    constexpr uint32_t kStretch = 256;
    alignas(32) uint8_t layer[kStretch * 64];
    const uint32_t n = codec.pixelBytes();
    for (uint32_t done = 0; done < count; done += kStretch) {
        const uint32_t m = std::min(kStretch, count - done);
        surfaceFromSource8(codec, src + size_t(done) * n, m, layer);
        layerRow(codec, mode, dst + size_t(done) * n, layer, false, m, 255, cover + done);
    }
}

} // namespace

void compositePaintRow8(const PixelCodec& codec, dl::BlendMode mode, const SurfaceRow& row,
                        uint32_t count, const uint8_t* src, size_t srcStep, const uint8_t* cover) {
    if (row.knockout) {
        // A solid color is a SolidKnockout8 (GeneralSink keeps one per paint).
        if (srcStep == 0) return SolidKnockout8(codec, src).cells(row.pixels, cover, count);
        return withLayout8(codec, [&]<bool NChannel, uint32_t Channels>() {
            knockoutRow8<NChannel, Channels>(codec.channels(), row.pixels, src, srcStep, cover,
                                             count);
        });
    }
    // A solid color is a SolidPaint8 (GeneralSink keeps one per paint); a shaded row is a
    // layer of its own in surface form (RGBA's is the row itself), each pixel's cover its
    // opacity.
    if (srcStep == 0) return SolidPaint8(codec, mode, src).cells(row.pixels, cover, count);
    const uint32_t n = codec.pixelBytes();
    TESSERA_CHECK(srcStep == n); // shaded rows are packed
    if (!codec.nchannel()) return layerRow(codec, mode, row.pixels, src, false, count, 255, cover);
    shadedLayerRow8(codec, mode, row.pixels, src, count, cover);
}

// ---- SolidPaint8 ------------------------------------------------------------------------

/// What SolidPaint8 calls: the loops of one mode and layout, chosen when it is made, with the
/// color's prebuilt chunk; every pixel scaled by `uniform`, or by its own `cover` byte.
struct SolidPaint8::Loops {
    template <BlendMode M, bool NChannel, uint32_t Channels>
    static void row(const SolidPaint8& p, uint8_t* dst, uint32_t count, int32_t uniform,
                    const uint8_t* cover) {
        if (count == 0 || p.mPixel[p.mBytes - 1] == 0) return;
#if defined(__AVX2__)
        if constexpr (NChannel && M == BlendMode::kMultiply)
            if (cover == nullptr && uniform == 255)
                return multiplyBytesAvx2(dst, nullptr, p.mPattern, p.mBytes, count);
        if constexpr (!NChannel) {
            return layerRowRgbaAvx2<M, true>(dst, p.mChunk, count, uniform, cover);
        } else if (p.mChunks != nullptr) {
            return layerRowNChannelAvx2<M, true, Channels>(
                *static_cast<const NChannelChunks*>(p.mChunks), p.mBytes, dst, p.mChunk, count,
                uniform, cover);
        }
#endif
        layerRow(p.mCodec, M, dst, p.mPixel, true, count, uint32_t(uniform), cover);
    }
    template <BlendMode M, bool NChannel, uint32_t Channels>
    static void span(const SolidPaint8& p, uint8_t* dst, uint32_t count, uint8_t cover) {
        row<M, NChannel, Channels>(p, dst, count, cover, nullptr);
    }
    template <BlendMode M, bool NChannel, uint32_t Channels>
    static void cells(const SolidPaint8& p, uint8_t* dst, const uint8_t* cover, uint32_t count) {
        row<M, NChannel, Channels>(p, dst, count, 255, cover);
    }
};

SolidPaint8::SolidPaint8(const PixelCodec& codec, dl::BlendMode mode, const uint8_t* color)
    : mCodec(codec), mBytes(codec.pixelBytes()) {
    surfaceFromSource8(codec, color, 1, mPixel);
    withIntegerMode(mode, [&]<BlendMode M>() {
        withLayout8(codec, [&]<bool NChannel, uint32_t Channels>() {
            mSpan = &Loops::span<M, NChannel, Channels>;
            mCells = &Loops::cells<M, NChannel, Channels>;
#if defined(__AVX2__)
            // The vector loops' solid layer: eight RGBA pixels, or the whole pixels of one
            // NChannel chunk; Multiply's full-cover runs take the primed pattern.
            if (mBytes <= 16) solidChunk<Channels>(mPixel, mBytes, mChunk);
            if constexpr (NChannel)
                if (mBytes <= 16)
                    withChunks(mBytes, codec.layout().process, render::blend::appliesToSpots(M),
                               [&](const NChannelChunks& k) {
                                   // The tables of the CMYK process inks outlive every paint.
                                   if (codec.layout().process == 4) mChunks = &k;
                               });
            if constexpr (NChannel && M == BlendMode::kMultiply)
                primedPattern(mPixel, mBytes, 255, mPattern);
#endif
        });
    });
}

// ---- SolidKnockout8 ---------------------------------------------------------------------

struct SolidKnockout8::Loops {
    template <bool NChannel, uint32_t Channels>
    static void cells(const SolidKnockout8& p, uint8_t* dst, const uint8_t* cover, uint32_t count) {
        uint32_t done = 0;
#if defined(__AVX2__)
        if constexpr (NChannel)
            if (p.mChunks != nullptr)
                done = knockoutRowNChannelAvx2<Channels>(
                    *static_cast<const NChannelChunks*>(p.mChunks), p.mBytes, dst, p.mChunk, count,
                    cover); // the last pixels in the scalar loop
#endif
        knockoutRow8<NChannel, Channels>(p.mCodec.channels(), dst + size_t(done) * p.mBytes,
                                         p.mSource, 0, cover + done, count - done);
    }
};

SolidKnockout8::SolidKnockout8(const PixelCodec& codec, const uint8_t* color)
    : mCodec(codec), mBytes(codec.pixelBytes()) {
    std::memcpy(mSource, color, mBytes);
    surfaceFromSource8(codec, color, 1, mPixel);
    mFillPixels = uint32_t(sizeof mFill) / mBytes; // at least 8: a pixel has at most 64 bytes
    render::detail::fillPixels(mFill, mPixel, mBytes, mFillPixels);
    withLayout8(codec, [&]<bool NChannel, uint32_t Channels>() {
        mCells = &Loops::cells<NChannel, Channels>;
#if defined(__AVX2__)
        if constexpr (NChannel)
            if (mBytes <= 16) {
                solidChunk<Channels>(mSource, mBytes, mChunk);
                withChunks(mBytes, codec.layout().process, false, [&](const NChannelChunks& k) {
                    // The tables of the CMYK process inks outlive every paint.
                    if (codec.layout().process == 4) mChunks = &k;
                });
            }
#endif
    });
}

void SolidKnockout8::fill(uint8_t* dst, uint32_t count) const {
    render::detail::fillFromPattern(dst, mFill, mBytes, mFillPixels, count);
}

} // namespace tessera::cpu
