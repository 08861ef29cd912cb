#include "tessera/render/flatten.h"

#include "flatten_internal.h"
#include "vec_math.h"

#include <algorithm>
#include <cmath>

namespace tessera::render {
namespace detail {
namespace {

using dl::Point;

/// Chords needed for a degree-d Bezier (Wang's formula). Splitting at uniform t into n chords,
/// the chord error is at most h²/8 · max|B''| with h = 1/n (linear interpolation error of a C²
/// curve, valid per direction hence for the distance), and |B''| <= d(d-1)·M where M is the
/// largest second difference of the control points. So n = ceil(sqrt(d(d-1)·M / (8·tol))).
/// `degreeFactor` is d(d-1)/8: 1/4 for quadratics, 3/4 for cubics. Takes M² to skip the square
/// roots in the common case n = 1 (factor·M <= tol).
uint32_t wangSegmentCount(float maxSecondDifference2, float degreeFactor, float tolerance) {
    const float scaled2 = degreeFactor * degreeFactor * maxSecondDifference2;
    if (scaled2 <= tolerance * tolerance) return 1;
    const float n = std::ceil(std::sqrt(std::sqrt(scaled2) / tolerance));
    if (!(n < static_cast<float>(kMaxCurveSegments))) return kMaxCurveSegments; // also NaN
    return static_cast<uint32_t>(n);
}

/// Builds contours from verbs; points arrive already transformed.
class ContourBuilder {
  public:
    ContourBuilder(FlatPath& out, std::vector<uint8_t>* smooth, float tolerance, Point origin)
        : mOut(out), mSmooth(smooth), mTolerance(tolerance), mStart(origin) {}

    void moveTo(Point p) {
        finish(false);
        mStart = p;
        begin();
    }
    void lineTo(Point p) {
        ensureOpen();
        push(p, 0);
    }
    void quadTo(Point p1, Point p2) {
        ensureOpen();
        const Point p0 = mOut.points.back();
        const Point a = p0 - p1 * 2.0f + p2, b = (p1 - p0) * 2.0f;
        const uint32_t n = wangSegmentCount(dot(a, a), 0.25f, mTolerance);
        if (n == 1) return push(p2, 0);
        const float dt = 1.0f / static_cast<float>(n);
        for (uint32_t i = 1; i < n; ++i) {
            const float t = static_cast<float>(i) * dt;
            push((a * t + b) * t + p0, 1);
        }
        push(p2, 0);
    }
    void cubicTo(Point p1, Point p2, Point p3) {
        ensureOpen();
        const Point p0 = mOut.points.back();
        const Point d1 = p0 - p1 * 2.0f + p2, d2 = p1 - p2 * 2.0f + p3;
        const uint32_t n = wangSegmentCount(std::max(dot(d1, d1), dot(d2, d2)), 0.75f, mTolerance);
        if (n == 1) return push(p3, 0);
        // Power basis: B(t) = ((a·t + b)·t + c)·t + p0.
        const Point a = p3 - p0 + (p1 - p2) * 3.0f, b = d1 * 3.0f, c = (p1 - p0) * 3.0f;
        const float dt = 1.0f / static_cast<float>(n);
        for (uint32_t i = 1; i < n; ++i) {
            const float t = static_cast<float>(i) * dt;
            push(((a * t + b) * t + c) * t + p0, 1);
        }
        push(p3, 0);
    }
    /// Ends the subpath; the current point returns to its start (PDF §8.5.2.1, `h`).
    void close() { finish(true); }
    void finish(bool closed) {
        if (!mOpen) return;
        mOut.contourEnds.push_back(static_cast<uint32_t>(mOut.points.size()));
        mOut.contourClosed.push_back(closed ? 1 : 0);
        mOpen = false;
    }

  private:
    void begin() {
        push(mStart, 0);
        mOpen = true;
    }
    void ensureOpen() {
        if (!mOpen) begin();
    }
    void push(Point p, uint8_t smooth) {
        mOut.points.push_back(p);
        if (mSmooth) mSmooth->push_back(smooth);
    }

    FlatPath& mOut;
    std::vector<uint8_t>* mSmooth;
    float mTolerance;
    Point mStart;
    bool mOpen = false;
};

} // namespace

void flattenPathMarked(std::span<const dl::Verb> verbs, std::span<const dl::Point> points,
                       const dl::Affine& m, float tolerance, FlatPath& out,
                       std::vector<uint8_t>* smooth) {
    ContourBuilder builder(out, smooth, tolerance, m.apply({0, 0}));
    size_t next = 0;
    for (const dl::Verb verb : verbs) {
        const size_t count = static_cast<size_t>(dl::verbPointCount(verb));
        if (next + count > points.size()) break;
        const Point* p = points.data() + next;
        next += count;
        switch (verb) {
        case dl::Verb::kMoveTo: builder.moveTo(m.apply(p[0])); break;
        case dl::Verb::kLineTo: builder.lineTo(m.apply(p[0])); break;
        case dl::Verb::kQuadTo: builder.quadTo(m.apply(p[0]), m.apply(p[1])); break;
        case dl::Verb::kCubicTo:
            builder.cubicTo(m.apply(p[0]), m.apply(p[1]), m.apply(p[2]));
            break;
        case dl::Verb::kClose: builder.close(); break;
        }
    }
    builder.finish(false);
}

} // namespace detail

void flattenPath(std::span<const dl::Verb> verbs, std::span<const dl::Point> points,
                 const dl::Affine& m, float tolerance, FlatPath& out) {
    detail::flattenPathMarked(verbs, points, m, tolerance, out, nullptr);
}

} // namespace tessera::render
