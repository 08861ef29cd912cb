#include "tile_renderer.h"

#include "tessera/render/composite.h"

#include <cstring>

namespace tessera::cpu {
namespace {

/// Composites a premultiplied solid color through coverage, and through the clip mask if any.
class SolidSink final : public CoverageSink {
public:
    SolidSink(uint8_t* origin, size_t stride, const uint8_t* color, const uint8_t* clip,
              uint32_t clipStride)
        : mOrigin(origin), mStride(stride), mColor(color), mClip(clip), mClipStride(clipStride) {}

    void span(uint32_t y, uint32_t x0, uint32_t x1, uint32_t coverage) override {
        uint8_t* dst = mOrigin + y * mStride + size_t(x0) * 4;
        if (mClip == nullptr) return render::compositeSrcOverSolidSpan(dst, x1 - x0, mColor, coverage);
        const uint8_t* clip = mClip + size_t(y) * mClipStride + x0;
        for (uint32_t i = 0; i < x1 - x0; ++i) mScratch[i] = uint8_t(render::div255(coverage * clip[i]));
        render::compositeSrcOverSolidMask(dst, mScratch, x1 - x0, mColor);
    }

    void cells(uint32_t y, uint32_t x0, uint32_t count, const uint8_t* coverage) override {
        uint8_t* dst = mOrigin + y * mStride + size_t(x0) * 4;
        if (mClip == nullptr) return render::compositeSrcOverSolidMask(dst, coverage, count, mColor);
        const uint8_t* clip = mClip + size_t(y) * mClipStride + x0;
        for (uint32_t i = 0; i < count; ++i) mScratch[i] = uint8_t(render::div255(coverage[i] * clip[i]));
        render::compositeSrcOverSolidMask(dst, mScratch, count, mColor);
    }

private:
    uint8_t* mOrigin;
    size_t mStride;
    const uint8_t* mColor;
    const uint8_t* mClip;
    uint32_t mClipStride;
    uint8_t mScratch[4096];
};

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
        for (uint32_t x = x0; x < x1; ++x) record(m[x] = uint8_t(render::div255(coverage * p[x])));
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
    mRaster.addPath(command.geometry, mOriginX, mOriginY);
    mRaster.sweep(command.rule, antialias, sink);
    if (!sink.any()) clip.kind = Clip::Kind::kNone;
    else if (parentMask == nullptr && sink.full() == uint64_t(width) * height) clip.kind = Clip::Kind::kAll;
    else clip.kind = Clip::Kind::kMask;
}

void TileRenderer::beginGroup(const PreparedCommand& command) {
    if (mLayers.size() <= mLayerDepth) mLayers.resize(mLayerDepth + 1);
    Layer& layer = mLayers[mLayerDepth++];
    layer.pixels.assign(size_t(mWidth) * mHeight * 4, 0);
    layer.opacity = command.opacity;
}

void TileRenderer::endGroup() {
    // Normal blend: the group's result is composited like one object, with its constant
    // opacity as the source's alpha (PDF 32000-1 §11.4.8, §11.6.4.4). Isolated and
    // non-isolated groups agree when every element inside uses Normal (checkSupported).
    const Layer& layer = mLayers[--mLayerDepth];
    uint8_t* dst = surface();
    const size_t stride = surfaceStride();
    for (uint32_t y = 0; y < mHeight; ++y)
        render::compositeSrcOverImage(dst + y * stride, layer.pixels.data() + size_t(y) * mWidth * 4,
                                      mWidth, layer.opacity);
}

void TileRenderer::paint(const PreparedCommand& command, bool antialias) {
    const Clip& clip = top();
    if (clip.kind == Clip::Kind::kNone || command.color[3] == 0) return;
    SolidSink sink(surface(), surfaceStride(), command.color.data(),
                   clip.kind == Clip::Kind::kMask ? clip.mask.data() : nullptr, mWidth);
    mRaster.addPath(command.geometry, mOriginX, mOriginY);
    mRaster.sweep(command.rule, antialias, sink);
}

void TileRenderer::render(const PreparedScene& scene, uint32_t tile, const render::RenderTarget& target,
                          uint32_t tileSize, bool antialias) {
    const uint32_t column = tile % scene.tileColumns(), row = tile / scene.tileColumns();
    const uint32_t x0 = column * tileSize, y0 = row * tileSize;
    mWidth = std::min(tileSize, target.width - x0);
    mHeight = std::min(tileSize, target.height - y0);
    mOriginX = float(scene.regionX() + int32_t(x0));
    mOriginY = float(scene.regionY() + int32_t(y0));
    mBaseOrigin = target.row(y0) + size_t(x0) * 4;
    mBaseStride = target.strideBytes;
    for (uint32_t y = 0; y < mHeight; ++y) std::memset(mBaseOrigin + y * mBaseStride, 0, size_t(mWidth) * 4);
    mLayerDepth = 0;
    mRaster.reset(mWidth, mHeight);
    if (mClips.empty()) mClips.resize(1);
    mClips[0].kind = Clip::Kind::kAll;
    mDepth = 0;
    for (uint32_t index : scene.bin(tile)) {
        const PreparedCommand& command = scene.command(index);
        switch (command.tag) {
        case dl::CommandTag::kFillPath:
        case dl::CommandTag::kStrokePath: paint(command, antialias); break;
        case dl::CommandTag::kBeginGroup: beginGroup(command); break;
        case dl::CommandTag::kEndGroup: endGroup(); break;
        case dl::CommandTag::kPushClipPath:
        case dl::CommandTag::kPushClipStroke: pushClip(command, mWidth, mHeight, antialias); break;
        case dl::CommandTag::kPopClip: --mDepth; break;
        default: break; // checkSupported() rejects the rest
        }
    }
}

} // namespace tessera::cpu
