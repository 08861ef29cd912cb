#pragma once
/// \file
/// Tiling patterns on the CPU backend (PDF 32000-1:2008 §8.7.3; paper §7.1).
///
/// A pattern's cell is rendered once per prepared list, by the CPU backend itself, into a
/// raster of one period (xStep × yStep in cell space) at about the device resolution: the cell
/// clipped to its BBox, with the copies of neighbouring steps that overlap the period
/// composited in (later steps over earlier, rows then columns), so that wrapping the period
/// repeats the pattern exactly, overlaps included. The result is a scene::PatternPeriod, which
/// the CPU samples row by row and the GPU backend (which prepares its patterns with this
/// painter too) as a wrapped texture.
///
/// The cell is an isolated group of its own (§11.6.7: its blend modes blend only with the
/// cell): rendering it once and repeating it is exact, and the pattern then composites like
/// any paint, with the object's blend mode and alpha. An uncolored pattern (PaintType 2) uses
/// only the cell's coverage, painted in the paint's color.
///
/// Limits: a period raster holds at most kMaxPeriodPixels pixels; a larger period (a cell
/// steps of many thousand device pixels) is rendered at a lower resolution and resampled.

#include "tessera/scene/prepared_scene.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace tessera::scene {
class ThreadPool;
}

namespace tessera::cpu {

/// The CPU backend's scene::PatternPainter. Uses the backend's pool and strokers only while a
/// list is being prepared (SceneGeometry::build is not reentrant per pool, and neither is this).
class CpuPatternPainter final : public scene::PatternPainter {
  public:
    static constexpr uint64_t kMaxPeriodPixels = 16u << 20;

    CpuPatternPainter(scene::ThreadPool& pool,
                      std::vector<std::unique_ptr<render::Stroker>>& strokers)
        : mPool(pool), mStrokers(strokers) {}

    Result<std::unique_ptr<scene::RowSource>>
    build(const dl::DisplayList& list, const dl::Paint& paint, const render::RenderOptions& options,
          const render::PixelLayout& layout, const uint8_t* color) const override;

  private:
    scene::ThreadPool& mPool;
    std::vector<std::unique_ptr<render::Stroker>>& mStrokers;
};

} // namespace tessera::cpu
