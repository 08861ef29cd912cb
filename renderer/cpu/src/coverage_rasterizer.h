#pragma once
/// \file
/// Sparse-scanline analytic-coverage rasterizer for one tile.
///
/// Polygon edges deposit signed area into a per-pixel accumulation buffer (the exact area of
/// each pixel to the right of the edge, as in font-rs and stb_truetype's v2 rasterizer); a
/// prefix sum along each row gives the winding-weighted coverage of every pixel. A bitmap of
/// touched cells makes the sweep sparse: between touched cells the coverage is constant, so
/// interiors come out as constant spans and only edge pixels are computed one by one.
///
/// Coverage is exact for non-overlapping edges in a pixel; where edges of one path cross inside
/// a pixel the usual approximation holds (the winding of the summed areas).

#include "tessera/dl/types.h"
#include "tessera/render/flatten.h"

#include <cstdint>
#include <vector>

namespace tessera::cpu {

/// Receives the result of a sweep, row by row, left to right. Coverage is 0..255.
/// `span` is constant coverage over [x0, x1); `cells` gives per-pixel coverage for
/// [x0, x0 + count). Calls with zero coverage are not made.
struct CoverageSink {
    virtual ~CoverageSink() = default;
    virtual void span(uint32_t y, uint32_t x0, uint32_t x1, uint32_t coverage) = 0;
    virtual void cells(uint32_t y, uint32_t x0, uint32_t count, const uint8_t* coverage) = 0;
};

/// Told the columns each row's runs will cover, [x0, x1), before they go to the sink: what
/// paints into a lazily made surface readies it there (TileRenderer's lazy layers), once a row.
struct RowObserver {
    virtual void row(uint32_t y, uint32_t x0, uint32_t x1) = 0;

  protected:
    ~RowObserver() = default;
};

/// One per thread; reused for every command of every tile.
class CoverageRasterizer {
  public:
    /// Prepares an empty accumulation area of width × height pixels.
    void reset(uint32_t width, uint32_t height);

    /// Adds the contours of `path` (device pixels, each contour implicitly closed), translated
    /// by (−originX, −originY) so that the tile's top-left pixel corner is (0, 0). Geometry
    /// outside the tile is clipped exactly: to the left it still adds winding. `bounds`: the
    /// path's device bounds, which choose float clipping or (far out) double.
    void addPath(const render::FlatPath& path, float originX, float originY,
                 const dl::Rect& bounds);

    /// Sweeps every touched row, reports coverage to `sink`, and leaves the area empty again.
    /// With `antialias` false, coverage is thresholded at one half. `rows`, where not null, is
    /// told each row's extent first.
    void sweep(dl::FillRule rule, bool antialias, CoverageSink& sink, RowObserver* rows = nullptr);

    /// True when nothing was added since the last sweep.
    bool isEmpty() const { return mMinRow > mMaxRow; }

  private:
    /// addPath for paths that reach far outside the page (or hold non-finite points): edges
    /// clipped in double.
    [[gnu::noinline]] void addFarPath(const render::FlatPath& path, float originX, float originY);
    template <bool kFar> void addEdges(const render::FlatPath& path, float originX, float originY);
    /// Clips an edge to the tile's rows, then (clipToColumns) its columns, and accumulates it;
    /// in float for addPath's edges, in double for addFarPath's.
    template <typename T> void clipToRows(T x0, T y0, T x1, T y1);
    template <typename T> void clipToColumns(T x0, T y0, T x1, T y1);
    void accumulate(float x0, float y0, float x1, float y1);
    void markCells(uint32_t row, uint32_t from, uint32_t to);
    template <bool kEvenOdd> void sweepRows(bool antialias, CoverageSink& sink, RowObserver* rows);

    uint32_t mWidth = 0, mHeight = 0;
    uint32_t mStride = 0;      ///< floats per accumulation row (width + 2)
    uint32_t mWordsPerRow = 0; ///< 64-bit words of the touched-cell bitmap per row
    std::vector<float> mArea;
    std::vector<uint64_t> mTouched;
    std::vector<uint8_t> mRowCoverage;
    int32_t mMinRow = 0, mMaxRow = -1;
};

} // namespace tessera::cpu
