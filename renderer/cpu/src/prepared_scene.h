#pragma once
/// \file
/// The preparation of a display list for the CPU backend: device-space geometry of every drawing
/// and clip command with resolved colors (once per list and transform), then per render the
/// bounds narrowed by enclosing clips and a bin of commands per tile.

#include "tessera/dl/display_list.h"
#include "tessera/render/flatten.h"
#include "tessera/render/renderer.h"

#include <array>
#include <memory>
#include <optional>
#include <vector>

namespace tessera::render {
class Stroker;
}

namespace tessera::cpu {

class ThreadPool;

/// One main-list command, ready to rasterize.
struct PreparedCommand {
    dl::CommandTag tag = dl::CommandTag::kFillPath;
    dl::FillRule rule = dl::FillRule::kNonZero;
    bool elided = false;            ///< a trivial group's begin/end: drawn in place
    uint8_t opacity = 255;          ///< beginGroup: the group's constant opacity
    render::FlatPath geometry;      ///< device pixels; contours implicitly closed
    dl::Rect geometryBounds;        ///< device pixels, of `geometry` alone (empty: none)
    std::array<uint8_t, 4> color{}; ///< premultiplied RGBA8 (fills and strokes)
};

/// The cpu backend's render::PreparedList: the device-space geometry and colors of every
/// main-list command for one transform and tolerance. Built once per list (per job in the
/// daemon), then only read, by any number of threads.
class SceneGeometry final : public render::PreparedList {
  public:
    /// Flattens and strokes every command on `pool` (`strokers`: one per pool thread, grown
    /// as needed). Errors: kUnsupported naming the first construct the cpu backend does not
    /// draw yet.
    static Result<std::shared_ptr<const SceneGeometry>>
    build(const dl::DisplayList& list, const render::RenderOptions& options, ThreadPool& pool,
          std::vector<std::unique_ptr<render::Stroker>>& strokers);

    render::BackendKind kind() const override { return render::BackendKind::kCpu; }
    /// True when this was built from `list` with `options`' transform and tolerance.
    bool matches(const dl::DisplayList& list, const render::RenderOptions& options) const;

    uint32_t size() const { return uint32_t(mCommands.size()); }
    const PreparedCommand& command(uint32_t i) const { return mCommands[i]; }

  private:
    SceneGeometry(const dl::DisplayList& list, const render::RenderOptions& options);
    void buildCommand(const render::RenderOptions& options, uint32_t index,
                      render::Stroker& stroker);

    const dl::DisplayList mList; ///< keeps the list's data alive for matches()
    const dl::Affine mTransform;
    const float mTolerance;
    std::vector<PreparedCommand> mCommands;
};

/// One render's view of a SceneGeometry: each command's bounds narrowed by its enclosing clips
/// and the region, and a bin of commands per tile. Reused between renders to keep its
/// allocations warm. Not thread-safe; the geometry must outlive its use.
class PreparedScene {
  public:
    void prepare(const SceneGeometry& geometry, const render::PixelRect& region, uint32_t tileSize);

    const PreparedCommand& command(uint32_t i) const { return mGeometry->command(i); }
    uint32_t tileColumns() const { return mTileColumns; }
    uint32_t tileRows() const { return mTileRows; }
    /// Indices of the commands touching tile (column, row), in paint order.
    const std::vector<uint32_t>& bin(uint32_t tile) const { return mBins[tile]; }
    /// Device position of the region's top-left pixel.
    int32_t regionX() const { return int32_t(mRegionBounds.x0); }
    int32_t regionY() const { return int32_t(mRegionBounds.y0); }

  private:
    void narrowBounds();
    void binCommands(const render::PixelRect& region, uint32_t tileSize);

    const SceneGeometry* mGeometry = nullptr;
    std::vector<dl::Rect> mBounds; ///< per command, device pixels; empty = culled
    std::vector<std::vector<uint32_t>> mBins;
    uint32_t mTileColumns = 0, mTileRows = 0;
    dl::Rect mRegionBounds;
};

/// Ok if the CPU backend draws every construct of the main list; else kUnsupported naming the
/// first one that it does not draw, with its command index.
Status checkSupported(const dl::DisplayList& list);

} // namespace tessera::cpu
