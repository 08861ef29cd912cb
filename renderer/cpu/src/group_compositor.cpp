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

/// The channel count of a pixel: `Channels` fixed at compile time for RGBA and CMYK with up to
/// four spots (the channel loops then unroll), 0 = `n` at run time.
template <uint32_t Channels> inline uint32_t channelCount(uint32_t n) {
    if constexpr (Channels != 0) return Channels;
    return n;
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

template <BlendMode M, bool NChannel, uint32_t Channels>
void layerRow8(const render::blend::ChannelLayout layout, uint32_t n, uint8_t* dst,
               const uint8_t* layer, uint32_t count, int32_t opacity) {
    n = channelCount<Channels>(n);
    const uint32_t colors = n - 1;
    int32_t s[Channels != 0 ? Channels : 64];
    for (uint32_t i = 0; i < count; ++i, dst += n, layer += n) {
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

/// A paint's source pixels (premultiplied source form, `srcStep` bytes apart: 0 for a solid
/// color) through `cover` into a plain surface row with `M`.
template <BlendMode M, bool NChannel, uint32_t Channels>
void paintRow8(const render::blend::ChannelLayout layout, uint32_t n, uint8_t* dst,
               const uint8_t* src, size_t srcStep, const uint8_t* cover, uint32_t count) {
    n = channelCount<Channels>(n);
    int32_t s[Channels != 0 ? Channels : 64];
    for (uint32_t i = 0; i < count; ++i, dst += n, src += srcStep) {
        const int32_t f = cover[i];
        if (f == 0 || src[n - 1] == 0) continue;
        for (uint32_t c = 0; c < n; ++c)
            s[c] = div255(src[c] * f);
        if (s[n - 1] == 0) continue;
        blendPixel8<M, NChannel, Channels>(layout, n, dst, s);
    }
}

/// The element of an isolated knockout group over what earlier elements left, lerped by its
/// shape f (§11.4.6 over a transparent initial backdrop, whatever the mode): r = s·f + (1 − f)·r.
template <bool NChannel, uint32_t Channels>
void knockoutRow8(uint32_t n, uint8_t* dst, const uint8_t* src, size_t srcStep,
                  const uint8_t* cover, uint32_t count) {
    n = channelCount<Channels>(n);
    const uint32_t colors = n - 1;
    int32_t r[Channels != 0 ? Channels : 64];
    for (uint32_t i = 0; i < count; ++i, dst += n, src += srcStep) {
        const int32_t f = cover[i];
        if (f == 0) continue;
        const int32_t ad = dst[colors], keep = 255 - f;
        const int32_t ra = div255(src[colors] * f) + div255(ad * keep);
        for (uint32_t c = 0; c < colors; ++c) {
            const int32_t d = NChannel ? std::max(0, int32_t(dst[c]) - (255 - ad)) : dst[c];
            r[c] = std::min(div255(src[c] * f) + div255(d * keep), ra);
        }
        for (uint32_t c = 0; c < colors; ++c)
            dst[c] = uint8_t(NChannel ? r[c] + (255 - ra) : r[c]);
        dst[colors] = uint8_t(ra);
    }
}

/// Calls f.template operator()<NChannel, Channels>() for the codec's layout.
template <typename F> void withLayout8(const PixelCodec& codec, F&& f) {
    if (codec.layout().process == 3) return f.template operator()<false, 4>();
    switch (codec.channels()) {
    case 5: return f.template operator()<true, 5>();
    case 6: return f.template operator()<true, 6>();
    case 7: return f.template operator()<true, 7>();
    case 8: return f.template operator()<true, 8>();
    case 9: return f.template operator()<true, 9>();
    default: return f.template operator()<true, 0>();
    }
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

void compositeLayerRow8(const PixelCodec& codec, dl::BlendMode mode, uint8_t* dst,
                        const uint8_t* layer, uint32_t count, uint32_t opacity) {
    withIntegerMode(mode, [&]<BlendMode M>() {
        withLayout8(codec, [&]<bool NChannel, uint32_t Channels>() {
            layerRow8<M, NChannel, Channels>(codec.layout(), codec.channels(), dst, layer, count,
                                             int32_t(opacity));
        });
    });
}

bool hasIntegerPaint(dl::BlendMode mode, const SurfaceRow& row, uint64_t keepInks) {
    if (keepInks != 0 || row.alpha != nullptr || row.shape != nullptr) return false;
    return row.knockout ? row.backdrop == nullptr : hasIntegerBlend(mode);
}

void compositePaintRow8(const PixelCodec& codec, dl::BlendMode mode, const SurfaceRow& row,
                        uint32_t count, const uint8_t* src, size_t srcStep, const uint8_t* cover) {
    withLayout8(codec, [&]<bool NChannel, uint32_t Channels>() {
        if (row.knockout)
            return knockoutRow8<NChannel, Channels>(codec.channels(), row.pixels, src, srcStep,
                                                    cover, count);
        withIntegerMode(mode, [&]<BlendMode M>() {
            paintRow8<M, NChannel, Channels>(codec.layout(), codec.channels(), row.pixels, src,
                                             srcStep, cover, count);
        });
    });
}

} // namespace tessera::cpu
