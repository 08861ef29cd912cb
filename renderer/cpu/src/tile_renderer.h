#pragma once
/// \file
/// Renders one tile of a PreparedScene into the target: clears it, then rasterizes the tile's
/// bin in paint order with a stack of clip masks. A tile of a larger target is drawn in the
/// thread's own buffer and copied into the target at the end. NChannel tiles are composited in
/// the complemented working form, Y = 1 − α·ink per ink (paper §5.1: cleared to color 1,
/// alpha 0), and uncomplemented as they are copied out.

#include "coverage_rasterizer.h"
#include "group_compositor.h"
#include "tessera/render/render_target.h"
#include "tessera/scene/prepared_scene.h"

#include <deque>
#include <memory>
#include <vector>

namespace tessera::cpu {

using scene::PreparedCommand;
using scene::PreparedScene;
using scene::RowSource;
using scene::SceneGeometry;

/// Per-thread tile state: the rasterizer and the clip-mask stack, reused across tiles.
class TileRenderer final : private RowObserver {
  public:
    /// Renders tile `tile` of `scene`. `target` pixel (0, 0) is the region's top-left.
    /// `backdrop`: an opaque pixel of the target's working format that the tile starts as and
    /// keeps (a luminosity mask's BC, §11.6.5.2), instead of transparent; null = transparent.
    /// `sharedTarget`: other threads draw other tiles of `target` meanwhile; the tile is then
    /// drawn in this renderer's own buffer and copied into the target at the end.
    void render(const PreparedScene& scene, uint32_t tile, const render::RenderTarget& target,
                uint32_t tileSize, bool antialias, const uint8_t* backdrop = nullptr,
                bool sharedTarget = false);

    /// The effective clip at one nesting level: the intersection of every clip up to it.
    struct Clip {
        enum class Kind : uint8_t { kAll, kNone, kMask } kind = Kind::kAll;
        std::vector<uint8_t> mask; ///< tile-sized coverage when kind == kMask
    };

    /// An open transparency group's pixels in this tile (PDF §11.4): the working format
    /// (premultiplied; NChannel complemented), tile-sized, starting transparent — or, for a
    /// non-isolated group, as a copy of its backdrop with a group alpha beside (§11.4.8).
    struct Layer {
        std::vector<uint8_t> pixels;
        std::vector<float> alpha; ///< nonIsolated: the group alpha αg
        std::vector<float> shape; ///< keepsShape: the group shape fg
        /// The initial backdrop (surface form) a non-isolated group started from and removes
        /// at its end, against which a knockout group composites each element; null =
        /// transparent. It is the parent's pixels (unchanged while the group is open) or the
        /// knockout parent's own backdrop.
        const uint8_t* backdrop = nullptr;
        size_t backdropStride = 0;
        uint8_t opacity = 255;
        dl::BlendMode blend = dl::BlendMode::kNormal;
        bool nonIsolated = false, knockout = false, keepsShape = false;
        uint32_t softMask = dl::kNone; ///< SceneGeometry::softMask() index, or none
        std::vector<float> mask;       ///< softMask: its values in this tile, made at the end
        /// The part of the tile the group can touch (its bounds, a pixel wider), tile pixels:
        /// only this is cleared, kept and composited; the rest of the buffers is stale.
        uint32_t x0 = 0, y0 = 0, x1 = 0, y1 = 0;
        /// Lazy: the layer's pixels (and group alpha and shape) are made ready — cleared, or
        /// the backdrop copied — only where something paints, per row the columns
        /// [readyX0[y], readyX1[y]) (none when equal); elsewhere the layer holds what it would
        /// have started as, which composites to nothing, so only the ready columns composite.
        /// A main-list group is lazy; a soft mask's content and an RGB group (drawn whole)
        /// are made ready over the whole rectangle.
        bool lazy = false;
        std::vector<uint32_t> readyX0, readyX1; ///< per tile row
    };

    /// Row `y` of the innermost open surface (a layer, or the tile) from column `x0`.
    SurfaceRow surfaceRow(uint32_t y, uint32_t x0);
    const PixelCodec& codec() const { return mCodec; }

  private:
    /// Draws prepared command `index` of the scene being rendered.
    void draw(uint32_t index);
    /// `index`: the begin command's, for its bounds.
    void beginGroup(const PreparedCommand& command, uint32_t index);
    void endGroup();
    /// Composites the layer just closed into its parent through the general compositor.
    void compositeLayer(const Layer& layer);
    /// True when what paints into the innermost surface needs the general compositor even
    /// with Normal: it keeps a group alpha or shape, or knocks out.
    bool surfaceNeedsGeneral() const;
    /// Paper backdrop: the page group's result without the paper (§11.4.8), in the tile.
    void removePaper();
    /// Renders soft mask `index`'s content in this tile into `layer.mask` (tile-sized, valid in
    /// the layer's rectangle).
    void renderSoftMask(uint32_t index, Layer& masked);
    /// renderSoftMask for a mask composited in RGB (PreparedSoftMask::rgbContent): its content
    /// drawn in this tile by a renderer of its own, over BC.
    void renderRgbMask(const scene::PreparedSoftMask& mask, Layer& masked);
    /// The content of RGB group `index` (SceneGeometry::rgbGroup) drawn in this tile by a
    /// renderer of its own, through the clip in force, into the group's layer just opened.
    void renderRgbGroup(uint32_t index);
    /// Draws the content of a sub-geometry (an RGB mask's or group's) in this tile into
    /// mNestedPixels, premultiplied RGBA8, starting as `backdrop` or transparent.
    void renderNested(const SceneGeometry& geometry, const uint8_t* backdrop);
    /// Clears `count` pixels at `row` (tile column x0 on) to transparent.
    void clearPixels(uint8_t* row, uint32_t x0, uint32_t count);
    /// Clears rows y0..y1, columns x0..x1 of a tile-sized working buffer to transparent.
    void clearRect(uint8_t* pixels, uint32_t x0, uint32_t y0, uint32_t x1, uint32_t y1);
    /// Makes columns [x0, x1) of row y of the innermost surface ready to be painted (a lazy
    /// layer's; the tile always is): sweep() over a lazy layer (row()) and a closing layer's
    /// composite (forEachCompositeRow) call it before they write.
    void touchRow(uint32_t y, uint32_t x0, uint32_t x1) {
        // Rows outside the layer's rectangle hold stale extents: nothing writes there.
        const Layer* layer = mTopLayer;
        if (layer == nullptr || !layer->lazy ||
            (layer->readyX0[y] <= x0 && x1 <= layer->readyX1[y]))
            return;
        touchLayerRow(mLayerDepth - 1, y, x0, x1);
    }
    /// Whether the innermost surface is a lazy layer.
    bool surfaceIsLazy() const { return mTopLayer != nullptr && mTopLayer->lazy; }
    /// touchRow for the layer at `depth`: a non-isolated layer's backdrop (its parent's pixels,
    /// or a knockout parent's backdrop) is made ready first.
    void touchLayerRow(uint32_t depth, uint32_t y, uint32_t x0, uint32_t x1);
    static constexpr uint32_t kReadyBlock = 16; ///< touchLayerRow's granularity, in columns
    /// Columns [x0, x1) of row y of `layer` as the group starts: its backdrop copied, or
    /// transparent; group alpha and shape zero.
    void initLayerRow(Layer& layer, uint32_t y, uint32_t x0, uint32_t x1);
    /// Calls `row(y, x0, x1)` for each row of a closing layer with columns to composite (its
    /// ready ones when lazy, else its rectangle's), once they are ready in the surface below.
    template <typename F> void forEachCompositeRow(const Layer& layer, F&& row) {
        for (uint32_t y = layer.y0; y < layer.y1; ++y) {
            const uint32_t x0 = layer.lazy ? layer.readyX0[y] : layer.x0;
            const uint32_t x1 = layer.lazy ? layer.readyX1[y] : layer.x1;
            if (x0 >= x1) continue;
            touchRow(y, x0, x1);
            row(y, x0, x1);
        }
    }
    void pushClip(const PreparedCommand& command, uint32_t width, uint32_t height, bool antialias);
    void paint(const SceneGeometry& geometry, const PreparedCommand& command, bool antialias);
    /// Sweeps the path added to mRaster into `sink`; over a lazy layer this renderer observes
    /// the rows, readying each (touchRow) before its runs are painted.
    void sweep(dl::FillRule rule, bool antialias, CoverageSink& sink);
    void row(uint32_t y, uint32_t x0, uint32_t x1) override { touchRow(y, x0, x1); }
    bool isTransparent(const uint8_t* pixel) const;
    /// Clears the tile's rows at `origin` (`stride` apart) to transparent.
    void clearRows(uint8_t* origin, size_t stride);
    void prepareInkMask();
    uint8_t* surface() { return mTopLayer == nullptr ? mBaseOrigin : mTopLayer->pixels.data(); }
    size_t surfaceStride() const {
        return mLayerDepth == 0 ? mBaseStride : size_t(mWidth) * mPixelBytes;
    }
    const Clip& top() const { return mClips[mDepth]; }

    CoverageRasterizer mRaster;
    std::vector<Clip> mClips; ///< [0] is "no clip"; [mDepth] is current
    uint32_t mDepth = 0;
    /// Open groups, innermost last (entries are reused). A deque: growing it keeps the
    /// addresses of open layers, which the backdrops of the layers above point into.
    std::deque<Layer> mLayers;
    uint32_t mLayerDepth = 0;
    Layer* mTopLayer = nullptr; ///< the innermost layer, null over the tile (setLayerDepth)
    /// Sets mLayerDepth and, from it, mTopLayer.
    void setLayerDepth(uint32_t depth) {
        mLayerDepth = depth;
        mTopLayer = depth > 0 ? &mLayers[depth - 1] : nullptr;
    }
    render::PixelFormat mFormat = render::PixelFormat::kRgba8Premultiplied;
    uint32_t mChannels = 4, mPixelBytes = 4; ///< of the working format (= the target's)
    /// The tile's top-left pixel: in mStage, or in the target when the tile is drawn in place.
    uint8_t* mBaseOrigin = nullptr;
    size_t mBaseStride = 0;
    /// A shared target's tile larger than this is drawn in place (a tile of 256 x 256 pixels of
    /// 16-bit CMYK + 12 spots is 2.2 MiB).
    static constexpr size_t kMaxStagedTileBytes = size_t(4) << 20;
    std::vector<uint8_t> mStage; ///< the tile of a shared target, while it is drawn
    uint32_t mWidth = 0, mHeight = 0;
    const PreparedScene* mScene = nullptr; ///< the scene being rendered
    bool mAntialias = true;
    float mOriginX = 0, mOriginY = 0; ///< device position of the tile's top-left corner
    std::vector<uint8_t> mShadeRow;   ///< shaded pixels of one run (ShadedSink, GeneralSink)
    PixelCodec mCodec;                ///< the working format, for the general compositor
    bool mPaper = false;              ///< SceneGeometry::paperBackdrop()
    std::vector<float> mPaperAlpha;   ///< mPaper: the page group's alpha per tile pixel
    std::vector<float> mSourceRow, mShapeRow; ///< general compositor: one row's source, shape
    /// NChannel: one tile row of the transparent working pixel — every ink sample all ones,
    /// alpha zero. It is the clear pattern and, XORed in, the readback.
    std::vector<uint8_t> mInkMask;
    /// renderNested: the renderer, the tile's view of the content and its RGBA8 pixels.
    std::unique_ptr<TileRenderer> mNestedRenderer;
    std::unique_ptr<PreparedScene> mNestedScene;
    std::vector<uint8_t> mNestedPixels;
    scene::RgbaConversion mRgbaConversion;
    /// Bin entries below this index are skipped: the content of an RGB group, drawn whole.
    uint32_t mSkipUntil = 0;
    render::PixelFormat mInkMaskFormat = render::PixelFormat::kRgba8Premultiplied;
    uint32_t mInkMaskPixelBytes = 0; ///< the layout mInkMask was made for
};

} // namespace tessera::cpu
