#include "outline_writer.h"

#include "tessera/render/stroke.h"
#include "vec_math.h"

#include <algorithm>
#include <cmath>
#include <numbers>

// Why the outline is correct under the nonzero rule (and why it is built this way):
// Write the stroke of a polyline as the union of one rectangle per segment (its "quad"), one
// wedge per corner on the outer side (miter, bevel or round piece) and the caps, all oriented
// clockwise. Summed as chains, those pieces equal our contour exactly when the inner side of
// every corner goes through the vertex (the "pivot"): the edges through the vertices cancel.
// So the winding number is minus the count of pieces covering a point: nonzero exactly on the
// union, while the outer boundary is traced once. Where the two segments at a corner are long
// enough, the inner side instead goes straight to the intersection X of the offset lines; that
// adds the counter-clockwise "kite" (vertex, both offset corners, X), which lies inside both
// quads, so the winding stays <= -1 there and the inner boundary is clean (no self-overlap
// reaching the boundary, which an area-accumulating rasterizer would count twice). For a
// closed loop a point could lie in every quad and every kite (a loop small against the width:
// a hole); stroke.cpp forces a pivot at one vertex of such loops.

namespace tessera::render::detail {
namespace {

using dl::Point;

/// Kites only for turns up to ~151° (|n0 + n1|² >= 0.25): X stays within 4 radii of the vertex
/// and is computed accurately. Sharper inner corners use the pivot.
constexpr float kKiteMinB2 = 0.25f;
/// A corner whose miter sticks out by less than this fraction of the tolerance is "collinear".
constexpr float kFlatFraction = 0.01f;

float square(float x) { return x * x; }

/// Rotation of v by the angle whose cosine and sine are c and s: clockwise for s > 0.
Point rotateClockwise(Point v, float c, float s) { return {v.x * c + v.y * s, -v.x * s + v.y * c}; }

} // namespace

ArcSteps ArcSteps::forRatio(float toleranceRatio) {
    ArcSteps a;
    a.toleranceRatio = toleranceRatio;
    // A chord of angle x on a circle of radius r deviates r·(1 - cos(x/2)) from it.
    const float maxAngle = 2.0f * std::acos(std::max(-1.0f, 1.0f - toleranceRatio));
    const float steps = std::ceil(std::numbers::pi_v<float> / maxAngle);
    a.halfTurn = steps < static_cast<float>(kMaxHalfTurnSegments)
                     ? std::max(2u, static_cast<uint32_t>(steps))
                     : kMaxHalfTurnSegments; // also NaN
    a.step = std::numbers::pi_v<float> / static_cast<float>(a.halfTurn);
    a.cosStep = std::cos(a.step);
    a.sinStep = std::sin(a.step);
    return a;
}

OutlineWriter::OutlineWriter(const OutlineStyle& style, const ArcSteps& arcs, const dl::Affine& m,
                             bool transform, FlatPath& out, std::vector<Point>& rightSide)
    : mStyle(style), mArcs(arcs), mM(m), mTransform(transform), mOut(out), mRight(rightSide) {
    const float ratio = style.tolerance / style.radius;
    mMiterLimit2 = square(std::max(style.miterLimit, 1.0f));
    // The miter point of a corner lies r·(2/|n0 + n1| - 1) outside the round join.
    mFlatB2 = square(2.0f / (1.0f + kFlatFraction * ratio));
    mSmoothB2 = square(2.0f / (1.0f + ratio));
}

void OutlineWriter::endContour() {
    mOut.contourEnds.push_back(static_cast<uint32_t>(mOut.points.size()));
    mOut.contourClosed.push_back(1);
}

void OutlineWriter::appendRightReversed() {
    mOut.points.insert(mOut.points.end(), mRight.rbegin(), mRight.rend());
    mRight.clear();
}

void OutlineWriter::openContour(const Polyline& line, dl::LineCap capStyle) {
    const std::span<const Point> p = line.points;
    const size_t k = p.size();
    const float r = mStyle.radius;
    const Point n0 = perp(line.directions[0]) * r, nEnd = perp(line.directions[k - 2]) * r;
    mRight.clear();
    put(mOut.points, p[0] + n0);
    put(mRight, p[0] - n0);
    for (size_t i = 1; i + 1 < k; ++i)
        vertex(line, i, i - 1, i, true);
    put(mOut.points, p[k - 1] + nEnd);
    put(mRight, p[k - 1] - nEnd);
    cap(p[k - 1], line.directions[k - 2], capStyle);
    appendRightReversed();
    cap(p[0], -line.directions[0], capStyle);
    endContour();
}

void OutlineWriter::closedContour(const Polyline& line, bool pivotAtStart) {
    const size_t k = line.points.size();
    mRight.clear();
    for (size_t i = 0; i < k; ++i)
        vertex(line, i, (i + k - 1) % k, i, !(pivotAtStart && i == 0));
    endContour();
    appendRightReversed();
    endContour();
}

/// The join at vertex i between segments `in` and `out`, on both sides: the left side goes to
/// the output, the right side (traversed forward here) to mRight.
void OutlineWriter::vertex(const Polyline& line, size_t i, size_t in, size_t out, bool allowKite) {
    const Point d0 = line.directions[in], d1 = line.directions[out];
    Corner c;
    c.q = line.points[i];
    c.n0 = perp(d0);
    c.n1 = perp(d1);
    c.b = c.n0 + c.n1;
    c.b2 = dot(c.b, c.b);
    const float turn = cross(d0, d1);
    c.absCross = std::abs(turn);
    c.dot = dot(d0, d1);
    c.lenIn = line.lengths[in];
    c.lenOut = line.lengths[out];
    c.smooth = line.smooth[i] != 0;
    // A right turn (or an exact 180° turn) puts the left side outside.
    if (turn <= 0) {
        outerJoin(mOut.points, 1, c);
        innerJoin(mRight, -1, c, allowKite);
    } else {
        innerJoin(mOut.points, 1, c, allowKite);
        outerJoin(mRight, -1, c);
    }
}

/// Outer side s (+1 left, -1 right) of a corner: from q + s·r·n0 to q + s·r·n1 around the
/// outside. Miter ratio 1/sin(phi/2) = 2/|n0 + n1| (PDF §8.4.3.5).
void OutlineWriter::outerJoin(std::vector<Point>& side, float s, const Corner& c) {
    const float r = mStyle.radius * s;
    if (c.b2 >= mFlatB2 || (c.smooth && c.b2 >= mSmoothB2)) {
        put(side, c.q + c.b * (2.0f * r / c.b2)); // the miter point, within tolerance of any join
        return;
    }
    if (c.smooth || mStyle.join == dl::LineJoin::kRound) {
        put(side, c.q + c.n0 * r);
        arc(side, c.q, c.n0 * r, std::atan2(c.absCross, c.dot), s);
        put(side, c.q + c.n1 * r);
        return;
    }
    if (mStyle.join == dl::LineJoin::kMiter && c.b2 * mMiterLimit2 >= 4.0f) {
        put(side, c.q + c.b * (2.0f * r / c.b2));
        return;
    }
    put(side, c.q + c.n0 * r); // bevel
    put(side, c.q + c.n1 * r);
}

/// Inner side s (+1 left, -1 right) of a corner.
void OutlineWriter::innerJoin(std::vector<Point>& side, float s, const Corner& c, bool allowKite) {
    const float r = mStyle.radius * s;
    if (allowKite && c.b2 >= kKiteMinB2) {
        // The kite reaches r·tan(theta/2) = 2r|sin theta|/b2 along each segment from the
        // vertex (to X) and r·|sin theta| (to the other offset corner): both must fit.
        const float reach = mStyle.radius * c.absCross * std::max(1.0f, 2.0f / c.b2);
        if (reach <= std::min(c.lenIn, c.lenOut)) {
            put(side, c.q + c.b * (2.0f * r / c.b2));
            return;
        }
    }
    put(side, c.q + c.n0 * r);
    put(side, c.q);
    put(side, c.q + c.n1 * r);
}

/// Cap points between q + r·perp(outward) and q - r·perp(outward) (both excluded).
void OutlineWriter::cap(Point q, Point outward, dl::LineCap capStyle) {
    const float r = mStyle.radius;
    const Point n = perp(outward) * r, e = outward * r;
    switch (capStyle) {
    case dl::LineCap::kButt: return;
    case dl::LineCap::kSquare:
        put(mOut.points, q + n + e);
        put(mOut.points, q - n + e);
        return;
    case dl::LineCap::kRound: {
        Point v = n;
        for (uint32_t i = 1; i < mArcs.halfTurn; ++i) {
            v = rotateClockwise(v, mArcs.cosStep, mArcs.sinStep);
            put(mOut.points, q + v);
        }
        return;
    }
    }
}

/// Interior points of the arc from center + from, sweeping `angle` radians (<= pi), clockwise
/// for s = +1 and counter-clockwise for s = -1, in equal steps no larger than the arc step.
void OutlineWriter::arc(std::vector<Point>& side, Point center, Point from, float angle, float s) {
    const float steps = std::ceil(angle / mArcs.step);
    const uint32_t n =
        steps < static_cast<float>(mArcs.halfTurn) ? static_cast<uint32_t>(steps) : mArcs.halfTurn;
    if (n <= 1) return;
    const float step = angle / static_cast<float>(n), c = std::cos(step), sn = s * std::sin(step);
    Point v = from;
    for (uint32_t i = 1; i < n; ++i) {
        v = rotateClockwise(v, c, sn);
        put(side, center + v);
    }
}

void OutlineWriter::zeroLengthSubpath(Point center, Point direction) {
    const float r = mStyle.radius;
    const Point n = perp(direction) * r, e = direction * r;
    if (mStyle.cap == dl::LineCap::kSquare) {
        put(mOut.points, center + n - e);
        put(mOut.points, center + n + e);
        put(mOut.points, center - n + e);
        put(mOut.points, center - n - e);
    } else {
        Point v = n;
        put(mOut.points, center + v);
        for (uint32_t i = 1; i < 2 * mArcs.halfTurn; ++i) {
            v = rotateClockwise(v, mArcs.cosStep, mArcs.sinStep);
            put(mOut.points, center + v);
        }
    }
    endContour();
}

} // namespace tessera::render::detail
