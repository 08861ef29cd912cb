#include "group_compositor.h"

#include "tessera/dl/assert.h"

#include <algorithm>
#include <cmath>
#include <cstring>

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

inline int32_t div255(int32_t x) { return (x + 128 + ((x + 128) >> 8)) >> 8; }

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
        // cs <= 1/2: Multiply(cb, 2cs); else Screen(cb, 2cs − 1), with A·Ad·(2cs − 1) = Ad·(2S −
        // A).
        if (2 * s <= a) return 2 * s * d;
        const int32_t x = 2 * s - a;
        return a * d + ad * x - d * x;
    }
    if constexpr (M == BlendMode::kOverlay) {
        // HardLight with backdrop and source swapped.
        if (2 * d <= ad) return 2 * s * d;
        const int32_t x = 2 * d - ad;
        return ad * s + a * x - s * x;
    }
    return 0;
}

/// `Channels` (colors + alpha) fixed at compile time for RGBA and CMYK with up to four spots
/// (the channel loop then unrolls), 0 = `n` at run time.
template <BlendMode M, bool NChannel, uint32_t Channels>
void layerRow8(const render::blend::ChannelLayout layout, uint32_t n, uint8_t* dst,
               const uint8_t* layer, uint32_t count, int32_t opacity) {
    if constexpr (Channels != 0) n = Channels;
    const uint32_t colors = n - 1;
    const bool spotsBlend = render::blend::appliesToSpots(M);
    for (uint32_t i = 0; i < count; ++i, dst += n, layer += n) {
        const int32_t alphaL = layer[colors];
        const int32_t a = div255(alphaL * opacity);
        // Every premultiplied component is at most its alpha: where the scaled alpha is 0 the
        // source is, and an isolated group adds nothing where it painted nothing.
        if (a == 0) continue;
        const int32_t ad = dst[colors];
        const int32_t ra = a + ad - div255(a * ad);
        for (uint32_t c = 0; c < colors; ++c) {
            // Surface form to premultiplied: NChannel stores Y = P + (1 − α).
            const int32_t p = NChannel ? std::max(0, int32_t(layer[c]) - (255 - alphaL)) : layer[c];
            const int32_t sc = div255(p * opacity);
            const int32_t d = NChannel ? std::max(0, int32_t(dst[c]) - (255 - ad)) : dst[c];
            const int32_t t = c < layout.process || spotsBlend
                                  ? blendTerm<M>(sc, d, a, ad)
                                  : blendTerm<BlendMode::kNormal>(sc, d, a, ad);
            const int32_t sum = std::clamp((255 - a) * d + (255 - ad) * sc + t, 0, 255 * 255);
            const int32_t r = std::min(div255(sum), ra);
            dst[c] = uint8_t(NChannel ? r + (255 - ra) : r);
        }
        dst[colors] = uint8_t(ra);
    }
}

template <BlendMode M>
void layerRow8For(const PixelCodec& codec, uint8_t* dst, const uint8_t* layer, uint32_t count,
                  uint32_t opacity) {
    const auto layout = codec.layout();
    const uint32_t n = codec.channels();
    const int32_t o = int32_t(opacity);
    if (layout.process == 3) return layerRow8<M, false, 4>(layout, n, dst, layer, count, o);
    switch (n) {
    case 5: return layerRow8<M, true, 5>(layout, n, dst, layer, count, o);
    case 6: return layerRow8<M, true, 6>(layout, n, dst, layer, count, o);
    case 7: return layerRow8<M, true, 7>(layout, n, dst, layer, count, o);
    case 8: return layerRow8<M, true, 8>(layout, n, dst, layer, count, o);
    case 9: return layerRow8<M, true, 9>(layout, n, dst, layer, count, o);
    default: return layerRow8<M, true, 0>(layout, n, dst, layer, count, o);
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

void compositeLayerRow8(const PixelCodec& codec, dl::BlendMode mode, uint8_t* dst,
                        const uint8_t* layer, uint32_t count, uint32_t opacity) {
    switch (mode) {
    case BlendMode::kNormal:
        return layerRow8For<BlendMode::kNormal>(codec, dst, layer, count, opacity);
    case BlendMode::kMultiply:
        return layerRow8For<BlendMode::kMultiply>(codec, dst, layer, count, opacity);
    case BlendMode::kScreen:
        return layerRow8For<BlendMode::kScreen>(codec, dst, layer, count, opacity);
    case BlendMode::kOverlay:
        return layerRow8For<BlendMode::kOverlay>(codec, dst, layer, count, opacity);
    case BlendMode::kDarken:
        return layerRow8For<BlendMode::kDarken>(codec, dst, layer, count, opacity);
    case BlendMode::kLighten:
        return layerRow8For<BlendMode::kLighten>(codec, dst, layer, count, opacity);
    case BlendMode::kHardLight:
        return layerRow8For<BlendMode::kHardLight>(codec, dst, layer, count, opacity);
    case BlendMode::kDifference:
        return layerRow8For<BlendMode::kDifference>(codec, dst, layer, count, opacity);
    case BlendMode::kExclusion:
        return layerRow8For<BlendMode::kExclusion>(codec, dst, layer, count, opacity);
    default: TESSERA_CHECK(false); // precondition: hasIntegerBlend(mode)
    }
}

} // namespace tessera::cpu
