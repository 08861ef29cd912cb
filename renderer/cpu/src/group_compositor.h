#pragma once
/// \file
/// The general compositor of the CPU backend: blend modes, group alpha and shape, knockout
/// (PDF 32000-1:2008 §11.3 – §11.4; paper §6). The Normal-only fast paths of composite.h and
/// composite_n.h stay where nothing of this is needed; everything else goes through here,
/// one row at a time, in float.
///
/// Two forms of working pixels (DESIGN: pixel conventions; paper §5.1):
/// - a *source* pixel (a solid color, a shaded or image row) is premultiplied: RGB α·c, and for
///   NChannel the premultiplied complement α·(1 − ink);
/// - a *surface* pixel (the tile, a group's layer) is the same for RGB, and for NChannel stores
///   each ink as Y = 1 − α·ink = α·(1 − ink) + (1 − α): the premultiplied complement over white.
/// Both load into the premultiplied additive form P (colors, then alpha) the blend formulas of
/// blend.h take; storing rounds to the nearest sample.

#include "tessera/render/blend.h"
#include "tessera/render/render_target.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace tessera::cpu {

/// One row of a compositing surface and what it keeps beside its pixels.
struct SurfaceRow {
    uint8_t* pixels = nullptr;         ///< surface form
    float* alpha = nullptr;            ///< group alpha αg (non-isolated groups, §11.4.8), or null
    float* shape = nullptr;            ///< group shape fg (an element of a knockout group), or null
    const uint8_t* backdrop = nullptr; ///< knockout: the initial backdrop (surface form); null =
                                       ///< transparent (an isolated knockout group)
    bool knockout = false;
};

/// How the pixels of one target layout convert: the format, channel count and blend layout.
class PixelCodec {
  public:
    PixelCodec() : PixelCodec(render::PixelFormat::kRgba8Premultiplied, 4) {}
    PixelCodec(render::PixelFormat format, uint32_t channels);

    uint32_t channels() const { return mChannels; }
    uint32_t pixelBytes() const { return mPixelBytes; }
    /// One byte a channel (RGBA8, NChannel8): what the integer compositor takes.
    bool eightBit() const { return mPixelBytes == mChannels; }
    /// CMYK + spots, stored complemented as a surface.
    bool nchannel() const { return render::isNChannel(mFormat); }
    render::blend::ChannelLayout layout() const { return mLayout; }

    /// Source pixel → P (channels floats).
    void loadSource(const uint8_t* pixel, float* out) const;
    /// Surface pixel → P.
    void loadSurface(const uint8_t* pixel, float* out) const;
    /// P → surface pixel; colors are clamped to [0, α] first.
    void storeSurface(const float* in, uint8_t* pixel) const;

  private:
    render::PixelFormat mFormat;
    uint32_t mChannels, mPixelBytes;
    float mMax;
    render::blend::ChannelLayout mLayout;
};

/// Composites `count` source pixels into `row` with `mode`. `src`: P of each pixel
/// (codec.channels() floats), its shape and opacity already applied (α = f·q); `shape`: the
/// pixel's shape f in [0, 1] (coverage × clip, or a group's shape).
///
/// Not knockout: R = the basic formula (§11.3.6) with the surface as backdrop.
/// Knockout (§11.4.6): R = (1 − f)·surface + f·(the source without its shape over the group's
/// initial backdrop), so each element replaces what earlier elements put under it.
/// Group alpha and shape are kept beside (§11.4.8): αg ∪= α (knockout: lerped by f like the
/// color), fg ∪= f.
/// `keepInks` (overprint, §11.7.4): ink channels (bit i = channel i) whose stored ink stays as
/// it was, whatever the source — the plate is not painted.
void compositeRow(const PixelCodec& codec, dl::BlendMode mode, const SurfaceRow& row,
                  uint32_t count, const float* src, const float* shape, uint64_t keepInks = 0);

/// Calls f.template operator()<N>() with N the channel count fixed at compile time for CMYK
/// and up to four spots (5..9, so the channel loops unroll), 0 (run time) beyond.
template <typename F> void withChannelCount(uint32_t channels, F&& f) {
    switch (channels) {
    case 5: return f.template operator()<5>();
    case 6: return f.template operator()<6>();
    case 7: return f.template operator()<7>();
    case 8: return f.template operator()<8>();
    case 9: return f.template operator()<9>();
    default: return f.template operator()<0>();
    }
}

/// The modes compositeLayerRow8 does in integers: the separable ones whose premultiplied form
/// needs no division (all but SoftLight, ColorDodge and ColorBurn).
bool hasIntegerBlend(dl::BlendMode mode);

/// An isolated group's layer over a surface row, 8-bit formats (RGBA8, NChannel8), in integers:
/// the basic formula (§11.3.6) on premultiplied bytes, every product rounded as div255. `layer`
/// and `dst` are surface form (codec's), `count` pixels; the layer's pixels are scaled by
/// `opacity` (0..255) first. For a pixel, with S, D the premultiplied source and backdrop and
/// A, Ad their alphas, R = ((255 − A)·D + (255 − Ad)·S + T) / 255, where T = A·Ad·B(cb, cs) is
/// written without a division per mode (Multiply S·D, Screen A·D + Ad·S − S·D, …). Spots take
/// Normal under the modes that do not apply to them (§11.7.3). The float path (compositeRow)
/// gives the same bytes to within two steps (here the scaled source is rounded to bytes before
/// it blends). Precondition: hasIntegerBlend(mode); the surface
/// keeps no group alpha or shape and is not a knockout group's.
void compositeLayerRow8(const PixelCodec& codec, dl::BlendMode mode, uint8_t* dst,
                        const uint8_t* layer, uint32_t count, uint32_t opacity);

/// A complemented NChannel8 layer over a complemented surface row, scaled by `opacity`
/// (0..255): render::compositeComplementedLayerN<uint8_t>'s bytes, sixteen bytes at a time where
/// there is AVX2 and the pixel is at most 16 bytes.
void compositeComplementedLayerRow8(uint8_t* dst, const uint8_t* src, uint32_t count,
                                    uint32_t channels, uint32_t opacity);

/// Whether compositePaintRow8 can stand in for compositeRow on `row` (8-bit formats): nothing
/// kept beside the pixels, no overprint, and either an isolated knockout group's element (any
/// mode) or a mode of hasIntegerBlend.
bool hasIntegerPaint(dl::BlendMode mode, const SurfaceRow& row, uint64_t keepInks);

/// compositeRow in integers for a paint: source pixels in source form (premultiplied; NChannel
/// the premultiplied complement), `srcStep` bytes apart (0: one solid color), each scaled by its
/// shape `cover` (0..255) and composited into `row` — the basic formula with `mode`, or in an
/// isolated knockout group r = s·f + (1 − f)·r. Within two steps of the float path. Not
/// knockout, the source is a layer with each pixel's cover as its opacity, through the layer
/// compositor's loops (a solid color as a SolidPaint8).
/// Precondition: hasIntegerPaint(mode, row, 0).
void compositePaintRow8(const PixelCodec& codec, dl::BlendMode mode, const SurfaceRow& row,
                        uint32_t count, const uint8_t* src, size_t srcStep, const uint8_t* cover);

/// A solid color composited with one mode in integers (8-bit formats), its loops chosen once
/// for the paint: what a paint's spans and runs of edge cells go through on a plain surface row
/// (hasIntegerPaint and not a knockout group's). The bytes of compositePaintRow8 with a solid
/// source (a span: every pixel's cover the same).
class SolidPaint8 {
  public:
    /// `color`: the solid color in source form. Precondition: hasIntegerBlend(mode).
    SolidPaint8(const PixelCodec& codec, dl::BlendMode mode, const uint8_t* color);
    /// `count` pixels at `dst`, every one covered by `cover`.
    void span(uint8_t* dst, uint32_t count, uint8_t cover) const {
        mSpan(*this, dst, count, cover);
    }
    /// `count` pixels at `dst`, pixel i covered by cover[i].
    void cells(uint8_t* dst, const uint8_t* cover, uint32_t count) const {
        mCells(*this, dst, cover, count);
    }

  private:
    struct Loops;
    PixelCodec mCodec;
    uint32_t mBytes;
    void (*mSpan)(const SolidPaint8&, uint8_t*, uint32_t, uint8_t) = nullptr;
    void (*mCells)(const SolidPaint8&, uint8_t*, const uint8_t*, uint32_t) = nullptr;
    const void* mChunks = nullptr;       ///< the vector loops' chunk tables, where they apply
    uint8_t mPixel[64] = {};             ///< the color in surface form
    alignas(32) uint8_t mChunk[32] = {}; ///< the vector loops' solid layer
    alignas(32) uint8_t mPattern[32 + 64] = {}; ///< NChannel Multiply: the primed pattern
};

/// A solid color as an element of an isolated knockout group (8-bit), its loops and chunk
/// chosen once per paint as SolidPaint8's: compositePaintRow8's knockout bytes.
class SolidKnockout8 {
  public:
    /// `color`: the solid color in source form. Precondition: what hasIntegerPaint accepts for
    /// a knockout row.
    SolidKnockout8(const PixelCodec& codec, const uint8_t* color);
    /// `count` pixels at `dst`, pixel i covered by cover[i]: lerped from what is there to the
    /// color by it.
    void cells(uint8_t* dst, const uint8_t* cover, uint32_t count) const {
        mCells(*this, dst, cover, count);
    }
    /// `count` pixels at `dst` fully covered: the color replaces them.
    void fill(uint8_t* dst, uint32_t count) const;

  private:
    struct Loops;
    PixelCodec mCodec;
    uint32_t mBytes;
    void (*mCells)(const SolidKnockout8&, uint8_t*, const uint8_t*, uint32_t) = nullptr;
    const void* mChunks = nullptr;       ///< the vector loop's chunk tables, where they apply
    uint8_t mSource[64] = {};            ///< the color in source form
    uint8_t mPixel[64] = {};             ///< the color in surface form
    alignas(32) uint8_t mChunk[32] = {}; ///< the vector loop's solid chunk (source form)
    uint32_t mFillPixels = 0;            ///< the copies of mPixel in mFill
    uint8_t mFill[512];                  ///< fill's pattern: mPixel repeated
};

namespace detail {

/// compositeLayerRow8's scalar loop, a pixel at a time: the bytes its vector loops must give.
/// `cover`: each layer pixel scaled by its own cover byte instead of `opacity` (how a paint's
/// shape scales it), or null.
void compositeLayerRow8Scalar(const PixelCodec& codec, dl::BlendMode mode, uint8_t* dst,
                              const uint8_t* layer, uint32_t count, uint32_t opacity,
                              const uint8_t* cover = nullptr);

/// compositePaintRow8's scalar loop for an isolated knockout group's element: the bytes its
/// vector loop must give.
void compositeKnockoutRow8Scalar(const PixelCodec& codec, uint8_t* dst, const uint8_t* src,
                                 size_t srcStep, const uint8_t* cover, uint32_t count);

template <typename T> inline T sampleAt(const uint8_t* pixel, uint32_t c) {
    T v;
    std::memcpy(&v, pixel + c * sizeof(T), sizeof(T));
    return v;
}

template <typename T> inline void putSample(uint8_t* pixel, uint32_t c, float v, float max) {
    // v is in [0, 1] here (storeSurface clamps): rounding half up, without libm's lround.
    const T s = T(v * max + 0.5f);
    std::memcpy(pixel + c * sizeof(T), &s, sizeof(T));
}

} // namespace detail

inline PixelCodec::PixelCodec(render::PixelFormat format, uint32_t channels)
    : mFormat(format), mChannels(channels), mPixelBytes(channels * render::bytesPerChannel(format)),
      mMax(format == render::PixelFormat::kNChannel16 ? 65535.0f : 255.0f) {
    mLayout.colors = channels - 1;
    mLayout.process = render::isNChannel(format) ? 4 : 3;
}

inline void PixelCodec::loadSource(const uint8_t* pixel, float* out) const {
    const float inv = 1.0f / mMax;
    if (mFormat == render::PixelFormat::kNChannel16) {
        for (uint32_t c = 0; c < mChannels; ++c)
            out[c] = float(detail::sampleAt<uint16_t>(pixel, c)) * inv;
        return;
    }
    for (uint32_t c = 0; c < mChannels; ++c)
        out[c] = float(pixel[c]) * inv;
}

inline void PixelCodec::loadSurface(const uint8_t* pixel, float* out) const {
    loadSource(pixel, out);
    if (!render::isNChannel(mFormat)) return;
    // Y = P + (1 − α): the premultiplied complement is Y − (1 − α).
    const float offset = 1.0f - out[mChannels - 1];
    for (uint32_t c = 0; c + 1 < mChannels; ++c)
        out[c] = std::max(0.0f, out[c] - offset);
}

inline void PixelCodec::storeSurface(const float* in, uint8_t* pixel) const {
    const float alpha = std::clamp(in[mChannels - 1], 0.0f, 1.0f);
    const float offset = render::isNChannel(mFormat) ? 1.0f - alpha : 0.0f;
    if (mFormat == render::PixelFormat::kNChannel16) {
        for (uint32_t c = 0; c + 1 < mChannels; ++c)
            detail::putSample<uint16_t>(pixel, c, std::clamp(in[c], 0.0f, alpha) + offset, mMax);
        detail::putSample<uint16_t>(pixel, mChannels - 1, alpha, mMax);
        return;
    }
    for (uint32_t c = 0; c + 1 < mChannels; ++c)
        detail::putSample<uint8_t>(pixel, c, std::clamp(in[c], 0.0f, alpha) + offset, mMax);
    detail::putSample<uint8_t>(pixel, mChannels - 1, alpha, mMax);
}

} // namespace tessera::cpu
