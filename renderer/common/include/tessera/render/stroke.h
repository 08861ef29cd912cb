#pragma once
/// \file
/// Stroking: paths to fillable outlines with joins, caps, miter limit and dashes
/// (PDF 32000-1 §8.4.3, matching SVG / Cairo / Skia geometry).

#include "tessera/dl/geometry.h"
#include "tessera/dl/types.h"
#include "tessera/render/flatten.h"

#include <cstdint>
#include <span>
#include <vector>

namespace tessera::render {

namespace detail {
class OutlineWriter;
struct ArcSteps;
} // namespace detail

/// Most segments of a half circle (round caps; round joins use at most as many). Bounds the
/// output of huge transforms.
inline constexpr uint32_t kMaxHalfTurnSegments = 500;

/// Stroke parameters, all in user space (the space of the path's points).
struct StrokeParams {
    float width = 1; ///< user space; 0 = hairline (1 device pixel wide)
    dl::LineJoin join = dl::LineJoin::kMiter;
    dl::LineCap cap = dl::LineCap::kButt;
    float miterLimit = 10;         ///< ratio miter length / width; values < 1 act as 1
    std::span<const float> dashes; ///< user space, alternating on/off; empty = solid
    float dashPhase = 0;           ///< user space
};

/// Turns strokes into fillable outlines. Keeps scratch buffers between calls, so after warm-up a
/// call allocates nothing except growth of the caller's `out`. Not thread-safe: one per thread.
class Stroker {
  public:
    /// Appends to `out` closed contours, in the space of `m` (device space), whose NONZERO fill is
    /// the stroke of the path (given in user space) with `params` interpreted in user space, so a
    /// non-uniform `m` makes the pen an ellipse, as PDF requires.
    ///
    /// Method: flatten in user space with tolerance `tolerance / m.maxScale()` (`tolerance` is in
    /// device pixels, > 0), dash (user-space arc length, see dashPath), outline each subpath in
    /// user space, transform the outline by `m`. Round joins and caps are flattened to
    /// `tolerance` too, their segment count chosen from the radius in device units.
    ///
    /// Output shape: one contour per open subpath (left offset forward, end cap, right offset
    /// backward, start cap), two per closed subpath (left loop, right loop reversed), one per
    /// dot. Every contour has the same orientation (clockwise for a y-up `m` with positive
    /// determinant), so overlaps add and never cancel; the outer boundary is traced once (no
    /// coincident edges), and inner corners use the intersection of the offset lines where the
    /// segments are long enough, so self-overlap stays inside the stroke.
    ///
    /// Joins apply at corners given by the path; vertices inside a flattened curve get a round
    /// join regardless of style. Miter becomes bevel when 1/sin(phi/2) > miterLimit (phi: angle
    /// between the segments, §8.4.3.5). Degenerate subpaths ("M p Z", "M p L p", zero-length
    /// dashes) become a disc (round cap), a square aligned with user space (square cap; with
    /// the path's direction for a dash), or nothing (butt cap). Width 0 strokes in device space
    /// with width 1 pixel and butt caps. Nothing is appended for a singular or non-finite `m`.
    void stroke(std::span<const dl::Verb> verbs, std::span<const dl::Point> points,
                const dl::Affine& m, const StrokeParams& params, float tolerance, FlatPath& out);

  private:
    void strokeContours(const FlatPath& lines, std::span<const uint8_t> smooth,
                        std::span<const dl::Point> startDirections, detail::OutlineWriter& writer);
    size_t prepareContour(std::span<const dl::Point> points, std::span<const uint8_t> smooth,
                          bool closed, float epsilon);

    FlatPath mFlat;                         ///< the path flattened in user space
    std::vector<uint8_t> mFlatSmooth;       ///< per point of mFlat: 1 = inside a curve
    FlatPath mDashed;                       ///< mFlat cut into dashes
    std::vector<uint8_t> mDashedSmooth;     ///< per point of mDashed
    std::vector<dl::Point> mDashDirections; ///< per contour of mDashed: unit start direction
    std::vector<dl::Point> mPoints;         ///< one contour without zero-length segments
    std::vector<uint8_t> mSmooth;           ///< per point of mPoints
    std::vector<dl::Point> mDirections;     ///< per segment of mPoints: unit direction
    std::vector<float> mLengths;            ///< per segment of mPoints: length
    float mExtent = 0;                      ///< max(width, height) of mPoints' bounding box
    std::vector<dl::Point> mRightSide;      ///< right offset of the contour being written
    float mArcRatio = -1;                   ///< tolerance / radius that mArc* were made for
    uint32_t mArcHalfTurn = 0;              ///< cached detail::ArcSteps, see outline_writer.h
    float mArcStep = 0, mArcCos = 1, mArcSin = 0;
};

} // namespace tessera::render
