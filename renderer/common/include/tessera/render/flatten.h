#pragma once
/// \file
/// Curve flattening: display-list paths (verbs + points) to polylines.
///
/// Shared by the CPU rasterizer, the stroker and the GPU backend. Everything here is reentrant:
/// no globals, no hidden state; output vectors are appended to and only grow.

#include "tessera/dl/geometry.h"
#include "tessera/dl/types.h"

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace tessera::render {

/// A polygonal outline: contours of points, in the space the producer states.
/// Invariant: contourEnds and contourClosed have one entry per contour; contourEnds is
/// non-decreasing and its last entry equals points.size(). Contours are implicitly closed when
/// FILLED; contourClosed matters only for stroking. A contour may hold a single point (a lone
/// moveTo, or moveTo + close): the rasterizer ignores contours with fewer than 2 points.
struct FlatPath {
    std::vector<dl::Point> points;
    std::vector<uint32_t> contourEnds;  ///< exclusive end index into points, one per contour
    std::vector<uint8_t> contourClosed; ///< 1 if the contour was explicitly closed (kClose)

    /// Empties the path, keeping the capacity of its vectors.
    void clear() {
        points.clear();
        contourEnds.clear();
        contourClosed.clear();
    }
    size_t contourCount() const { return contourEnds.size(); }
    /// Index of the first point of contour `i`. Precondition: i < contourCount().
    uint32_t contourBegin(size_t i) const { return i == 0 ? 0u : contourEnds[i - 1]; }
    /// The points of contour `i`. Precondition: i < contourCount().
    std::span<const dl::Point> contour(size_t i) const {
        return std::span<const dl::Point>(points).subspan(contourBegin(i),
                                                          contourEnds[i] - contourBegin(i));
    }
};

/// Default max distance between a curve and its polyline, device pixels.
inline constexpr float kDefaultTolerance = 0.1f;

/// Most line segments one quadratic or cubic curve is flattened into. A curve that would need more
/// (a transform scaling it past ~10^6 device pixels) gets this many and exceeds the tolerance.
inline constexpr uint32_t kMaxCurveSegments = 1000;

/// Appends the path, transformed by `m`, flattened to line segments, to `out`.
///
/// `verbs`/`points` follow dl::PathRange (points in the path's own space, usually user space);
/// the output is in the space `m` maps to. `tolerance` is in that output space (device pixels for
/// the CPU rasterizer) and must be > 0.
///
/// Guarantee: every point of every curve is within `tolerance` of the polyline, unless the curve
/// hits kMaxCurveSegments. Bound (Wang's formula, applied to the transformed control points —
/// affine maps commute with Bezier evaluation): a degree-d curve split at uniform t into n chords
/// deviates by at most d(d-1)·M / (8n²), M = max_i |P[i] - 2P[i+1] + P[i+2]|, so n = ceil(sqrt(
/// d(d-1)·M / (8·tolerance))). Lines and moves pass through exactly (m.apply of the point).
///
/// A contour starts at each kMoveTo, and at a drawing verb that follows a kClose (at the closed
/// subpath's start, as PDF §8.5.2.1 says). A lone moveTo or a moveTo + close yields a 1-point
/// contour (the stroker draws round/square dots for the latter). Verbs that would read past the
/// end of `points` are ignored (validated display lists never have them).
void flattenPath(std::span<const dl::Verb> verbs, std::span<const dl::Point> points,
                 const dl::Affine& m, float tolerance, FlatPath& out);

} // namespace tessera::render
