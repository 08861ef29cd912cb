#include "tile_renderer.h"

#include "tessera/render/composite.h"
#include "tessera/render/composite_n.h"

#include <cstring>
#include <optional>

namespace tessera::cpu {
namespace {

/// How one working pixel format composites: premultiplied RGBA8 (packed 32-bit math), or N
/// channels of T with `Channels` known at compile time (0 = run time).
struct Rgba8Pixels {
    /// What a solid paint keeps between its spans: nothing, a pixel is one word.
    struct SpanPattern {};
    static void span(uint8_t* dst, uint32_t count, const uint8_t* color, uint32_t coverage,
                     uint32_t, SpanPattern&) {
        render::compositeSrcOverSolidSpan(dst, count, color, coverage);
    }
    static void mask(uint8_t* dst, const uint8_t* coverage, uint32_t count, const uint8_t* color,
                     uint32_t) {
        render::compositeSrcOverSolidMask(dst, coverage, count, color);
    }
    static void image(uint8_t* dst, const uint8_t* src, uint32_t count, uint32_t opacity,
                      uint32_t) {
        render::compositeSrcOverImage(dst, src, count, opacity);
    }
    static void imageMask(uint8_t* dst, const uint8_t* src, const uint8_t* coverage, uint32_t count,
                          uint32_t) {
        render::compositeSrcOverImageMaskN<uint8_t, 4>(dst, src, coverage, count, 4);
    }
    /// A group's layer (the working format) over its backdrop: compositeSrcOverImage's bytes,
    /// through the integer layer compositor (eight pixels at a time where there is AVX2).
    static void layer(uint8_t* dst, const uint8_t* src, uint32_t count, uint32_t opacity,
                      uint32_t) {
        static const PixelCodec kRgba(render::PixelFormat::kRgba8Premultiplied, 4);
        compositeLayerRow8(kRgba, dl::BlendMode::kNormal, dst, src, count, opacity);
    }
};

template <typename T, int Channels> struct NChannelPixels {
    using SpanPattern = render::SolidSpanPattern<T>;
    static void span(uint8_t* dst, uint32_t count, const uint8_t* color, uint32_t coverage,
                     uint32_t channels, SpanPattern& pattern) {
        render::compositeSrcOverSolidSpanN<T, Channels>(reinterpret_cast<T*>(dst), count, channels,
                                                        reinterpret_cast<const T*>(color), coverage,
                                                        pattern);
    }
    static void mask(uint8_t* dst, const uint8_t* coverage, uint32_t count, const uint8_t* color,
                     uint32_t channels) {
        render::compositeSrcOverSolidMaskN<T, Channels>(reinterpret_cast<T*>(dst), coverage, count,
                                                        channels,
                                                        reinterpret_cast<const T*>(color));
    }
    static void image(uint8_t* dst, const uint8_t* src, uint32_t count, uint32_t opacity,
                      uint32_t channels) {
        render::compositeSrcOverImageN<T, Channels>(
            reinterpret_cast<T*>(dst), reinterpret_cast<const T*>(src), count, channels, opacity);
    }
    static void imageMask(uint8_t* dst, const uint8_t* src, const uint8_t* coverage, uint32_t count,
                          uint32_t channels) {
        render::compositeSrcOverImageMaskN<T, Channels>(
            reinterpret_cast<T*>(dst), reinterpret_cast<const T*>(src), coverage, count, channels);
    }
    /// A group's layer, stored complemented like the backdrop, over the backdrop.
    static void layer(uint8_t* dst, const uint8_t* src, uint32_t count, uint32_t opacity,
                      uint32_t channels) {
        if constexpr (sizeof(T) == 1)
            return compositeComplementedLayerRow8(dst, src, count, channels, opacity);
        render::compositeComplementedLayerN<T, Channels>(
            reinterpret_cast<T*>(dst), reinterpret_cast<const T*>(src), count, channels, opacity);
    }
};

/// A clipped run's cover into `out`: one `coverage` × each byte of the clip mask's row `clip`.
const uint8_t* clipCover(uint32_t coverage, const uint8_t* clip, uint32_t count, uint8_t* out) {
    for (uint32_t i = 0; i < count; ++i)
        out[i] = uint8_t(render::div255(coverage * clip[i]));
    return out;
}

/// As above with a cover per pixel; `coverage` itself where there is no clip (`clip` null).
const uint8_t* clipCover(const uint8_t* coverage, const uint8_t* clip, uint32_t count,
                         uint8_t* out) {
    if (clip == nullptr) return coverage;
    for (uint32_t i = 0; i < count; ++i)
        out[i] = uint8_t(render::div255(coverage[i] * clip[i]));
    return out;
}

/// Composites a premultiplied solid color through coverage, and through the clip mask if any.
template <typename Pixels> class SolidSink final : public CoverageSink {
  public:
    SolidSink(uint8_t* origin, size_t stride, uint32_t pixelBytes, uint32_t channels,
              const uint8_t* color, const uint8_t* clip, uint32_t clipStride)
        : mOrigin(origin), mStride(stride), mPixelBytes(pixelBytes), mChannels(channels),
          mColor(color), mClip(clip), mClipStride(clipStride) {}

    void span(uint32_t y, uint32_t x0, uint32_t x1, uint32_t coverage) override {
        uint8_t* dst = mOrigin + y * mStride + size_t(x0) * mPixelBytes;
        if (mClip == nullptr)
            return Pixels::span(dst, x1 - x0, mColor, coverage, mChannels, mPattern);
        const uint8_t* clip = mClip + size_t(y) * mClipStride + x0;
        Pixels::mask(dst, clipCover(coverage, clip, x1 - x0, mScratch), x1 - x0, mColor, mChannels);
    }

    void cells(uint32_t y, uint32_t x0, uint32_t count, const uint8_t* coverage) override {
        uint8_t* dst = mOrigin + y * mStride + size_t(x0) * mPixelBytes;
        if (mClip == nullptr) return Pixels::mask(dst, coverage, count, mColor, mChannels);
        const uint8_t* clip = mClip + size_t(y) * mClipStride + x0;
        Pixels::mask(dst, clipCover(coverage, clip, count, mScratch), count, mColor, mChannels);
    }

  private:
    uint8_t* mOrigin;
    size_t mStride;
    uint32_t mPixelBytes, mChannels;
    const uint8_t* mColor;
    const uint8_t* mClip;
    uint32_t mClipStride;
    typename Pixels::SpanPattern mPattern; ///< mColor at the last span's coverage
    uint8_t mScratch[4096];
};

/// Composites a shading through coverage (and the clip mask if any): each run of pixels is
/// shaded at its pixel centres into a scratch row, then composited.
template <typename Pixels> class ShadedSink final : public CoverageSink {
  public:
    ShadedSink(uint8_t* origin, size_t stride, uint32_t pixelBytes, uint32_t channels,
               const RowSource& shading, float originX, float originY, const uint8_t* clip,
               uint32_t clipStride, std::vector<uint8_t>& row)
        : mOrigin(origin), mStride(stride), mPixelBytes(pixelBytes), mChannels(channels),
          mShading(shading), mOriginX(originX), mOriginY(originY), mClip(clip),
          mClipStride(clipStride), mRow(row) {}

    void span(uint32_t y, uint32_t x0, uint32_t x1, uint32_t coverage) override {
        const uint32_t count = x1 - x0;
        std::memset(mCoverage, int(coverage), count);
        cells(y, x0, count, mCoverage);
    }

    void cells(uint32_t y, uint32_t x0, uint32_t count, const uint8_t* coverage) override {
        if (mRow.size() < size_t(count) * mPixelBytes) mRow.resize(size_t(count) * mPixelBytes);
        mShading.shadeRow(mOriginX + float(x0), mOriginY + float(y), count, mRow.data());
        const uint8_t* clip = mClip ? mClip + size_t(y) * mClipStride + x0 : nullptr;
        const uint8_t* cov = clipCover(coverage, clip, count, mScratch);
        Pixels::imageMask(mOrigin + y * mStride + size_t(x0) * mPixelBytes, mRow.data(), cov, count,
                          mChannels);
    }

  private:
    uint8_t* mOrigin;
    size_t mStride;
    uint32_t mPixelBytes, mChannels;
    const RowSource& mShading;
    float mOriginX, mOriginY;
    const uint8_t* mClip;
    uint32_t mClipStride;
    std::vector<uint8_t>& mRow;
    uint8_t mCoverage[4096];
    uint8_t mScratch[4096];
};

/// A solid color as an element of an isolated knockout group (8-bit; SolidKnockout8's loops,
/// chosen once per paint), straight into the layer's rows: a fully covered run replaces what is
/// there, any other run lerps to the color by its cover (coverage × clip).
class KnockoutSink final : public CoverageSink {
  public:
    KnockoutSink(const PixelCodec& codec, uint8_t* origin, size_t stride, uint32_t pixelBytes,
                 const uint8_t* color, const uint8_t* clip, uint32_t clipStride)
        : mPaint(codec, color), mOrigin(origin), mStride(stride), mPixelBytes(pixelBytes),
          mClip(clip), mClipStride(clipStride) {}

    void span(uint32_t y, uint32_t x0, uint32_t x1, uint32_t coverage) override {
        uint8_t* dst = row(y, x0);
        const uint32_t count = x1 - x0;
        if (mClip == nullptr) {
            if (coverage == 255) return mPaint.fill(dst, count);
            std::memset(mCover, int(coverage), count);
            return mPaint.cells(dst, mCover, count);
        }
        mPaint.cells(dst, clipCover(coverage, mClip + size_t(y) * mClipStride + x0, count, mCover),
                     count);
    }

    void cells(uint32_t y, uint32_t x0, uint32_t count, const uint8_t* coverage) override {
        const uint8_t* clip = mClip ? mClip + size_t(y) * mClipStride + x0 : nullptr;
        mPaint.cells(row(y, x0), clipCover(coverage, clip, count, mCover), count);
    }

  private:
    uint8_t* row(uint32_t y, uint32_t x0) const {
        return mOrigin + y * mStride + size_t(x0) * mPixelBytes;
    }

    SolidKnockout8 mPaint;
    uint8_t* mOrigin;
    size_t mStride;
    uint32_t mPixelBytes;
    const uint8_t* mClip;
    uint32_t mClipStride;
    uint8_t mCover[4096]; ///< a run's cover, where it is not the rasterizer's cells
};

/// Paints through the general compositor (group_compositor.h): a blend mode, or a surface
/// that keeps group alpha or shape or knocks out. Each run's source is the solid color or the
/// shaded row, times coverage × clip, which is also the run's shape.
class GeneralSink final : public CoverageSink {
  public:
    GeneralSink(TileRenderer& tile, dl::BlendMode mode, uint64_t keepInks, const uint8_t* color,
                const RowSource* shading, float originX, float originY, const uint8_t* clip,
                uint32_t clipStride, std::vector<uint8_t>& shadeRow, std::vector<float>& source,
                std::vector<float>& shape)
        : mTile(tile), mMode(mode), mKeepInks(keepInks), mShading(shading), mOriginX(originX),
          mOriginY(originY), mClip(clip), mClipStride(clipStride), mShadeRow(shadeRow),
          mSource(source), mShape(shape), mColorBytes(color) {
        if (color != nullptr) tile.codec().loadSource(color, mColor);
        // A solid color over a plain surface (one layer for the whole paint) in integers: its
        // loops chosen once, here (an isolated knockout group's are KnockoutSink's).
        const SurfaceRow row = tile.surfaceRow(0, 0);
        if (color != nullptr && tile.codec().eightBit() && hasIntegerPaint(mode, row, keepInks) &&
            !row.knockout)
            mSolid.emplace(tile.codec(), mode, color);
    }

    void span(uint32_t y, uint32_t x0, uint32_t x1, uint32_t coverage) override {
        if (mSolid && mClip == nullptr)
            return mSolid->span(mTile.surfaceRow(y, x0).pixels, x1 - x0, uint8_t(coverage));
        std::memset(mCoverage, int(coverage), x1 - x0);
        cells(y, x0, x1 - x0, mCoverage);
    }

    void cells(uint32_t y, uint32_t x0, uint32_t count, const uint8_t* coverage) override {
        const uint8_t* clip = mClip ? mClip + size_t(y) * mClipStride + x0 : nullptr;
        if (mSolid)
            return mSolid->cells(mTile.surfaceRow(y, x0).pixels, clipped(coverage, clip, count),
                                 count);
        const PixelCodec& codec = mTile.codec();
        const uint32_t n = codec.channels(), bytes = codec.pixelBytes();
        if (mSource.size() < size_t(count) * n) mSource.resize(size_t(count) * n);
        if (mShape.size() < count) mShape.resize(count);
        if (mShading != nullptr) {
            if (mShadeRow.size() < size_t(count) * bytes) mShadeRow.resize(size_t(count) * bytes);
            mShading->shadeRow(mOriginX + float(x0), mOriginY + float(y), count, mShadeRow.data());
        }
        if (codec.eightBit()) {
            // 8-bit: what the integer compositor does (most blend modes, knockout elements)
            // goes there.
            const SurfaceRow row = mTile.surfaceRow(y, x0);
            if (hasIntegerPaint(mMode, row, mKeepInks)) {
                const uint8_t* cover = clipped(coverage, clip, count);
                const uint8_t* src = mShading ? mShadeRow.data() : mColorBytes;
                compositePaintRow8(codec, mMode, row, count, src, mShading ? bytes : 0, cover);
                return;
            }
        }
        constexpr float kInv = 1.0f / 255.0f;
        float pixel[64];
        for (uint32_t i = 0; i < count; ++i) {
            float f = float(coverage[i]) * kInv;
            if (clip) f *= float(clip[i]) * kInv;
            mShape[i] = f;
            const float* p = mColor;
            if (mShading != nullptr) {
                codec.loadSource(mShadeRow.data() + size_t(i) * bytes, pixel);
                p = pixel;
            }
            float* s = mSource.data() + size_t(i) * n;
            for (uint32_t c = 0; c < n; ++c)
                s[c] = p[c] * f;
        }
        compositeRow(codec, mMode, mTile.surfaceRow(y, x0), count, mSource.data(), mShape.data(),
                     mKeepInks);
    }

  private:
    /// The integer paths' cover: `coverage` × `clip` (in mClipped), or `coverage` unclipped.
    const uint8_t* clipped(const uint8_t* coverage, const uint8_t* clip, uint32_t count) {
        return clipCover(coverage, clip, count, mClipped);
    }

    TileRenderer& mTile;
    dl::BlendMode mMode;
    uint64_t mKeepInks;
    const RowSource* mShading;
    float mOriginX, mOriginY;
    const uint8_t* mClip;
    uint32_t mClipStride;
    std::vector<uint8_t>& mShadeRow;
    std::vector<float>& mSource;
    std::vector<float>& mShape;
    float mColor[64] = {};
    const uint8_t* mColorBytes; ///< the solid color in source form, or null with a shading
    uint8_t mCoverage[4096];
    uint8_t mClipped[4096];            ///< coverage × clip, for the integer path
    std::optional<SolidPaint8> mSolid; ///< a solid color in integers over a plain surface
};

/// NChannel policies with the channel count fixed at compile time for CMYK and up to four spots
/// (the compositing loops then unroll), run time beyond.
template <typename T, typename F> void withChannels(uint32_t channels, F&& f) {
    withChannelCount(channels,
                     [&]<uint32_t N>() { f.template operator()<NChannelPixels<T, int(N)>>(); });
}

/// Calls f.template operator()<Pixels>() with the Pixels policy of `format` and `channels`.
template <typename F> void withPixels(render::PixelFormat format, uint32_t channels, F&& f) {
    switch (format) {
    case render::PixelFormat::kRgba8Premultiplied: return f.template operator()<Rgba8Pixels>();
    case render::PixelFormat::kNChannel8: return withChannels<uint8_t>(channels, f);
    case render::PixelFormat::kNChannel16: return withChannels<uint16_t>(channels, f);
    }
}

/// XORs `bytes` bytes of `row` with `mask`: with the ink mask (every ink sample all ones, alpha
/// zero) it is the NChannel readback max − Y = α·ink (paper §5.1, the complement undone).
void xorRow(uint8_t* row, const uint8_t* mask, size_t bytes) {
    for (size_t i = 0; i < bytes; ++i)
        row[i] ^= mask[i];
}

/// xorRow from a staged tile's row `src` into the target's row `dst`.
void xorCopyRow(uint8_t* __restrict dst, const uint8_t* __restrict src,
                const uint8_t* __restrict mask, size_t bytes) {
    for (size_t i = 0; i < bytes; ++i)
        dst[i] = src[i] ^ mask[i];
}

/// Writes coverage × parent clip into a new clip mask and counts full and empty pixels.
class ClipSink final : public CoverageSink {
  public:
    ClipSink(uint8_t* mask, const uint8_t* parent, uint32_t stride)
        : mMask(mask), mParent(parent), mStride(stride) {}

    void span(uint32_t y, uint32_t x0, uint32_t x1, uint32_t coverage) override {
        uint8_t* m = mMask + size_t(y) * mStride;
        if (mParent == nullptr) {
            std::memset(m + x0, int(coverage), x1 - x0);
            if (coverage == 255) mFull += x1 - x0;
            mAny = true;
            return;
        }
        const uint8_t* p = mParent + size_t(y) * mStride;
        for (uint32_t x = x0; x < x1; ++x)
            record(m[x] = uint8_t(render::div255(coverage * p[x])));
    }

    void cells(uint32_t y, uint32_t x0, uint32_t count, const uint8_t* coverage) override {
        uint8_t* m = mMask + size_t(y) * mStride + x0;
        const uint8_t* p = mParent ? mParent + size_t(y) * mStride + x0 : nullptr;
        for (uint32_t i = 0; i < count; ++i)
            record(m[i] = p ? uint8_t(render::div255(coverage[i] * p[i])) : coverage[i]);
    }

    uint64_t full() const { return mFull; }
    bool any() const { return mAny; }

  private:
    void record(uint8_t v) {
        mFull += v == 255;
        mAny |= v != 0;
    }
    uint8_t* mMask;
    const uint8_t* mParent;
    uint32_t mStride;
    uint64_t mFull = 0;
    bool mAny = false;
};

} // namespace

void TileRenderer::pushClip(const PreparedCommand& command, uint32_t width, uint32_t height,
                            bool antialias) {
    if (mClips.size() <= mDepth + 1) mClips.resize(mDepth + 2);
    const Clip& parent = mClips[mDepth];
    Clip& clip = mClips[++mDepth];
    if (parent.kind == Clip::Kind::kNone) {
        clip.kind = Clip::Kind::kNone;
        return;
    }
    clip.mask.resize(size_t(width) * height);
    std::memset(clip.mask.data(), 0, clip.mask.size());
    const uint8_t* parentMask = parent.kind == Clip::Kind::kMask ? parent.mask.data() : nullptr;
    ClipSink sink(clip.mask.data(), parentMask, width);
    mRaster.addPath(command.geometry, mOriginX, mOriginY, command.geometryBounds);
    mRaster.sweep(command.rule, antialias, sink);
    if (!sink.any())
        clip.kind = Clip::Kind::kNone;
    else if (parentMask == nullptr && sink.full() == uint64_t(width) * height)
        clip.kind = Clip::Kind::kAll;
    else
        clip.kind = Clip::Kind::kMask;
}

SurfaceRow TileRenderer::surfaceRow(uint32_t y, uint32_t x0) {
    SurfaceRow row;
    const size_t at = size_t(y) * mWidth + x0;
    if (mTopLayer == nullptr) {
        row.pixels = mBaseOrigin + y * mBaseStride + size_t(x0) * mPixelBytes;
        if (mPaper) row.alpha = mPaperAlpha.data() + at;
        return row;
    }
    Layer& layer = *mTopLayer;
    row.pixels = layer.pixels.data() + at * mPixelBytes;
    if (layer.nonIsolated) row.alpha = layer.alpha.data() + at;
    if (layer.keepsShape) row.shape = layer.shape.data() + at;
    row.knockout = layer.knockout;
    if (layer.backdrop != nullptr)
        row.backdrop = layer.backdrop + y * layer.backdropStride + size_t(x0) * mPixelBytes;
    return row;
}

bool TileRenderer::surfaceNeedsGeneral() const {
    if (mLayerDepth == 0) return mPaper;
    const Layer& layer = mLayers[mLayerDepth - 1];
    return layer.nonIsolated || layer.keepsShape || layer.knockout;
}

void TileRenderer::clearPixels(uint8_t* row, uint32_t x0, uint32_t count) {
    // Transparent (DESIGN: pixel conventions): RGBA all zero; NChannel inks at 1 — no ink — and
    // alpha 0, the paper's complemented clear (§5.1), which is the ink mask's bytes.
    const size_t bytes = size_t(count) * mPixelBytes;
    if (render::isNChannel(mFormat))
        render::detail::copyBytes(row, mInkMask.data() + size_t(x0) * mPixelBytes, bytes);
    else
        std::memset(row, 0, bytes);
}

void TileRenderer::clearRect(uint8_t* pixels, uint32_t x0, uint32_t y0, uint32_t x1, uint32_t y1) {
    const size_t rowBytes = size_t(mWidth) * mPixelBytes;
    for (uint32_t y = y0; y < y1; ++y)
        clearPixels(pixels + y * rowBytes + size_t(x0) * mPixelBytes, x0, x1 - x0);
}

void TileRenderer::beginGroup(const PreparedCommand& command, uint32_t index) {
    if (mLayers.size() <= mLayerDepth) mLayers.resize(mLayerDepth + 1);
    Layer& layer = mLayers[mLayerDepth];
    const size_t pixels = size_t(mWidth) * mHeight;
    const size_t rowBytes = size_t(mWidth) * mPixelBytes;
    layer.pixels.resize(pixels * mPixelBytes);
    // A main-list group touches only its bounds (the union of what it draws, PreparedScene);
    // a group in a soft mask's content is not bounded there and takes the tile.
    layer.x0 = layer.y0 = 0;
    layer.x1 = mWidth;
    layer.y1 = mHeight;
    if (index < mScene->geometry().mainSize()) {
        const dl::Rect& b = mScene->bounds(index);
        auto clampTo = [](float v, uint32_t n) { return uint32_t(std::clamp(v, 0.0f, float(n))); };
        layer.x0 = clampTo(std::floor(b.x0 - mOriginX) - 1, mWidth);
        layer.y0 = clampTo(std::floor(b.y0 - mOriginY) - 1, mHeight);
        layer.x1 = std::max(layer.x0, clampTo(std::ceil(b.x1 - mOriginX) + 1, mWidth));
        layer.y1 = std::max(layer.y0, clampTo(std::ceil(b.y1 - mOriginY) + 1, mHeight));
    }
    layer.opacity = command.opacity;
    layer.blend = command.blend;
    layer.nonIsolated = command.nonIsolated;
    layer.knockout = command.knockout;
    layer.keepsShape = command.keepsShape;
    layer.softMask = command.softMask;
    layer.backdrop = nullptr;
    layer.backdropStride = 0;
    if (command.nonIsolated) {
        // The initial backdrop (§11.4.8): the parent's current pixels, or — inside a knockout
        // group — the knockout group's own initial backdrop (§11.4.6: every element of a
        // knockout group, a nested group included, starts from it).
        if (mLayerDepth == 0) {
            layer.backdrop = mBaseOrigin;
            layer.backdropStride = mBaseStride;
        } else if (const Layer& parent = mLayers[mLayerDepth - 1]; parent.knockout) {
            layer.backdrop = parent.backdrop;
            layer.backdropStride = parent.backdropStride;
        } else {
            layer.backdrop = parent.pixels.data();
            layer.backdropStride = rowBytes;
        }
        layer.alpha.resize(pixels);
    }
    if (command.keepsShape) layer.shape.resize(pixels);
    // A main-list group's layer is made ready where it is painted, as it is (touchRow); an RGB
    // group's is drawn whole, by a renderer of its own.
    layer.lazy = index < mScene->geometry().mainSize() && command.rgbGroup == dl::kNone;
    if (layer.lazy) {
        layer.readyX0.resize(mHeight);
        layer.readyX1.resize(mHeight);
        std::fill(layer.readyX0.begin() + layer.y0, layer.readyX0.begin() + layer.y1, 0u);
        std::fill(layer.readyX1.begin() + layer.y0, layer.readyX1.begin() + layer.y1, 0u);
    } else {
        for (uint32_t y = layer.y0; y < layer.y1; ++y)
            initLayerRow(layer, y, layer.x0, layer.x1);
    }
    setLayerDepth(mLayerDepth + 1);
}

void TileRenderer::initLayerRow(Layer& layer, uint32_t y, uint32_t x0, uint32_t x1) {
    const size_t at = size_t(y) * mWidth + x0;
    const size_t offset = size_t(x0) * mPixelBytes, bytes = size_t(x1 - x0) * mPixelBytes;
    uint8_t* row = layer.pixels.data() + size_t(y) * mWidth * mPixelBytes + offset;
    // A non-isolated group starts as its backdrop (§11.4.8); a knockout group composites each
    // element with that initial backdrop, or with transparent when isolated (§11.4.6).
    if (layer.backdrop != nullptr)
        render::detail::copyBytes(row, layer.backdrop + y * layer.backdropStride + offset, bytes);
    else
        clearPixels(row, x0, x1 - x0);
    if (layer.nonIsolated) std::fill_n(layer.alpha.data() + at, x1 - x0, 0.0f);
    if (layer.keepsShape) std::fill_n(layer.shape.data() + at, x1 - x0, 0.0f);
}

void TileRenderer::touchLayerRow(uint32_t depth, uint32_t y, uint32_t x0, uint32_t x1) {
    Layer& layer = mLayers[depth];
    if (!layer.lazy || y < layer.y0 || y >= layer.y1) return;
    // Whole blocks of kReadyBlock columns: a paint's edge cells and span in one row, which come
    // one after the other, then mostly find their columns ready.
    x0 = std::max(x0 & ~(kReadyBlock - 1), layer.x0);
    x1 = std::min((x1 + kReadyBlock - 1) & ~(kReadyBlock - 1), layer.x1);
    uint32_t &a = layer.readyX0[y], &b = layer.readyX1[y];
    if (x0 >= x1 || (a < b && x0 >= a && x1 <= b)) return;
    // Its backdrop is read from the layer below (a knockout parent's backdrop is that one's
    // own, below it again): that part of it must be ready first.
    if (layer.backdrop != nullptr && depth > 0) touchLayerRow(depth - 1, y, x0, x1);
    if (a >= b) {
        initLayerRow(layer, y, x0, x1);
        a = x0;
        b = x1;
        return;
    }
    // The ready columns stay one run: a gap between them and the new ones is made ready too.
    if (x0 < a) {
        initLayerRow(layer, y, x0, a);
        a = x0;
    }
    if (x1 > b) {
        initLayerRow(layer, y, b, x1);
        b = x1;
    }
}

void TileRenderer::endGroup() {
    // The mask is rendered above the open layer, then the layer composites through it.
    if (Layer& top = mLayers[mLayerDepth - 1]; top.softMask != dl::kNone)
        renderSoftMask(top.softMask, top);
    setLayerDepth(mLayerDepth - 1);
    const Layer& layer = mLayers[mLayerDepth];
    if (layer.nonIsolated || layer.keepsShape || layer.blend != dl::BlendMode::kNormal ||
        layer.softMask != dl::kNone || surfaceNeedsGeneral())
        return compositeLayer(layer);
    // Normal blend: the group's result is composited like one object, with its constant
    // opacity as the source's alpha (PDF 32000-1 §11.4.8, §11.6.4.4).
    uint8_t* dst = surface();
    const size_t stride = surfaceStride();
    withPixels(mFormat, mChannels, [&]<typename Pixels>() {
        forEachCompositeRow(layer, [&](uint32_t y, uint32_t x0, uint32_t x1) {
            const size_t offset = size_t(x0) * mPixelBytes;
            Pixels::layer(dst + y * stride + offset,
                          layer.pixels.data() + size_t(y) * mWidth * mPixelBytes + offset, x1 - x0,
                          layer.opacity, mChannels);
        });
    });
}

void TileRenderer::compositeLayer(const Layer& layer) {
    if (mCodec.eightBit() && !layer.nonIsolated && !layer.keepsShape &&
        layer.softMask == dl::kNone && hasIntegerBlend(layer.blend) && layer.y0 < layer.y1) {
        // What most blend groups are, an isolated layer with a separable mode over a plain
        // surface, composites in integers, row by row.
        const SurfaceRow first = surfaceRow(layer.y0, layer.x0);
        if (first.alpha == nullptr && first.shape == nullptr && !first.knockout) {
            forEachCompositeRow(layer, [&](uint32_t y, uint32_t x0, uint32_t x1) {
                compositeLayerRow8(mCodec, layer.blend, surfaceRow(y, x0).pixels,
                                   layer.pixels.data() + (size_t(y) * mWidth + x0) * mPixelBytes,
                                   x1 - x0, layer.opacity);
            });
            return;
        }
    }
    const uint32_t n = mChannels;
    const float opacity = float(layer.opacity) / 255.0f;
    mSourceRow.resize(size_t(mWidth) * n);
    mShapeRow.resize(mWidth);
    float backdrop[64];
    forEachCompositeRow(layer, [&](uint32_t y, uint32_t x0, uint32_t x1) {
        const size_t rowStart = size_t(y) * mWidth;
        const uint32_t alphaBytes = render::bytesPerChannel(mFormat);
        for (uint32_t x = x0; x < x1; ++x) {
            float* p = mSourceRow.data() + size_t(x - x0) * n;
            const uint8_t* pixel = layer.pixels.data() + (rowStart + x) * mPixelBytes;
            // Where an isolated group painted nothing it adds nothing (without a shape to keep
            // its parent neither knocks out nor keeps one): compositeRow skips alpha 0.
            if (!layer.nonIsolated && !layer.keepsShape && pixel[mPixelBytes - 1] == 0 &&
                (alphaBytes == 1 || pixel[mPixelBytes - 2] == 0)) {
                p[n - 1] = 0.0f;
                mShapeRow[x - x0] = 1.0f;
                continue;
            }
            mCodec.loadSurface(pixel, p);
            if (layer.nonIsolated) {
                // The backdrop removed (§11.4.8, paper eq. 4): with Pn the layer, P0 its initial
                // backdrop and αg the group alpha, the group's own result is
                // Pg = Pn − (1 − αg)·P0 with alpha αg.
                const float ag = layer.alpha[rowStart + x];
                if (layer.backdrop != nullptr) {
                    mCodec.loadSurface(layer.backdrop + y * layer.backdropStride +
                                           size_t(x) * mPixelBytes,
                                       backdrop);
                    for (uint32_t c = 0; c + 1 < n; ++c)
                        p[c] = std::clamp(p[c] - (1.0f - ag) * backdrop[c], 0.0f, ag);
                }
                p[n - 1] = ag;
            }
            // A soft mask scales the result's opacity, not its shape (§11.6.5.1, §11.4.8).
            const float scale =
                layer.softMask != dl::kNone ? opacity * layer.mask[rowStart + x] : opacity;
            for (uint32_t c = 0; c < n; ++c)
                p[c] *= scale;
            mShapeRow[x - x0] = layer.keepsShape ? layer.shape[rowStart + x] : 1.0f;
        }
        compositeRow(mCodec, layer.blend, surfaceRow(y, x0), x1 - x0, mSourceRow.data(),
                     mShapeRow.data());
    });
}

namespace {

/// PDF's luminosity (§11.6.5.2, the Lum of §11.3.5.3) or CSS Masking's luminance (§7.2).
struct LuminosityWeights {
    explicit LuminosityWeights(dl::SoftMaskKind kind) {
        if (kind == dl::SoftMaskKind::kLuminance) {
            r = 0.2125f;
            g = 0.7154f;
            b = 0.0721f;
        }
    }
    float r = 0.3f, g = 0.59f, b = 0.11f;
};

/// A mask value from the group's alpha or luminosity `v`, through the transfer function.
float maskValue(const scene::PreparedSoftMask& mask, float v) {
    v = std::clamp(v, 0.0f, 1.0f);
    return mask.transfer.empty() ? v : mask.transfer[uint32_t(std::lround(v * 255.0f))];
}

} // namespace

void TileRenderer::renderSoftMask(uint32_t index, Layer& masked) {
    // The mask's group (§11.6.5.2) is drawn like a page of its own in a layer above the masked
    // group: the clip in force does not apply to it (a fresh clip level), an alpha mask starts
    // transparent, a luminosity mask starts as its opaque backdrop color BC.
    const scene::PreparedSoftMask& mask = mScene->geometry().softMask(index);
    if (mask.rgbContent) return renderRgbMask(mask, masked);
    if (mClips.size() <= mDepth + 1) mClips.resize(mDepth + 2);
    mClips[++mDepth].kind = Clip::Kind::kAll;
    if (mLayers.size() <= mLayerDepth) mLayers.resize(mLayerDepth + 1);
    Layer& layer = mLayers[mLayerDepth];
    const size_t pixels = size_t(mWidth) * mHeight;
    layer.pixels.resize(pixels * mPixelBytes);
    layer.opacity = 255;
    layer.blend = dl::BlendMode::kNormal;
    layer.nonIsolated = layer.knockout = layer.keepsShape = false;
    layer.softMask = dl::kNone;
    layer.backdrop = nullptr;
    layer.lazy = false;
    // Only the masked group's rectangle is read back; the content may draw anywhere.
    layer.x0 = 0;
    layer.y0 = 0;
    layer.x1 = mWidth;
    layer.y1 = mHeight;
    const bool luminosity = mask.kind != dl::SoftMaskKind::kAlpha;
    const LuminosityWeights w(mask.kind);
    if (luminosity) {
        for (uint32_t y = masked.y0; y < masked.y1; ++y)
            render::detail::fillPixels(layer.pixels.data() +
                                           (size_t(y) * mWidth + masked.x0) * mPixelBytes,
                                       mask.backdrop.data(), mPixelBytes, masked.x1 - masked.x0);
    } else {
        clearRect(layer.pixels.data(), masked.x0, masked.y0, masked.x1, masked.y1);
    }
    setLayerDepth(mLayerDepth + 1);
    const dl::Rect tile{mOriginX, mOriginY, mOriginX + float(mWidth), mOriginY + float(mHeight)};
    for (uint32_t i = mask.first; i < mask.first + mask.count; ++i) {
        const PreparedCommand& c = mScene->command(i);
        // Paints outside the tile draw nothing; clips and groups keep the stacks balanced.
        const bool paints =
            c.tag == dl::CommandTag::kFillPath || c.tag == dl::CommandTag::kStrokePath ||
            c.tag == dl::CommandTag::kDrawImage || c.tag == dl::CommandTag::kDrawImageMask;
        if (paints && c.geometryBounds.intersect(tile).isEmpty()) continue;
        draw(i);
    }
    // Mask values: the group's alpha, or the luminosity of its color over BC (§11.6.5.2),
    // through the transfer function.
    std::vector<float>& out = masked.mask;
    out.resize(pixels);
    const uint32_t n = mChannels;
    float p[64];
    const bool nchannel = render::isNChannel(mFormat);
    for (uint32_t y = masked.y0; y < masked.y1; ++y)
        for (uint32_t x = masked.x0; x < masked.x1; ++x) {
            const size_t i = size_t(y) * mWidth + x;
            mCodec.loadSurface(layer.pixels.data() + i * mPixelBytes, p);
            float v = p[n - 1];
            if (luminosity) {
                // Over opaque BC the result is opaque: P is the color. NChannel (a CMYK group):
                // §11.6.5.2's DeviceCMYK formula from the stored complements, Y = 0.30 (1 − C)
                // (1 − K) + 0.59 (1 − M)(1 − K) + 0.11 (1 − Y)(1 − K); spots do not count.
                const float lum = w.r * p[0] + w.g * p[1] + w.b * p[2];
                v = nchannel ? lum * p[3] : lum;
            }
            out[i] = maskValue(mask, v);
        }
    setLayerDepth(mLayerDepth - 1);
    --mDepth;
}

void TileRenderer::renderNested(const SceneGeometry& geometry, const uint8_t* backdrop) {
    if (!mNestedRenderer) {
        mNestedRenderer = std::make_unique<TileRenderer>();
        mNestedScene = std::make_unique<PreparedScene>();
    }
    // One tile: this one, in device pixels.
    const uint32_t side = std::max(mWidth, mHeight);
    mNestedScene->prepare(geometry, {int32_t(mOriginX), int32_t(mOriginY), mWidth, mHeight}, side);
    mNestedPixels.resize(size_t(mWidth) * mHeight * 4);
    const render::RenderTarget target{render::PixelFormat::kRgba8Premultiplied,
                                      mWidth,
                                      mHeight,
                                      size_t(mWidth) * 4,
                                      mNestedPixels.data(),
                                      {}};
    mNestedRenderer->render(*mNestedScene, 0, target, side, mAntialias, backdrop);
}

void TileRenderer::renderRgbGroup(uint32_t index) {
    const scene::PreparedRgbGroup& group = mScene->geometry().rgbGroup(index);
    mSkipUntil = group.end;
    Layer& layer = mLayers[mLayerDepth - 1];
    const Clip& clip = top();
    if (clip.kind == Clip::Kind::kNone) return; // clipped away: the layer stays transparent
    renderNested(*group.content, nullptr);
    // The clip in force scales what the group drew (its paints would each have been clipped:
    // the same away from the clip's antialiased edge).
    if (clip.kind == Clip::Kind::kMask)
        for (uint32_t y = layer.y0; y < layer.y1; ++y)
            for (uint32_t x = layer.x0; x < layer.x1; ++x) {
                const size_t i = size_t(y) * mWidth + x;
                uint8_t* px = mNestedPixels.data() + i * 4;
                for (int c = 0; c < 4; ++c)
                    px[c] = uint8_t(render::div255(uint32_t(px[c]) * clip.mask[i]));
            }
    for (uint32_t y = layer.y0; y < layer.y1; ++y) {
        const size_t at = size_t(y) * mWidth + layer.x0;
        mScene->geometry().surfaceFromRgba(mNestedPixels.data() + at * 4, layer.x1 - layer.x0,
                                           layer.pixels.data() + at * mPixelBytes, mRgbaConversion);
    }
}

void TileRenderer::renderRgbMask(const scene::PreparedSoftMask& mask, Layer& masked) {
    renderNested(*mask.rgbContent, mask.rgbBackdrop.data());
    // Over opaque BC the result is opaque: the bytes are the color.
    const LuminosityWeights w(mask.kind);
    std::vector<float>& out = masked.mask;
    out.resize(size_t(mWidth) * mHeight);
    for (uint32_t y = masked.y0; y < masked.y1; ++y)
        for (uint32_t x = masked.x0; x < masked.x1; ++x) {
            const size_t i = size_t(y) * mWidth + x;
            const uint8_t* rgb = mNestedPixels.data() + i * 4;
            out[i] = maskValue(mask, (w.r * rgb[0] + w.g * rgb[1] + w.b * rgb[2]) / 255.0f);
        }
}

void TileRenderer::removePaper() {
    // The page group is non-isolated over opaque paper (P0 = 1 in every additive channel):
    // Pg = Pn − (1 − αg), alpha αg (§11.4.8). For NChannel the stored Y = Pg + (1 − αg) is Pn
    // again: only alpha changes.
    const uint32_t n = mChannels;
    float p[64];
    for (uint32_t y = 0; y < mHeight; ++y) {
        uint8_t* row = mBaseOrigin + y * mBaseStride;
        for (uint32_t x = 0; x < mWidth; ++x) {
            uint8_t* pixel = row + size_t(x) * mPixelBytes;
            const float ag = mPaperAlpha[size_t(y) * mWidth + x];
            mCodec.loadSurface(pixel, p);
            for (uint32_t c = 0; c + 1 < n; ++c)
                p[c] -= 1.0f - ag;
            p[n - 1] = ag;
            mCodec.storeSurface(p, pixel);
        }
    }
}

void TileRenderer::clearRows(uint8_t* origin, size_t stride) {
    for (uint32_t y = 0; y < mHeight; ++y)
        clearPixels(origin + y * stride, 0, mWidth);
}

void TileRenderer::prepareInkMask() {
    const size_t rowBytes = size_t(mWidth) * mPixelBytes;
    // Keyed on the layout, not the size alone: 10 channels of 8 bits and 5 of 16 share a size.
    if (!render::isNChannel(mFormat) || (mInkMask.size() == rowBytes && mInkMaskFormat == mFormat &&
                                         mInkMaskPixelBytes == mPixelBytes))
        return;
    mInkMaskFormat = mFormat;
    mInkMaskPixelBytes = mPixelBytes;
    mInkMask.assign(rowBytes, 0xFF);
    const uint32_t alphaBytes = render::bytesPerChannel(mFormat);
    for (size_t p = 0; p < mWidth; ++p)
        std::memset(mInkMask.data() + p * mPixelBytes + mPixelBytes - alphaBytes, 0, alphaBytes);
}

void TileRenderer::paint(const SceneGeometry& geometry, const PreparedCommand& command,
                         bool antialias) {
    antialias = antialias && !command.aliased;
    const Clip& clip = top();
    if (clip.kind == Clip::Kind::kNone || command.geometry.points.empty()) return;
    const uint8_t* clipMask = clip.kind == Clip::Kind::kMask ? clip.mask.data() : nullptr;
    if (command.blend != dl::BlendMode::kNormal || command.keepInks != 0 || surfaceNeedsGeneral()) {
        const RowSource* shading = geometry.rowSource(command);
        if (shading == nullptr && command.paint == dl::kNone) return;
        const uint8_t* color = shading == nullptr ? geometry.color(command.paint) : nullptr;
        // A transparent object still knocks out what is under it in a knockout group.
        const bool knockout = mTopLayer != nullptr && mTopLayer->knockout;
        if (color != nullptr && isTransparent(color) && !knockout) return;
        mRaster.addPath(command.geometry, mOriginX, mOriginY, command.geometryBounds);
        if (color != nullptr && knockout && mCodec.eightBit() &&
            hasIntegerPaint(command.blend, surfaceRow(0, 0), command.keepInks)) {
            KnockoutSink sink(mCodec, surface(), surfaceStride(), mPixelBytes, color, clipMask,
                              mWidth);
            return sweep(command.rule, antialias, sink);
        }
        GeneralSink sink(*this, command.blend, command.keepInks, color, shading, mOriginX, mOriginY,
                         clipMask, mWidth, mShadeRow, mSourceRow, mShapeRow);
        sweep(command.rule, antialias, sink);
        return;
    }
    if (const RowSource* shading = geometry.rowSource(command)) {
        mRaster.addPath(command.geometry, mOriginX, mOriginY, command.geometryBounds);
        withPixels(mFormat, mChannels, [&]<typename Pixels>() {
            ShadedSink<Pixels> sink(surface(), surfaceStride(), mPixelBytes, mChannels, *shading,
                                    mOriginX, mOriginY, clipMask, mWidth, mShadeRow);
            sweep(command.rule, antialias, sink);
        });
        return;
    }
    if (command.paint == dl::kNone) return; // an image that paints nothing
    const uint8_t* color = geometry.color(command.paint);
    if (isTransparent(color)) return;
    mRaster.addPath(command.geometry, mOriginX, mOriginY, command.geometryBounds);
    withPixels(mFormat, mChannels, [&]<typename Pixels>() {
        SolidSink<Pixels> sink(surface(), surfaceStride(), mPixelBytes, mChannels, color, clipMask,
                               mWidth);
        sweep(command.rule, antialias, sink);
    });
}

void TileRenderer::sweep(dl::FillRule rule, bool antialias, CoverageSink& sink) {
    mRaster.sweep(rule, antialias, sink, surfaceIsLazy() ? this : nullptr);
}

bool TileRenderer::isTransparent(const uint8_t* pixel) const {
    // Premultiplied: alpha 0 means every sample is 0 (alpha is the last channel).
    const uint8_t* alpha = pixel + mPixelBytes - bytesPerChannel(mFormat);
    return alpha[0] == 0 && (mFormat != render::PixelFormat::kNChannel16 || alpha[1] == 0);
}

void TileRenderer::draw(uint32_t index) {
    const PreparedCommand& command = mScene->command(index);
    switch (command.tag) {
    case dl::CommandTag::kFillPath:
    case dl::CommandTag::kStrokePath:
    case dl::CommandTag::kFillShading:
    case dl::CommandTag::kDrawImage:
    case dl::CommandTag::kDrawImageMask: paint(mScene->geometry(), command, mAntialias); break;
    case dl::CommandTag::kBeginGroup:
        if (command.elided) break;
        beginGroup(command, index);
        if (command.rgbGroup != dl::kNone) renderRgbGroup(command.rgbGroup);
        break;
    case dl::CommandTag::kEndGroup:
        if (!command.elided) endGroup();
        break;
    case dl::CommandTag::kPushClipPath:
    case dl::CommandTag::kPushClipStroke: pushClip(command, mWidth, mHeight, mAntialias); break;
    case dl::CommandTag::kPopClip: --mDepth; break;
    default: break; // checkSupported() refuses the rest
    }
}

void TileRenderer::render(const PreparedScene& scene, uint32_t tile,
                          const render::RenderTarget& target, uint32_t tileSize, bool antialias,
                          const uint8_t* backdrop, bool sharedTarget) {
    const uint32_t column = tile % scene.tileColumns(), row = tile / scene.tileColumns();
    const uint32_t x0 = column * tileSize, y0 = row * tileSize;
    mWidth = std::min(tileSize, target.width - x0);
    mHeight = std::min(tileSize, target.height - y0);
    mOriginX = float(scene.regionX() + int32_t(x0));
    mOriginY = float(scene.regionY() + int32_t(y0));
    mFormat = target.format;
    mChannels = target.channels();
    mPixelBytes = uint32_t(target.bytesPerPixel());
    uint8_t* const targetOrigin = target.row(y0) + size_t(x0) * mPixelBytes;
    const size_t rowBytes = size_t(mWidth) * mPixelBytes;
    // A tile of a target that other threads draw too is drawn in this thread's own buffer and
    // copied out once (the readback's pass), unless that buffer would be over
    // kMaxStagedTileBytes. Drawn in place, two threads on the tiles of one image slowed each
    // other down: NChannel 8-bit cmyk + 2 spots, boston at 4K, 19.3 ms in place against
    // 12.1 ms staged (one thread: 22.8 ms).
    const bool staged = sharedTarget && rowBytes * mHeight <= kMaxStagedTileBytes;
    if (staged) {
        if (mStage.size() < rowBytes * mHeight) mStage.resize(rowBytes * mHeight);
        mBaseOrigin = mStage.data();
        mBaseStride = rowBytes;
    } else {
        mBaseOrigin = targetOrigin;
        mBaseStride = target.strideBytes;
    }
    prepareInkMask();
    mCodec = PixelCodec(mFormat, mChannels);
    mPaper = scene.geometry().paperBackdrop();
    if (scene.bin(tile).empty() && !mPaper && backdrop == nullptr &&
        scene.geometry().display() == nullptr) {
        // Nothing touches the tile (a page's margins): its pixels are transparent, all zero in
        // every format once NChannel's complement is undone, so the clear and the complement
        // pass over it collapse into one fill.
        for (uint32_t y = 0; y < mHeight; ++y)
            std::memset(targetOrigin + y * target.strideBytes, 0, rowBytes);
        return;
    }
    if (backdrop != nullptr) {
        for (uint32_t y = 0; y < mHeight; ++y)
            render::detail::fillPixels(mBaseOrigin + y * mBaseStride, backdrop, mPixelBytes,
                                       mWidth);
    } else if (mPaper) {
        // Opaque paper: every additive channel and alpha at 1, in every working format.
        for (uint32_t y = 0; y < mHeight; ++y)
            std::memset(mBaseOrigin + y * mBaseStride, 0xFF, size_t(mWidth) * mPixelBytes);
        mPaperAlpha.assign(size_t(mWidth) * mHeight, 0.0f);
    } else {
        clearRows(mBaseOrigin, mBaseStride);
    }
    setLayerDepth(0);
    // The layer pool holds the scene's deepest nesting of non-trivial groups, and one more for
    // a soft mask drawn above the innermost; it keeps its buffers across tiles and jobs. Only a
    // soft mask's content nesting groups of its own grows it further while drawing.
    if (const size_t layers = size_t(scene.geometry().groupNesting()) + 1; mLayers.size() < layers)
        mLayers.resize(layers);
    mRaster.reset(mWidth, mHeight);
    if (mClips.empty()) mClips.resize(1);
    mClips[0].kind = Clip::Kind::kAll;
    mDepth = 0;
    mScene = &scene;
    mAntialias = antialias;
    mSkipUntil = 0;
    for (uint32_t index : scene.bin(tile))
        if (index >= mSkipUntil) draw(index);
    if (mPaper) removePaper();
    // RGB into its display space, on the final pixels of the tile (paper §5).
    if (const render::DisplayTransform* display = scene.geometry().display())
        for (uint32_t y = 0; y < mHeight; ++y)
            display->apply(mBaseOrigin + y * mBaseStride, mWidth);
    for (uint32_t y = 0; y < mHeight; ++y) {
        uint8_t* const row = mBaseOrigin + y * mBaseStride;
        uint8_t* const out = targetOrigin + y * target.strideBytes;
        if (render::isNChannel(mFormat)) {
            if (staged)
                xorCopyRow(out, row, mInkMask.data(), rowBytes);
            else
                xorRow(row, mInkMask.data(), rowBytes);
        } else if (staged) {
            std::memcpy(out, row, rowBytes);
        }
    }
}

} // namespace tessera::cpu
