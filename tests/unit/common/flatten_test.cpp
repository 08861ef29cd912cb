#include "outline_measure.h"
#include "tessera/render/flatten.h"

#include <array>
#include <gtest/gtest.h>
#include <random>

namespace tessera::render {
namespace {

using dl::Affine;
using dl::Point;
using test::TestPath;

void flatten(const TestPath& path, const Affine& m, float tolerance, FlatPath& out) {
    flattenPath(path.verbs, path.points, m, tolerance, out);
}

TEST(Flatten, LinesAndMovesPassThroughExactly) {
    TestPath path;
    path.moveTo(1.5f, 2.25f).lineTo(10, 3).lineTo(7, -4).close().moveTo(100, 100).lineTo(50, 60);
    const Affine m{1.5f, 0.25f, -0.5f, 2.0f, 3.0f, -7.0f};
    FlatPath out;
    flatten(path, m, 0.1f, out);
    ASSERT_EQ(out.contourCount(), 2u);
    EXPECT_EQ(out.contourEnds[0], 3u);
    EXPECT_EQ(out.contourEnds[1], 5u);
    EXPECT_EQ(out.contourClosed[0], 1);
    EXPECT_EQ(out.contourClosed[1], 0);
    const std::array<Point, 5> expected = {m.apply({1.5f, 2.25f}), m.apply({10, 3}),
                                           m.apply({7, -4}), m.apply({100, 100}),
                                           m.apply({50, 60})};
    ASSERT_EQ(out.points.size(), expected.size());
    for (size_t i = 0; i < expected.size(); ++i) {
        EXPECT_EQ(out.points[i].x, expected[i].x) << i;
        EXPECT_EQ(out.points[i].y, expected[i].y) << i;
    }
}

TEST(Flatten, AppendsWithoutClearing) {
    TestPath path;
    path.moveTo(0, 0).lineTo(1, 0);
    FlatPath out;
    flatten(path, Affine::identity(), 0.1f, out);
    flatten(path, Affine::translate(5, 0), 0.1f, out);
    ASSERT_EQ(out.contourCount(), 2u);
    EXPECT_EQ(out.contourEnds[1], 4u);
    EXPECT_EQ(out.points[2].x, 5.0f);
    out.clear();
    EXPECT_EQ(out.contourCount(), 0u);
    EXPECT_TRUE(out.points.empty());
}

TEST(Flatten, KeepsDegenerateSubpaths) {
    TestPath path;
    path.moveTo(1, 1).moveTo(2, 2).close().moveTo(3, 3);
    FlatPath out;
    flatten(path, Affine::identity(), 0.1f, out);
    ASSERT_EQ(out.contourCount(), 3u);
    EXPECT_EQ(out.contour(0).size(), 1u);
    EXPECT_EQ(out.contour(1).size(), 1u);
    EXPECT_EQ(out.contourClosed[1], 1);
    EXPECT_EQ(out.contourClosed[2], 0);
    EXPECT_EQ(out.points[1].x, 2.0f);
}

TEST(Flatten, DrawingAfterCloseStartsAtSubpathStart) {
    TestPath path;
    path.moveTo(1, 1).lineTo(5, 1).lineTo(5, 5).close().lineTo(9, 9);
    FlatPath out;
    flatten(path, Affine::identity(), 0.1f, out);
    ASSERT_EQ(out.contourCount(), 2u);
    const auto second = out.contour(1);
    ASSERT_EQ(second.size(), 2u);
    EXPECT_EQ(second[0], Point(1, 1));
    EXPECT_EQ(second[1], Point(9, 9));
}

TEST(Flatten, CurveEndpointsAreExact) {
    TestPath path;
    path.moveTo(0, 0).quadTo(5, 10, 10, 0).cubicTo(12, 3, 15, -3, 20.5f, 1.25f);
    FlatPath out;
    flatten(path, Affine::identity(), 0.1f, out);
    ASSERT_EQ(out.contourCount(), 1u);
    EXPECT_EQ(out.points.back(), Point(20.5f, 1.25f));
    bool sawQuadEnd = false;
    for (const Point p : out.points)
        sawQuadEnd |= p == Point(10, 0);
    EXPECT_TRUE(sawQuadEnd);
}

// ---- Error bound ------------------------------------------------------------------------------

struct Dvec {
    double x, y;
};

Dvec applyDouble(const Affine& m, Point p) {
    return {double(m.a) * p.x + double(m.c) * p.y + m.e,
            double(m.b) * p.x + double(m.d) * p.y + m.f};
}

/// de Casteljau in double.
Dvec bezier(std::vector<Dvec> c, double t) {
    for (size_t n = c.size(); n > 1; --n) {
        for (size_t i = 0; i + 1 < n; ++i) {
            c[i] = {c[i].x + (c[i + 1].x - c[i].x) * t, c[i].y + (c[i + 1].y - c[i].y) * t};
        }
    }
    return c[0];
}

/// Segments the documented bound asks for: ceil(sqrt(d(d-1)/8 · M / tol)).
uint32_t wangCount(const std::vector<Dvec>& c, double tol) {
    double m = 0;
    for (size_t i = 0; i + 2 < c.size(); ++i) {
        m = std::max(m, std::hypot(c[i].x - 2 * c[i + 1].x + c[i + 2].x,
                                   c[i].y - 2 * c[i + 1].y + c[i + 2].y));
    }
    const double d = static_cast<double>(c.size() - 1);
    return std::max(1u, static_cast<uint32_t>(std::ceil(std::sqrt(d * (d - 1) / 8 * m / tol))));
}

/// Max distance from dense samples of the curve to the polyline `line` that splits it at
/// uniform t, using the chord around each sample's parameter and its neighbours (an upper
/// bound of the distance to the whole polyline).
double uniformSplitError(const std::vector<Dvec>& c, const std::vector<Point>& line) {
    const size_t n = line.size() - 1;
    const int samples = 3000;
    double worst = 0;
    for (int j = 0; j <= samples; ++j) {
        const double t = double(j) / samples;
        const Dvec q = bezier(c, t);
        const size_t k = std::min(n - 1, static_cast<size_t>(t * double(n)));
        double best = 1e30;
        for (size_t s = (k == 0 ? 0 : k - 1); s <= std::min(n - 1, k + 1); ++s) {
            best = std::min(
                best, test::distanceToSegment({float(q.x), float(q.y)}, line[s], line[s + 1]));
        }
        worst = std::max(worst, best);
    }
    return worst;
}

/// Fewest uniform-t chords that meet the tolerance (binary search on measured error).
size_t fewestUniformChords(const std::vector<Dvec>& c, double tol, size_t upper) {
    size_t lo = 1, hi = upper;
    while (lo < hi) {
        const size_t mid = (lo + hi) / 2;
        std::vector<Point> line;
        for (size_t i = 0; i <= mid; ++i) {
            const Dvec p = bezier(c, double(i) / double(mid));
            line.push_back({float(p.x), float(p.y)});
        }
        if (uniformSplitError(c, line) <= tol)
            hi = mid;
        else
            lo = mid + 1;
    }
    return lo;
}

struct CurveCase {
    std::vector<Point> control; // user space
    Affine m;
    float tolerance;
};

CurveCase randomCase(std::mt19937& rng, int degree) {
    std::uniform_real_distribution<float> coord(-50, 50), angle(0, 6.2831853f),
        logScale(-1.5f, 1.5f), skew(-0.5f, 0.5f);
    CurveCase c;
    for (int i = 0; i <= degree; ++i)
        c.control.push_back({coord(rng), coord(rng)});
    const float r = angle(rng), sx = std::exp(logScale(rng)), sy = std::exp(logScale(rng));
    const Affine rotate{std::cos(r), std::sin(r), -std::sin(r), std::cos(r), 0, 0};
    const Affine shear{1, 0, skew(rng), 1, coord(rng), coord(rng)};
    c.m = Affine::scale(sx, sy).then(shear).then(rotate);
    const std::array<float, 3> tolerances = {0.05f, 0.1f, 0.5f};
    c.tolerance = tolerances[rng() % 3];
    return c;
}

struct CurveStats {
    double worstError = 0;  ///< max error / tolerance
    double sumOverhead = 0; ///< sum of segments / fewest uniform chords
    double worstOverhead = 0;
    int curves = 0;
};

void checkCurve(const CurveCase& c, CurveStats& stats) {
    TestPath path;
    path.moveTo(c.control[0].x, c.control[0].y);
    if (c.control.size() == 3)
        path.quadTo(c.control[1].x, c.control[1].y, c.control[2].x, c.control[2].y);
    else
        path.cubicTo(c.control[1].x, c.control[1].y, c.control[2].x, c.control[2].y, c.control[3].x,
                     c.control[3].y);
    FlatPath out;
    flattenPath(path.verbs, path.points, c.m, c.tolerance, out);
    std::vector<Dvec> dev;
    for (const Point p : c.control)
        dev.push_back(applyDouble(c.m, p));
    const size_t n = out.points.size() - 1;
    ASSERT_EQ(n, wangCount(dev, c.tolerance)); // the documented bound, no more
    const double error = uniformSplitError(dev, out.points);
    EXPECT_LE(error, c.tolerance * 1.01) << "n=" << n;
    const double overhead = double(n) / double(fewestUniformChords(dev, c.tolerance, n));
    stats.worstError = std::max(stats.worstError, error / c.tolerance);
    stats.sumOverhead += overhead;
    stats.worstOverhead = std::max(stats.worstOverhead, overhead);
    ++stats.curves;
}

void reportAndCheck(const char* what, const CurveStats& stats, double minWorstError) {
    const double meanOverhead = stats.sumOverhead / stats.curves;
    std::printf("%s: max error / tolerance %.3f; segments / fewest uniform chords: mean %.2f, "
                "max %.2f\n",
                what, stats.worstError, meanOverhead, stats.worstOverhead);
    EXPECT_GT(stats.worstError, minWorstError); // the bound is not wildly loose...
    // ...and the count not far above what uniform-t splitting needs (Wang's bound ignores that
    // B'' varies along a cubic and that its tangential part costs no distance).
    EXPECT_LT(meanOverhead, 2.0);
}

TEST(Flatten, CubicsStayWithinToleranceUnderRandomTransforms) {
    std::mt19937 rng(1234);
    CurveStats stats;
    for (int i = 0; i < 300; ++i)
        checkCurve(randomCase(rng, 3), stats);
    reportAndCheck("cubics", stats, 0.5);
}

TEST(Flatten, QuadsStayWithinToleranceUnderRandomTransforms) {
    std::mt19937 rng(99);
    CurveStats stats;
    for (int i = 0; i < 300; ++i)
        checkCurve(randomCase(rng, 2), stats);
    reportAndCheck("quads", stats, 0.9); // quads nearly reach the bound
}

TEST(Flatten, SegmentCountIsBoundedForExtremeScales) {
    TestPath path;
    path.moveTo(0, 0).cubicTo(10, 20, 30, -20, 40, 0).quadTo(50, 30, 60, 0);
    FlatPath huge, tiny;
    flatten(path, Affine::scale(1e9f, 1e9f), 0.1f, huge);
    flatten(path, Affine::scale(1e-9f, 1e-9f), 0.1f, tiny);
    EXPECT_EQ(huge.points.size(), 1 + 2 * size_t{kMaxCurveSegments});
    EXPECT_EQ(tiny.points.size(), 3u); // one chord per curve
    EXPECT_TRUE(test::allFinite(huge));
}

TEST(Flatten, StraightCurveIsOneSegment) {
    TestPath path;
    path.moveTo(0, 0).cubicTo(1, 1, 2, 2, 3, 3); // control points evenly on a line: B'' = 0
    FlatPath out;
    flatten(path, Affine::identity(), 0.1f, out);
    EXPECT_EQ(out.points.size(), 2u);
}

} // namespace
} // namespace tessera::render
