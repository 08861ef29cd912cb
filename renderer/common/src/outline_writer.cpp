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

/// Clockwise rotation of v by the angle whose cosine and sine are c and s.
Point rotateClockwise(Point v, float c, float s) { return {v.x * c + v.y * s, -v.x * s + v.y * c}; }

} // namespace

OutlineWriter::OutlineWriter(const OutlineStyle& style, const dl::Affine& m, bool transform,
                             FlatPath& out)
    : mStyle(style), mM(m), mTransform(transform), mOut(out) {
    const float r = style.radius, ratio = style.tolerance / r;
    mMiterLimit2 = square(std::max(style.miterLimit, 1.0f));
    // The miter point of a corner lies r·(2/|n0 + n1| - 1) outside the round join.
    mFlatB2 = square(2.0f / (1.0f + kFlatFraction * ratio));
    mSmoothB2 = square(2.0f / (1.0f + ratio));
    // A chord of angle a on a circle of radius r deviates r·(1 - cos(a/2)) from it.
    const float maxAngle = 2.0f * std::acos(std::max(-1.0f, 1.0f - ratio));
    const float steps = std::ceil(std::numbers::pi_v<float> / maxAngle);
    mHalfTurnSteps = steps < static_cast<float>(kMaxHalfTurnSegments)
                         ? std::max(2u, static_cast<uint32_t>(steps))
                         : kMaxHalfTurnSegments; // also NaN
    mArcStep = std::numbers::pi_v<float> / static_cast<float>(mHalfTurnSteps);
    mStepCos = std::cos(mArcStep);
    mStepSin = std::sin(mArcStep);
}

void OutlineWriter::emit(Point p) { mOut.points.push_back(mTransform ? mM.apply(p) : p); }

void OutlineWriter::endContour() {
    mOut.contourEnds.push_back(static_cast<uint32_t>(mOut.points.size()));
    mOut.contourClosed.push_back(1);
}

void OutlineWriter::openContour(const Polyline& line, dl::LineCap capStyle) {
    const std::span<const Point> p = line.points;
    const size_t k = p.size();
    const float r = mStyle.radius;
    const Point n0 = perp(line.directions[0]) * r, nEnd = perp(line.directions[k - 2]) * r;
    emit(p[0] + n0);
    for (size_t i = 1; i + 1 < k; ++i) vertex(line, i, i - 1, i, true, true);
    emit(p[k - 1] + nEnd);
    cap(p[k - 1], line.directions[k - 2], capStyle);
    emit(p[k - 1] - nEnd);
    for (size_t i = k - 2; i >= 1; --i) vertex(line, i, i - 1, i, false, true);
    emit(p[0] - n0);
    cap(p[0], -line.directions[0], capStyle);
    endContour();
}

void OutlineWriter::closedContour(const Polyline& line, bool pivotAtStart) {
    const size_t k = line.points.size();
    for (size_t i = 0; i < k; ++i) {
        vertex(line, i, (i + k - 1) % k, i, true, !(pivotAtStart && i == 0));
    }
    endContour();
    for (size_t j = k; j-- > 0;) vertex(line, j, (j + k - 1) % k, j, false, !(pivotAtStart && j == 0));
    endContour();
}

/// The join at vertex i between segments `in` and `out` (path order), on the left side of the
/// path (forward) or on its right side, traversed backward.
void OutlineWriter::vertex(const Polyline& line, size_t i, size_t in, size_t out, bool forward,
                           bool allowKite) {
    const Point q = line.points[i], d0 = line.directions[in], d1 = line.directions[out];
    // Decided once from the path's turn, so the two sides always disagree, also at exact
    // 180° turns (cross = 0), where the left side is taken as the outer one.
    const bool leftOuter = cross(d0, d1) <= 0;
    const bool smooth = line.smooth[i] != 0;
    if (forward) {
        if (leftOuter) outerJoin(q, d0, d1, smooth);
        else innerJoin(q, d0, d1, line.lengths[in], line.lengths[out], allowKite);
    } else {
        if (!leftOuter) outerJoin(q, -d1, -d0, smooth);
        else innerJoin(q, -d1, -d0, line.lengths[out], line.lengths[in], allowKite);
    }
}

/// Outer side of a corner turning clockwise from u0 to u1 (traversal order): from q + r·n0 to
/// q + r·n1 around the outside. Miter ratio 1/sin(phi/2) = 2/|n0 + n1| (PDF §8.4.3.5).
void OutlineWriter::outerJoin(Point q, Point u0, Point u1, bool smooth) {
    const float r = mStyle.radius;
    const Point n0 = perp(u0), n1 = perp(u1), b = n0 + n1;
    const float b2 = dot(b, b);
    if (b2 >= mFlatB2 || (smooth && b2 >= mSmoothB2)) {
        emit(q + b * (2.0f * r / b2)); // the miter point, within tolerance of every join
        return;
    }
    if (smooth || mStyle.join == dl::LineJoin::kRound) {
        emit(q + n0 * r);
        arc(q, n0 * r, std::atan2(std::abs(cross(u0, u1)), dot(u0, u1)));
        emit(q + n1 * r);
        return;
    }
    if (mStyle.join == dl::LineJoin::kMiter && b2 * mMiterLimit2 >= 4.0f) {
        emit(q + b * (2.0f * r / b2));
        return;
    }
    emit(q + n0 * r); // bevel
    emit(q + n1 * r);
}

/// Inner side of a corner turning counter-clockwise from u0 to u1 (traversal order).
void OutlineWriter::innerJoin(Point q, Point u0, Point u1, float lenIn, float lenOut,
                              bool allowKite) {
    const float r = mStyle.radius;
    const Point n0 = perp(u0), n1 = perp(u1), b = n0 + n1;
    const float b2 = dot(b, b);
    if (allowKite && b2 >= kKiteMinB2) {
        // The kite reaches r·tan(theta/2) = 2r|sin theta|/b2 along each segment from the
        // vertex (to X) and r·|sin theta| (to the other offset corner): both must fit.
        const float reach = r * std::abs(cross(u0, u1)) * std::max(1.0f, 2.0f / b2);
        if (reach <= std::min(lenIn, lenOut)) {
            emit(q + b * (2.0f * r / b2));
            return;
        }
    }
    emit(q + n0 * r);
    emit(q);
    emit(q + n1 * r);
}

/// Cap points between q + r·perp(outward) and q - r·perp(outward) (both excluded).
void OutlineWriter::cap(Point q, Point outward, dl::LineCap capStyle) {
    const float r = mStyle.radius;
    const Point n = perp(outward) * r, e = outward * r;
    switch (capStyle) {
    case dl::LineCap::kButt: return;
    case dl::LineCap::kSquare:
        emit(q + n + e);
        emit(q - n + e);
        return;
    case dl::LineCap::kRound: {
        Point v = n;
        for (uint32_t i = 1; i < mHalfTurnSteps; ++i) {
            v = rotateClockwise(v, mStepCos, mStepSin);
            emit(q + v);
        }
        return;
    }
    }
}

/// Interior points of the clockwise arc from center + from, sweeping `angle` radians (<= pi),
/// in equal steps no larger than mArcStep.
void OutlineWriter::arc(Point center, Point from, float angle) {
    const float steps = std::ceil(angle / mArcStep);
    const uint32_t n = steps < static_cast<float>(mHalfTurnSteps) ? static_cast<uint32_t>(steps)
                                                                   : mHalfTurnSteps;
    if (n <= 1) return;
    const float step = angle / static_cast<float>(n), c = std::cos(step), s = std::sin(step);
    Point v = from;
    for (uint32_t i = 1; i < n; ++i) {
        v = rotateClockwise(v, c, s);
        emit(center + v);
    }
}

void OutlineWriter::zeroLengthSubpath(Point center, Point direction) {
    const float r = mStyle.radius;
    const Point n = perp(direction) * r, e = direction * r;
    if (mStyle.cap == dl::LineCap::kSquare) {
        emit(center + n - e);
        emit(center + n + e);
        emit(center - n + e);
        emit(center - n - e);
    } else {
        Point v = n;
        emit(center + v);
        for (uint32_t i = 1; i < 2 * mHalfTurnSteps; ++i) {
            v = rotateClockwise(v, mStepCos, mStepSin);
            emit(center + v);
        }
    }
    endContour();
}

} // namespace tessera::render::detail
