// Stroke geometry on curves and small loops: thick strokes, no holes, no spikes, no allocation.
#include "outline_measure.h"
#include "tessera/render/stroke.h"

#include <atomic>
#include <cstdlib>
#include <gtest/gtest.h>
#include <new>
#include <numbers>

namespace {
std::atomic<long> gAllocations{0};
} // namespace

// Counts heap allocations of the whole test binary, for the no-allocation test.
void* operator new(std::size_t size) {
    gAllocations.fetch_add(1, std::memory_order_relaxed);
    void* p = std::malloc(size == 0 ? 1 : size);
    if (p == nullptr) std::abort();
    return p;
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace tessera::render {
namespace {

using dl::Affine;
using dl::LineCap;
using dl::LineJoin;
using dl::Point;
using dl::Rect;
using test::TestPath;

constexpr double kPi = std::numbers::pi;

FlatPath strokePath(const TestPath& path, const StrokeParams& params,
                    const Affine& m = Affine::identity(), float tolerance = 0.1f) {
    Stroker stroker;
    FlatPath out;
    stroker.stroke(path.verbs, path.points, m, params, tolerance, out);
    EXPECT_TRUE(test::allFinite(out));
    return out;
}

StrokeParams pen(float width, LineCap cap = LineCap::kButt, LineJoin join = LineJoin::kMiter) {
    StrokeParams p;
    p.width = width;
    p.cap = cap;
    p.join = join;
    return p;
}

TEST(StrokeShapes, ThickCircleIsAnAnnulus) {
    TestPath path;
    path.circle(0, 0, 10);
    const FlatPath out = strokePath(path, pen(4), Affine::identity(), 0.01f);
    ASSERT_EQ(out.contourCount(), 2u);
    const double area = test::nonzeroArea(out, {-13, -13, 13, 13}, 0.02);
    EXPECT_NEAR(area, kPi * (144 - 64), 0.005 * kPi * 80);
    EXPECT_EQ(test::windingNumber(out, {0, 0}), 0);
    for (const Point p : out.points) {
        const double d = std::hypot(p.x, p.y);
        // Outline points lie on r = 8 or 12 (or inside the stroke): no spikes past the pen.
        EXPECT_LE(d, 12 + 0.02);
        EXPECT_GE(d, 8 - 0.02);
    }
}

TEST(StrokeShapes, StrokeWiderThanTheLoopHasNoHole) {
    TestPath circle;
    circle.circle(0, 0, 10);
    const FlatPath disc = strokePath(circle, pen(30), Affine::identity(), 0.02f);
    EXPECT_NE(test::windingNumber(disc, {0, 0}), 0);
    EXPECT_NEAR(test::nonzeroArea(disc, {-26, -26, 26, 26}, 0.05), kPi * 25 * 25,
                0.005 * kPi * 625);
    // An equilateral triangle of side 10 with width 8: every inner corner could use the
    // offset-line intersection, and all three kites contain the centre; it must stay covered.
    TestPath triangle;
    const float h = 10 * std::sqrt(3.0f) / 2;
    triangle.moveTo(0, 0).lineTo(10, 0).lineTo(5, h).close();
    const FlatPath solid = strokePath(triangle, pen(8));
    EXPECT_NE(test::windingNumber(solid, {5, h / 3}), 0);
    // The outline is the outer miter triangle: inradius 10/(2·sqrt 3) + 4.
    const double inradius = 10 / (2 * std::sqrt(3.0)) + 4, side = inradius * 2 * std::sqrt(3.0);
    EXPECT_NEAR(test::nonzeroArea(solid, {-10, -8, 20, 20}, 0.02), std::sqrt(3.0) / 4 * side * side,
                0.3);
}

TEST(StrokeShapes, SmallRegularPolygonsHaveNoHoles) {
    // Where the pen is wider than the apothem the centre is inside the stroke; otherwise a hole.
    for (int sides = 3; sides <= 40; ++sides) {
        const float radius = 10;
        const float apothem =
            radius * std::cos(std::numbers::pi_v<float> / static_cast<float>(sides));
        for (const float width : {12.0f, 16.0f, 20.0f, 24.0f, 30.0f}) {
            TestPath path;
            for (int i = 0; i < sides; ++i) {
                const float a = 2 * std::numbers::pi_v<float> * static_cast<float>(i) /
                                static_cast<float>(sides);
                if (i == 0)
                    path.moveTo(radius * std::cos(a), radius * std::sin(a));
                else
                    path.lineTo(radius * std::cos(a), radius * std::sin(a));
            }
            path.close();
            for (const LineJoin join : {LineJoin::kMiter, LineJoin::kRound, LineJoin::kBevel}) {
                const FlatPath out = strokePath(path, pen(width, LineCap::kButt, join));
                const bool covered = test::windingNumber(out, {0.01f, 0.02f}) != 0;
                if (width / 2 > apothem + 0.05f) {
                    EXPECT_TRUE(covered) << sides << " " << width;
                } else if (width / 2 < apothem - 0.05f) {
                    EXPECT_FALSE(covered) << sides << " " << width;
                }
            }
        }
    }
}

/// A sharp U-turn inside one curve, stroked thick with miter joins: curve-interior vertices get
/// round joins, so the outline stays within the pen of the true curve (no miter spikes) and
/// covers everything within the pen (no cracks).
TEST(StrokeShapes, CurveInteriorsGetRoundJoins) {
    TestPath path;
    path.moveTo(0, 0).quadTo(40, 1, 0, 2);
    const float r = 3, tol = 0.05f;
    const FlatPath out =
        strokePath(path, pen(2 * r, LineCap::kButt, LineJoin::kMiter), Affine::identity(), tol);
    std::vector<Point> curve;
    for (int i = 0; i <= 4000; ++i) {
        const float t = static_cast<float>(i) / 4000, u = 1 - t;
        curve.push_back(Point(0, 0) * (u * u) + Point(40, 1) * (2 * u * t) + Point(0, 2) * (t * t));
    }
    auto distanceToCurve = [&](Point p) {
        double d = 1e30;
        for (size_t i = 0; i + 1 < curve.size(); ++i)
            d = std::min(d, test::distanceToSegment(p, curve[i], curve[i + 1]));
        return d;
    };
    for (const Point p : out.points)
        EXPECT_LE(distanceToCurve(p), r + 2 * tol);
    // Points at distance r - 2·tol along the normals at the curve's tip must be covered.
    for (const Point tip : {curve[1990], curve[2000], curve[2010]}) {
        for (int k = 0; k < 64; ++k) {
            const float a = 2 * std::numbers::pi_v<float> * static_cast<float>(k) / 64;
            const Point p = tip + Point(std::cos(a), std::sin(a)) * (r - 2 * tol);
            EXPECT_NE(test::windingNumber(out, p), 0) << p.x << "," << p.y;
        }
    }
}

TEST(StrokeShapes, ThinStrokeOnCurvesDoesNotOverlapItself) {
    TestPath path;
    path.moveTo(0, 0).cubicTo(30, 40, 60, -40, 90, 0).cubicTo(100, 20, 110, 20, 120, 0);
    const FlatPath out = strokePath(path, pen(1.5f, LineCap::kRound, LineJoin::kRound));
    ASSERT_EQ(out.contourCount(), 1u);
    EXPECT_EQ(test::maxAbsWinding(out, {-2, -20, 122, 20}, 0.05), 1);
}

TEST(StrokeShapes, StrokerAllocatesNothingAfterWarmUp) {
    TestPath path;
    path.circle(50, 50, 30)
        .moveTo(0, 0)
        .lineTo(100, 0)
        .cubicTo(120, 50, 80, 70, 100, 100)
        .moveTo(5, 5)
        .close();
    const float dashes[] = {5, 2, 0, 2};
    StrokeParams p = pen(3, LineCap::kRound, LineJoin::kRound);
    p.dashes = dashes;
    Stroker stroker;
    FlatPath out;
    auto strokeBoth = [&] { // dashed, then solid, into an `out` that keeps its capacity
        p.dashes = dashes;
        out.clear();
        stroker.stroke(path.verbs, path.points, Affine::scale(2, 2), p, 0.1f, out);
        p.dashes = {};
        out.clear();
        stroker.stroke(path.verbs, path.points, Affine::scale(2, 2), p, 0.1f, out);
    };
    strokeBoth();
    const size_t expected = out.points.size();
    const long before = gAllocations.load();
    strokeBoth();
    strokeBoth();
    const long after = gAllocations.load();
    EXPECT_EQ(after - before, 0);
    EXPECT_EQ(out.points.size(), expected);
    EXPECT_GT(out.points.size(), 100u);
}

} // namespace
} // namespace tessera::render
