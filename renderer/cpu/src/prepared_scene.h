#pragma once
/// \file
/// The per-render preparation of a display list for the CPU backend: device-space geometry of
/// every drawing and clip command, resolved colors, bounds narrowed by enclosing clips, and a
/// bin of commands per tile.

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
    dl::Rect bounds;                ///< device pixels, clipped by enclosing clips; empty = culled
    std::array<uint8_t, 4> color{}; ///< premultiplied RGBA8 (fills and strokes)
};

/// Device-space view of one display list for one set of options. Reused between renders to keep
/// its allocations warm, and its geometry: rendering the same list with the same transform and
/// tolerance again (the daemon renders a job tile by tile, one region per call) only re-clips
/// and re-bins. It holds a reference to the last list it prepared for that check (so that
/// list's memory stays alive until the next prepare or release()). Not thread-safe; prepare()
/// itself runs on the pool.
class PreparedScene {
  public:
    PreparedScene();
    ~PreparedScene();

    /// Builds geometry, colors, bounds and tile bins. Errors: kUnsupported naming the first
    /// construct the CPU backend does not draw yet.
    Status prepare(const dl::DisplayList& list, const render::RenderOptions& options,
                   const render::PixelRect& region, ThreadPool& pool, uint32_t threads);

    /// Drops the cached geometry and the reference to its list.
    void release();

    const PreparedCommand& command(uint32_t i) const { return mCommands[i]; }
    uint32_t tileColumns() const { return mTileColumns; }
    uint32_t tileRows() const { return mTileRows; }
    /// Indices of the commands touching tile (column, row), in paint order.
    const std::vector<uint32_t>& bin(uint32_t tile) const { return mBins[tile]; }
    /// Device position of the region's top-left pixel.
    int32_t regionX() const { return int32_t(mRegionBounds.x0); }
    int32_t regionY() const { return int32_t(mRegionBounds.y0); }

  private:
    void buildGeometry(const dl::DisplayList& list, const render::RenderOptions& options,
                       uint32_t index, render::Stroker& stroker);
    void narrowBounds();
    void binCommands(const render::PixelRect& region, uint32_t tileSize);

    std::vector<PreparedCommand> mCommands;
    std::vector<std::vector<uint32_t>> mBins;
    std::vector<std::unique_ptr<render::Stroker>> mStrokers; ///< one per thread
    uint32_t mTileColumns = 0, mTileRows = 0;
    dl::Rect mRegionBounds;
    /// What the geometry in mCommands was built for (see the class comment).
    std::optional<dl::DisplayList> mGeometryList;
    dl::Affine mGeometryTransform;
    float mGeometryTolerance = 0;
};

/// Ok if the CPU backend draws every construct of the main list; else kUnsupported naming the
/// first one that it does not draw, with its command index.
Status checkSupported(const dl::DisplayList& list);

} // namespace tessera::cpu
