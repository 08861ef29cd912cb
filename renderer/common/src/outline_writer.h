#pragma once
/// \file
/// Outline geometry of one stroked polyline: offsets, joins, caps, dots (internal).

#include "tessera/dl/geometry.h"
#include "tessera/dl/types.h"
#include "tessera/render/flatten.h"

#include <cstdint>
#include <span>

namespace tessera::render::detail {

/// A polyline ready to outline, in the stroker's working space: at least 2 points, no
/// zero-length segments. Open: points.size() - 1 segments; closed: points.size(), the last one
/// from the last point back to the first.
struct Polyline {
    std::span<const dl::Point> points;
    std::span<const uint8_t> smooth;        ///< per point: 1 = inside a flattened curve
    std::span<const dl::Point> directions;  ///< per segment, unit length
    std::span<const float> lengths;         ///< per segment, > 0
};

/// The pen of one stroke call, in the working space (user space, or device space for hairlines).
struct OutlineStyle {
    float radius = 0.5f; ///< half the line width, > 0
    dl::LineJoin join = dl::LineJoin::kMiter;
    dl::LineCap cap = dl::LineCap::kButt;
    float miterLimit = 10;
    float tolerance = 0.1f; ///< max deviation of arcs from circles, > 0
};

/// Writes stroke outlines into a FlatPath, mapping each point through `m` (when `transform`).
/// Every contour it writes is oriented clockwise in the working space (y-up; the left side of a
/// segment is its +90° side), so all pieces of a stroke add up under the nonzero rule.
class OutlineWriter {
public:
    OutlineWriter(const OutlineStyle& style, const dl::Affine& m, bool transform, FlatPath& out);

    /// One contour: left side forward, end cap, right side backward, start cap.
    void openContour(const Polyline& line, dl::LineCap cap);
    /// Two contours: the left loop and the right loop reversed, joins at every vertex.
    /// `pivotAtStart` makes the inner side of vertex 0 go through the vertex even where the
    /// offset lines meet: needed for loops small against the width (see stroke.cpp).
    void closedContour(const Polyline& line, bool pivotAtStart);
    /// A zero-length subpath: a disc (round cap) or a square along `direction` (square cap).
    void zeroLengthSubpath(dl::Point center, dl::Point direction);

    const OutlineStyle& style() const { return mStyle; }

private:
    void emit(dl::Point p);
    void endContour();
    void vertex(const Polyline& line, size_t i, size_t in, size_t out, bool forward,
                bool allowKite);
    void outerJoin(dl::Point q, dl::Point u0, dl::Point u1, bool smooth);
    void innerJoin(dl::Point q, dl::Point u0, dl::Point u1, float lenIn, float lenOut,
                   bool allowKite);
    void cap(dl::Point q, dl::Point outward, dl::LineCap cap);
    void arc(dl::Point center, dl::Point from, float angle);

    OutlineStyle mStyle;
    dl::Affine mM;
    bool mTransform;
    FlatPath& mOut;
    float mMiterLimit2;      ///< miterLimit², at least 1
    float mFlatB2;           ///< |n0 + n1|² above which a corner needs no join geometry
    float mSmoothB2;         ///< the same for vertices inside curves
    uint32_t mHalfTurnSteps; ///< segments of a half circle
    float mArcStep;          ///< largest angle of one arc segment, radians
    float mStepCos, mStepSin;
};

} // namespace tessera::render::detail
