#pragma once
/// \file
/// The preparation of a display list for the CPU backend: device-space geometry of every drawing
/// and clip command with resolved colors (once per list and transform), then per render the
/// bounds narrowed by enclosing clips and a bin of commands per tile.

#include "tessera/dl/display_list.h"
#include "tessera/render/display_space.h"
#include "tessera/render/flatten.h"
#include "tessera/render/renderer.h"
#include "tessera/scene/image_paint.h"
#include "tessera/scene/mesh_paint.h"
#include "tessera/scene/shading_paint.h"

#include <array>
#include <bitset>
#include <memory>
#include <optional>
#include <unordered_map>
#include <vector>

namespace tessera::render {
class Stroker;
}

namespace tessera::scene {

class ThreadPool;

/// One command of the main list or of a soft mask's content, ready to rasterize.
struct PreparedCommand {
    dl::CommandTag tag = dl::CommandTag::kFillPath;
    dl::FillRule rule = dl::FillRule::kNonZero;
    bool elided = false;   ///< a trivial group's begin/end: drawn in place
    uint8_t opacity = 255; ///< beginGroup: the group's constant opacity
    /// Paints: the paint's blend mode; beginGroup: the group's, with which its result
    /// composites into its parent (PDF 32000-1 §11.3.5, §11.4).
    dl::BlendMode blend = dl::BlendMode::kNormal;
    /// beginGroup: the group starts from its backdrop and removes it at the end (§11.4.8). Only
    /// where it matters: a non-isolated group none of whose elements blends with anything but
    /// Normal draws as an isolated one (the results agree; GroupPlanner).
    bool nonIsolated = false;
    bool knockout = false; ///< beginGroup: a knockout group (§11.4.6)
    /// beginGroup: the group keeps its shape beside its alpha, because it is an element of a
    /// knockout group (directly or through groups that keep theirs), which knocks out by shape.
    bool keepsShape = false;
    uint32_t softMask = dl::kNone; ///< beginGroup: SceneGeometry::softMask() index, or none
    /// beginGroup: SceneGeometry::rgbGroup() index when the group is composited in RGB, its
    /// blending space (NChannel output), or none.
    uint32_t rgbGroup = dl::kNone;
    /// Overprint in NChannel output (PDF 32000-1 §11.7.4): the ink channels (bit i = ink i)
    /// this paint leaves as they are, because its color space does not name them; 0 = none.
    uint64_t keepInks = 0;
    bool aliased = false;           ///< the paint's antialias is off (dl::Paint::antialias)
    render::FlatPath geometry;      ///< device pixels; contours implicitly closed
    dl::Rect geometryBounds;        ///< device pixels, of `geometry` alone (empty: none)
    uint32_t paint = dl::kNone;     ///< fills and strokes: index into SceneGeometry's colors
    uint32_t image = dl::kNone;     ///< images and image masks: index of its ImagePaint
    uint32_t imageSlot = dl::kNone; ///< image commands: the ImagePaint slot reserved for it
};

/// A soft mask (PDF 32000-1:2008 §11.6.5.2) ready to render per tile: its content's prepared
/// commands (page space, like the main list's) and what turns the content into mask values.
class SceneGeometry;

struct PreparedSoftMask {
    dl::SoftMaskKind kind = dl::SoftMaskKind::kAlpha;
    uint32_t first = 0, count = 0; ///< the content's commands in SceneGeometry
    /// Luminosity: the backdrop color BC as an opaque working pixel (surface form), which the
    /// content is composited over before its luminosity is taken.
    std::vector<uint8_t> backdrop;
    /// The transfer function TR sampled at 256 points over [0, 1]; empty = identity.
    std::vector<float> transfer;
    /// NChannel output only: a luminosity mask whose group is not in a CMYK space (PDF's /CS
    /// DeviceGray, DeviceRGB or an ICC gray or RGB; SVG's luminance, sRGB) is composited in RGB,
    /// where its luminosity is defined (§11.6.5.2, CSS Masking §7.2): the content prepared on
    /// its own for premultiplied RGBA8, and BC there as an opaque pixel. Null: the content is
    /// the commands [first, first + count) in the output's inks, where a CMYK group's
    /// luminosity is §11.6.5.2's DeviceCMYK formula.
    std::shared_ptr<const SceneGeometry> rgbContent;
    std::array<uint8_t, 4> rgbBackdrop = {0, 0, 0, 255};
};

/// An isolated, non-knockout group, not an element of a knockout group, whose blending color space
/// (PDF 32000-1 §11.3.4, §11.4: the group's /CS) is gray or RGB, in NChannel output: its content is
/// prepared on its own for premultiplied RGBA8 and composited there, and the result is converted to
/// the output's inks (SceneGeometry::surfaceFromRgba) as the group's layer, which then composites
/// into its parent in the parent's space with the group's blend mode, opacity and soft mask.
/// The most soft masks, and the most groups, of one scene composited in RGB (each is prepared
/// as a scene of its own, with its own colors); those past it are composited in the output's
/// inks.
inline constexpr size_t kMaxRgbSubScenes = 256;

struct PreparedRgbGroup {
    uint32_t end = 0; ///< the prepared index of the group's endGroup
    std::shared_ptr<const SceneGeometry> content;
};

/// Scratch of SceneGeometry::surfaceFromRgba, reused between calls.
/// It keeps the working pixels of the colors it has converted (keyed by the premultiplied RGBA
/// word), for one geometry at a time, up to kMaxColors.
struct RgbaConversion {
    static constexpr size_t kMaxColors = size_t(1) << 16;
    uint64_t serial = 0; ///< SceneGeometry::serial() the cache holds colors of; 0 = none
    std::unordered_map<uint32_t, uint32_t> cache; ///< RGBA word → index into `pixels`
    std::vector<uint8_t> pixels;                  ///< working pixels (surface form)
    std::vector<uint32_t> pending;                ///< RGBA words to convert in this call
    std::vector<float> rgb, inks;
};

/// Makes what paints a tiling pattern (PDF 32000-1:2008 §8.7.3) pixel by pixel: the backend
/// that draws patterns supplies one to SceneGeometry::build.
class PatternPainter {
  public:
    virtual ~PatternPainter() = default;
    /// The RowSource of kPattern paint `paint` of `list` for a render with `options` (its
    /// pageToDevice, tolerance, antialias) into `layout`. `color`: for an uncolored pattern
    /// (PaintType 2) the paint's color as a working pixel (source form, with the paint's
    /// alpha), else null.
    virtual Result<std::unique_ptr<RowSource>>
    build(const dl::DisplayList& list, const dl::Paint& paint, const render::RenderOptions& options,
          const render::PixelLayout& layout, const uint8_t* color) const = 0;
};

/// The cpu backend's render::PreparedList: the device-space geometry and colors of every
/// main-list command for one transform and tolerance. Built once per list (per job in the
/// daemon), then only read, by any number of threads.
class SceneGeometry final : public render::PreparedList {
  public:
    /// Flattens and strokes every command on `pool` (`strokers`: one per pool thread, grown
    /// as needed). Errors: kUnsupported naming the first construct the cpu backend does not
    /// draw yet.
    /// Colors are converted into `layout`'s output (ColorConverter) once, per paint.
    static Result<std::shared_ptr<const SceneGeometry>>
    build(const dl::DisplayList& list, const render::RenderOptions& options,
          const render::PixelLayout& layout, ThreadPool& pool,
          std::vector<std::unique_ptr<render::Stroker>>& strokers,
          render::BackendKind kind = render::BackendKind::kCpu,
          const PatternPainter* patterns = nullptr);

    /// As build(), with sub-list `cell` (a tiling pattern's cell) in place of the main list:
    /// what a PatternPainter renders a cell from. `options.pageToDevice` maps cell space.
    static Result<std::shared_ptr<const SceneGeometry>>
    buildCell(const dl::DisplayList& list, uint32_t cell, const render::RenderOptions& options,
              const render::PixelLayout& layout, ThreadPool& pool,
              std::vector<std::unique_ptr<render::Stroker>>& strokers,
              const PatternPainter& patterns);

    /// The backend it was prepared for (both draw from the same preparation).
    render::BackendKind kind() const override { return mKind; }
    uint64_t bytes() const override;
    /// True when this was built from `list` with `options`' transform, tolerance and output
    /// profile, for `layout`.
    bool matches(const dl::DisplayList& list, const render::RenderOptions& options,
                 const render::PixelLayout& layout) const;

    /// Unique per SceneGeometry made in this process: what a backend keys its per-geometry GPU
    /// state on (an address can be reused once the geometry is freed).
    uint64_t serial() const { return mSerial; }
    /// The deepest nesting of non-trivial groups (trivial ones draw in place): how many layers
    /// a tile needs at once besides its own.
    uint32_t groupNesting() const { return mGroupNesting; }
    /// The page is painted on paper (DisplayListData::paperBackdrop) and something at page
    /// level blends with it: the tile starts as opaque paper with a group alpha beside it, and
    /// the paper is removed at the end (§11.4.8), so the output holds what the page paints.
    bool paperBackdrop() const { return mPaperBackdrop; }
    /// Every prepared command: the main list's [0, mainSize()), then soft-mask contents.
    uint32_t size() const { return uint32_t(mCommands.size()); }
    uint32_t mainSize() const { return mMainSize; }
    const PreparedSoftMask& softMask(uint32_t i) const { return mSoftMasks[i]; }
    const PreparedRgbGroup& rgbGroup(uint32_t i) const { return mRgbGroups[i]; }
    /// NChannel: `count` premultiplied RGBA8 pixels (an RGB group's result, sRGB) converted as
    /// DeviceRGB into the working format's surface form at `out` (premultiplied, inks stored
    /// Y = 1 − α·ink); transparent pixels become the transparent working pixel.
    void surfaceFromRgba(const uint8_t* rgba, uint32_t count, uint8_t* out,
                         RgbaConversion& scratch) const;
    const PreparedCommand& command(uint32_t i) const { return mCommands[i]; }
    const render::PixelLayout& layout() const { return mLayout; }
    /// RGB output's display transform (RenderOptions::displaySpace), or null for sRGB.
    const render::DisplayTransform* display() const { return mDisplay.get(); }
    /// The solid color of paint `paint` as one pixel of the working format: premultiplied
    /// RGBA8, or premultiplied NChannel samples (8 or 16 bit) with the inks complemented
    /// (DESIGN: pixel conventions; paper §5.1).
    const uint8_t* color(uint32_t paint) const {
        return mColors.data() + size_t(paint) * mPixelBytes;
    }
    /// The shading of a kShading paint, or null for other paints.
    const ShadingPaint* shading(uint32_t paint) const {
        return paint == dl::kNone || mShadingOf[paint] == dl::kNone ? nullptr
                                                                    : &mShadings[mShadingOf[paint]];
    }
    /// What paints `command` pixel by pixel: its image, its paint's shading or tiling
    /// pattern; null for a solid color.
    const RowSource* rowSource(const PreparedCommand& command) const {
        if (command.image != dl::kNone)
            return mMaskedPaints[command.image] ? mMaskedPaints[command.image].get()
                                                : mImages[command.image].get();
        return paintSource(command.paint);
    }
    /// What paints with `paint` pixel by pixel (its tiling pattern, mesh or shading); null for
    /// a solid color or kNone.
    const RowSource* paintSource(uint32_t paint) const {
        if (paint != dl::kNone && mPatternOf[paint] != dl::kNone)
            return mPatterns[mPatternOf[paint]].get();
        if (paint != dl::kNone && mMeshOf[paint] != dl::kNone) return mMeshes[mMeshOf[paint]].get();
        return shading(paint);
    }

  private:
    SceneGeometry(const dl::DisplayList& list, const render::RenderOptions& options,
                  const render::PixelLayout& layout);
    /// `root`: the commands drawn in place of the main list (a sub-list, or a group's
    /// content), or null.
    static Result<std::shared_ptr<const SceneGeometry>>
    build(const dl::DisplayList& list, const render::RenderOptions& options,
          const render::PixelLayout& layout, ThreadPool& pool,
          std::vector<std::unique_ptr<render::Stroker>>& strokers, render::BackendKind kind,
          const PatternPainter* patterns, const dl::SubList* root);
    Status convertColors();
    void buildImage(const dl::Command& c, PreparedCommand& out);
    bool isTransparent(const uint8_t* pixel) const;
    void buildCommand(const render::RenderOptions& options, uint32_t index,
                      render::Stroker& stroker);

    const dl::DisplayList mList; ///< keeps the list's data alive for matches()
    const dl::Affine mTransform;
    const float mTolerance;
    const render::PixelLayout mLayout;
    const std::shared_ptr<const std::vector<uint8_t>> mProfile;
    const std::string mDisplaySpace;
    std::shared_ptr<const render::DisplayTransform> mDisplay;
    const uint32_t mPixelBytes;
    const uint64_t mSerial;
    render::BackendKind mKind = render::BackendKind::kCpu;
    /// The commands to prepare (mSource): the main list, then each soft mask's content once.
    void collectCommands(const dl::SubList* root);
    Status prepareSoftMasks();
    /// NChannel: builds PreparedSoftMask::rgbContent for the luminosity masks composited in RGB.
    Status prepareRgbMasks(ThreadPool& pool,
                           std::vector<std::unique_ptr<render::Stroker>>& strokers);
    /// A sub-scene of commands `root` of the list for premultiplied RGBA8 (sRGB, no display
    /// space), with this scene's transform and backend: an RGB mask's or group's content.
    Result<std::shared_ptr<const SceneGeometry>>
    buildRgb(ThreadPool& pool, std::vector<std::unique_ptr<render::Stroker>>& strokers,
             const dl::SubList& root) const;
    /// Luminosity mask `mask`'s backdrop color BC as an opaque working pixel at `out`.
    void backdropPixel(const dl::SoftMask& mask, uint8_t* out) const;
    /// NChannel: builds the PreparedRgbGroups of the main list (after planGroups).
    Status prepareRgbGroups(ThreadPool& pool,
                            std::vector<std::unique_ptr<render::Stroker>>& strokers);
    /// Whether something drawn by commands [first, end) of the list (dl indices) needs the
    /// output's inks: it overprints (§11.7.4, which acts on device inks), or it names an output
    /// spot channel or might (a tiling pattern) when the output has spots.
    bool needsInks(uint32_t first, uint32_t end) const;
    /// Plans the groups of prepared commands [first, first + count), one list; returns whether
    /// something at its root blends with the root's backdrop.
    bool planGroups(uint32_t first, uint32_t count, bool rootIsolated);
    /// Group nesting of the main list (layers beside the tile).
    void countNesting();
    /// planGroups: draws group `g` (its prepared `begin`) of the one paint `paint` as that
    /// paint with the group's mode and opacity, when the pixels agree; false, changing
    /// nothing, when they may not.
    bool foldGroup(const dl::Group& g, const PreparedCommand& begin, PreparedCommand& paint);
    /// NChannel output: group `g` blends in RGB (its space is gray or RGB; PreparedRgbGroup).
    bool blendsInRgb(const dl::Group& g) const;
    /// The index of solid `paint`'s color with its alpha scaled by `opacity`: a new color
    /// after the paints' for a list paint, the same one scaled again for a folded color.
    uint32_t foldedColor(uint32_t paint, float opacity);
    /// Solid paint `paint`'s working pixel (source form), its alpha scaled by `opacity`.
    void solidColor(uint32_t paint, float opacity, uint8_t* out) const;

    uint32_t mGroupNesting = 0;
    bool mPaperBackdrop = false;
    std::vector<PreparedCommand> mCommands;
    std::vector<uint32_t> mSource; ///< per prepared command: its index in list.commands()
    uint32_t mMainSize = 0;
    std::vector<PreparedSoftMask> mSoftMasks;
    std::vector<PreparedRgbGroup> mRgbGroups;
    std::vector<uint32_t> mSoftMaskOf; ///< per dl soft mask id: index into mSoftMasks, or none
    /// One working pixel per paint (solid paints only), then one per folded color.
    std::vector<uint8_t> mColors;
    /// Per folded color (index paints + k): the solid paint it is and the opacity it takes.
    struct Folded {
        uint32_t paint;
        float opacity;
    };
    std::vector<Folded> mFolded;
    std::vector<uint32_t> mShadingOf; ///< per paint: index into mShadings, or kNone
    std::vector<uint64_t> mKeepInks;  ///< per paint: PreparedCommand::keepInks
    std::vector<ShadingPaint> mShadings;
    std::vector<uint32_t> mMeshOf; ///< per paint: index into mMeshes, or kNone
    std::vector<std::unique_ptr<MeshPaint>> mMeshes;
    std::vector<uint32_t> mPatternOf; ///< per paint: index into mPatterns, or kNone
    std::vector<std::unique_ptr<RowSource>> mPatterns;
    const PatternPainter* mPatternPainter = nullptr;
    render::RenderOptions mOptions; ///< what it was built with (patterns render cells by it)
    std::vector<std::unique_ptr<ImagePaint>> mImages; ///< one per image command
    /// Per image slot: a stencil mask painted with a shading or pattern (the mask in mImages
    /// gives the coverage, this the colors), or null.
    std::vector<std::unique_ptr<RowSource>> mMaskedPaints;
    std::vector<Status> mImageErrors; ///< per slot, from the parallel build
    std::unique_ptr<render::ColorConverter> mConverter;
};

/// One render's view of a SceneGeometry: each command's bounds narrowed by its enclosing clips
/// and the region, and a bin of commands per tile. Reused between renders to keep its
/// allocations warm. Not thread-safe; the geometry must outlive its use.
class PreparedScene {
  public:
    void prepare(const SceneGeometry& geometry, const render::PixelRect& region, uint32_t tileSize);

    const PreparedCommand& command(uint32_t i) const { return mGeometry->command(i); }
    const SceneGeometry& geometry() const { return *mGeometry; }
    uint32_t tileColumns() const { return mTileColumns; }
    uint32_t tileRows() const { return mTileRows; }
    /// Indices of the commands touching tile (column, row), in paint order.
    const std::vector<uint32_t>& bin(uint32_t tile) const { return mBins[tile]; }
    /// Device position of the region's top-left pixel.
    int32_t regionX() const { return int32_t(mRegionBounds.x0); }
    int32_t regionY() const { return int32_t(mRegionBounds.y0); }
    /// Command `i`'s device bounds narrowed by its enclosing clips and the region (a group's
    /// begin and end: the union of its contents; a pop: its clip's); empty = draws nothing.
    const dl::Rect& bounds(uint32_t i) const { return mBounds[i]; }

  private:
    void narrowBounds();
    void binCommands(const render::PixelRect& region, uint32_t tileSize);

    const SceneGeometry* mGeometry = nullptr;
    std::vector<dl::Rect> mBounds; ///< per command, device pixels; empty = culled
    std::vector<std::vector<uint32_t>> mBins;
    uint32_t mTileColumns = 0, mTileRows = 0;
    dl::Rect mRegionBounds;
};

/// The command tags a prepared scene draws (what both backends report in
/// Capabilities::commands); the constructs checkSupported() refuses are per resource, not per
/// tag.
std::bitset<dl::kCommandTagCount> drawnCommands();

/// Ok if backend `kind` draws every construct of the list (its main list and sub-lists) from a
/// SceneGeometry; else kUnsupported naming the first one that it does not draw, with its
/// command index.
/// `drawsPatterns`: the backend has a PatternPainter.
Status checkSupported(const dl::DisplayList& list,
                      render::BackendKind kind = render::BackendKind::kCpu,
                      bool drawsPatterns = false);

} // namespace tessera::scene
