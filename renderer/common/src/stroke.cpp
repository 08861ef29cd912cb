#include "tessera/render/stroke.h"

#include "dash_internal.h"
#include "flatten_internal.h"
#include "outline_writer.h"
#include "vec_math.h"

#include <algorithm>
#include <cmath>

namespace tessera::render {
namespace {

using dl::Point;

/// Points closer than this fraction of the tolerance to the previous point are dropped: a
/// segment that short has no reliable direction, and dropping it moves the outline by less.
constexpr float kCoincidentFraction = 0.01f;
/// ... or closer than this times |x| + |y| (a few float ulps of the coordinates).
constexpr float kCoincidentRelative = 5e-7f;
/// Kites (see outline_writer.cpp) lie within 4 radii of their vertex: a closed loop wider than
/// 8 radii has two vertices whose kites are disjoint, so no point is in all of them.
constexpr float kKiteSafeExtentInRadii = 8.0f;

} // namespace

size_t Stroker::prepareContour(std::span<const Point> points, std::span<const uint8_t> smooth,
                               bool closed, float epsilon) {
    mPoints.clear();
    mSmooth.clear();
    mDirections.clear();
    mLengths.clear();
    auto near = [epsilon](Point a, Point b) {
        const Point d = b - a;
        const float eps = std::max(epsilon, kCoincidentRelative * (std::abs(b.x) + std::abs(b.y)));
        return !(detail::dot(d, d) > eps * eps); // NaN counts as near: dropped
    };
    Point lo = points[0], hi = points[0];
    mPoints.push_back(points[0]);
    mSmooth.push_back(smooth.empty() ? 0 : smooth[0]);
    for (size_t i = 1; i < points.size(); ++i) {
        const Point p = points[i];
        const uint8_t s = smooth.empty() ? 0 : smooth[i];
        if (near(mPoints.back(), p)) {
            mSmooth.back() &= s; // a path vertex wins over a curve point
            continue;
        }
        const Point d = p - mPoints.back();
        const float len = detail::length(d);
        mDirections.push_back(d / len);
        mLengths.push_back(len);
        mPoints.push_back(p);
        mSmooth.push_back(s);
        lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
        hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
    }
    if (closed) {
        while (mPoints.size() >= 2 && near(mPoints.back(), mPoints.front())) {
            mPoints.pop_back();
            mSmooth.pop_back();
            mDirections.pop_back();
            mLengths.pop_back();
        }
        mSmooth.front() = 0; // the subpath's start is a path vertex
        if (mPoints.size() >= 2) {
            const Point d = mPoints.front() - mPoints.back();
            const float len = detail::length(d);
            mDirections.push_back(d / len);
            mLengths.push_back(len);
        }
    }
    mExtent = std::max(hi.x - lo.x, hi.y - lo.y);
    return mPoints.size();
}

void Stroker::strokeContours(const FlatPath& lines, std::span<const uint8_t> smooth,
                             std::span<const Point> startDirections,
                             detail::OutlineWriter& writer) {
    const detail::OutlineStyle& style = writer.style();
    const float epsilon = kCoincidentFraction * style.tolerance;
    for (size_t c = 0; c < lines.contourCount(); ++c) {
        const std::span<const Point> points = lines.contour(c);
        const bool closed = lines.contourClosed[c] != 0;
        if (points.empty() || (points.size() == 1 && !closed)) continue; // lone moveTo: nothing
        const size_t k = prepareContour(
            points, smooth.subspan(lines.contourBegin(c), points.size()), closed, epsilon);
        const detail::Polyline line{mPoints, mSmooth, mDirections, mLengths};
        if (k == 1) {
            // Zero-length subpath: PDF §8.4.3.3 / SVG 2 §13.4: dots for round and square caps.
            if (style.cap != dl::LineCap::kButt) {
                writer.zeroLengthSubpath(mPoints[0], startDirections.empty() ? Point{1, 0}
                                                                             : startDirections[c]);
            }
        } else if (closed && k == 2) {
            // There and back: a segment whose two 180° joins act as caps (round or none).
            const bool round = style.join == dl::LineJoin::kRound;
            writer.openContour(line, round ? dl::LineCap::kRound : dl::LineCap::kButt);
        } else if (closed) {
            writer.closedContour(line, mExtent <= kKiteSafeExtentInRadii * style.radius);
        } else {
            writer.openContour(line, style.cap);
        }
    }
}

void Stroker::stroke(std::span<const dl::Verb> verbs, std::span<const dl::Point> points,
                     const dl::Affine& m, const StrokeParams& params, float tolerance,
                     FlatPath& out) {
    const float scale = m.maxScale();
    if (!m.isFinite() || !(scale > 0) || !std::isfinite(scale) || m.determinant() == 0) return;
    if (!(params.width >= 0) || !std::isfinite(params.width)) return;
    if (!(tolerance > 0)) tolerance = kDefaultTolerance;
    const float userTolerance = tolerance / scale;

    mFlat.clear();
    mFlatSmooth.clear();
    detail::flattenPathMarked(verbs, points, dl::Affine::identity(), userTolerance, mFlat,
                              &mFlatSmooth);
    FlatPath* lines = &mFlat;
    std::span<const uint8_t> smooth = mFlatSmooth;
    std::span<const Point> startDirections;
    if (!params.dashes.empty()) {
        mDashed.clear();
        mDashedSmooth.clear();
        mDashDirections.clear();
        if (detail::dashPolyline(mFlat, mFlatSmooth, params.dashes, params.dashPhase, mDashed,
                                 &mDashedSmooth, &mDashDirections)) {
            lines = &mDashed;
            smooth = mDashedSmooth;
            startDirections = mDashDirections;
        }
    }

    detail::OutlineStyle style{params.width * 0.5f, params.join, params.cap, params.miterLimit,
                               userTolerance};
    bool transform = true;
    if (params.width == 0) {
        // Hairline (PDF §8.4.3.2): the thinnest line, here 1 device pixel, drawn in device
        // space. Dashes were measured in user space above.
        for (Point& p : lines->points)
            p = m.apply(p);
        style = {0.5f, params.join, dl::LineCap::kButt, params.miterLimit, tolerance};
        transform = false;
    }
    const float ratio = style.tolerance / style.radius;
    if (ratio != mArcRatio) { // strokes come in few distinct pens: cache the trigonometry
        const detail::ArcSteps a = detail::ArcSteps::forRatio(ratio);
        mArcRatio = ratio;
        mArcHalfTurn = a.halfTurn;
        mArcStep = a.step;
        mArcCos = a.cosStep;
        mArcSin = a.sinStep;
    }
    const detail::ArcSteps arcs{mArcRatio, mArcHalfTurn, mArcStep, mArcCos, mArcSin};
    detail::OutlineWriter writer(style, arcs, m, transform, out, mRightSide);
    strokeContours(*lines, smooth, startDirections, writer);
}

} // namespace tessera::render
