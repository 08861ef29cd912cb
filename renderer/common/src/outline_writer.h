#pragma once
/// \file
/// Outline geometry of one stroked polyline: offsets, joins, caps, dots (internal).

#include "tessera/dl/geometry.h"
#include "tessera/dl/types.h"
#include "tessera/render/flatten.h"

#include <cstdint>
#include <span>
#include <vector>

namespace tessera::render::detail {

/// A polyline ready to outline, in the stroker's working space: at least 2 points, no
/// zero-length segments. Open: points.size() - 1 segments; closed: points.size(), the last one
/// from the last point back to the first.
struct Polyline {
    std::span<const dl::Point> points;
    std::span<const uint8_t> smooth;       ///< per point: 1 = inside a flattened curve
    std::span<const dl::Point> directions; ///< per segment, unit length
    std::span<const float> lengths;        ///< per segment, > 0
};

/// The pen of one stroke call, in the working space (user space, or device space for hairlines).
struct OutlineStyle {
    float radius = 0.5f; ///< half the line width, > 0
    dl::LineJoin join = dl::LineJoin::kMiter;
    dl::LineCap cap = dl::LineCap::kButt;
    float miterLimit = 10;
    float tolerance = 0.1f; ///< max deviation of arcs from circles, > 0
};

/// How finely circles of the pen are cut: a function of tolerance / radius only, so the
/// stroker computes it once per distinct pen (it costs an acos, a cos and a sin).
struct ArcSteps {
    float toleranceRatio = -1; ///< tolerance / radius this was computed for
    uint32_t halfTurn = 2;     ///< segments of a half circle, 2..kMaxHalfTurnSegments
    float step = 0;            ///< pi / halfTurn, the largest angle of one arc segment
    float cosStep = 1, sinStep = 0;

    static ArcSteps forRatio(float toleranceRatio);
};

/// Writes stroke outlines into a FlatPath, mapping each point through `m` (when `transform`).
/// Every contour it writes is oriented clockwise in the working space (y-up; the left side of a
/// segment is its +90° side), so all pieces of a stroke add up under the nonzero rule.
/// `rightSide` is scratch for the right offset, which is built forward and appended reversed.
class OutlineWriter {
  public:
    OutlineWriter(const OutlineStyle& style, const ArcSteps& arcs, const dl::Affine& m,
                  bool transform, FlatPath& out, std::vector<dl::Point>& rightSide);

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
    /// The corner at a vertex, shared by both sides.
    struct Corner {
        dl::Point q, n0, n1, b; ///< vertex, unit left normals in and out, n0 + n1
        float b2, absCross, dot;
        float lenIn, lenOut;
        bool smooth;
    };

    void put(std::vector<dl::Point>& side, dl::Point p) {
        side.push_back(mTransform ? mM.apply(p) : p);
    }
    void endContour();
    void appendRightReversed();
    void vertex(const Polyline& line, size_t i, size_t in, size_t out, bool allowKite);
    void outerJoin(std::vector<dl::Point>& side, float s, const Corner& c);
    void innerJoin(std::vector<dl::Point>& side, float s, const Corner& c, bool allowKite);
    void cap(dl::Point q, dl::Point outward, dl::LineCap cap);
    void arc(std::vector<dl::Point>& side, dl::Point center, dl::Point from, float angle, float s);

    OutlineStyle mStyle;
    ArcSteps mArcs;
    dl::Affine mM;
    bool mTransform;
    FlatPath& mOut;
    std::vector<dl::Point>& mRight;
    float mMiterLimit2; ///< miterLimit², at least 1
    float mFlatB2;      ///< |n0 + n1|² above which a corner needs no join geometry
    float mSmoothB2;    ///< the same for vertices inside curves
};

} // namespace tessera::render::detail
