// Stroke geometry: caps, joins, miter limit, degenerate subpaths, transforms, hairlines.
#include "tessera/render/stroke.h"

#include "outline_measure.h"

#include <gtest/gtest.h>

#include <numbers>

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

TestPath horizontalLine() {
    TestPath path;
    path.moveTo(0, 0).lineTo(10, 0);
    return path;
}

TEST(Stroke, ButtCapLineIsExactRectangle) {
    const FlatPath out = strokePath(horizontalLine(), pen(2));
    ASSERT_EQ(out.contourCount(), 1u);
    EXPECT_EQ(out.contourClosed[0], 1);
    EXPECT_DOUBLE_EQ(std::abs(test::signedArea(out)), 20.0);
    const Rect b = test::bounds(out);
    EXPECT_EQ(b, (Rect{0, -1, 10, 1}));
}

TEST(Stroke, SquareCapExtendsByHalfWidth) {
    const FlatPath out = strokePath(horizontalLine(), pen(2, LineCap::kSquare));
    EXPECT_NEAR(std::abs(test::signedArea(out)), 24.0, 1e-4);
    EXPECT_EQ(test::bounds(out), (Rect{-1, -1, 11, 1}));
}

TEST(Stroke, RoundCapAddsADiscWithinTolerance) {
    for (const float tol : {0.1f, 0.01f, 0.001f}) {
        const FlatPath out = strokePath(horizontalLine(), pen(2, LineCap::kRound), Affine::identity(), tol);
        const double area = std::abs(test::signedArea(out));
        // Inscribed polygon: loses at most perimeter × tolerance, never exceeds the disc.
        EXPECT_LE(area, 20 + kPi + 1e-4) << tol;
        EXPECT_GE(area, 20 + kPi - 2 * kPi * tol) << tol;
        const Rect b = test::bounds(out);
        EXPECT_NEAR(b.x0, -1, 1e-5);
        EXPECT_NEAR(b.x1, 11, 1e-5);
        for (const Point p : out.points) {
            const float cx = std::clamp(p.x, 0.0f, 10.0f);
            const double d = std::hypot(p.x - cx, p.y);
            EXPECT_LE(d, 1 + 1e-5);
            EXPECT_GE(d, 1 - tol - 1e-5); // boundary points lie on the pen's edge
        }
    }
}

TEST(Stroke, AllContoursShareOneOrientation) {
    TestPath path;
    path.moveTo(0, 0).lineTo(10, 0).moveTo(5, -5).lineTo(5, 5).moveTo(20, 0).lineTo(12, 3);
    const FlatPath out = strokePath(path, pen(2, LineCap::kRound));
    ASSERT_EQ(out.contourCount(), 3u);
    const double first = test::contourSignedArea(out, 0);
    for (size_t c = 1; c < out.contourCount(); ++c) {
        EXPECT_GT(first * test::contourSignedArea(out, c), 0) << c;
    }
    // So the crossing's overlap is counted once (an opposite orientation would cancel it).
    TestPath cross;
    cross.moveTo(0, 0).lineTo(10, 0).moveTo(5, -5).lineTo(5, 5);
    const FlatPath plus = strokePath(cross, pen(2));
    EXPECT_NEAR(test::nonzeroArea(plus, {-1, -6, 11, 6}, 0.02), 36.0, 0.05);
}

TEST(Stroke, ClosedSquareMiterIsFrameWithoutOverlap) {
    TestPath path;
    path.moveTo(0, 0).lineTo(10, 0).lineTo(10, 10).lineTo(0, 10).close();
    const FlatPath out = strokePath(path, pen(2));
    ASSERT_EQ(out.contourCount(), 2u); // left loop, right loop reversed
    EXPECT_EQ(test::bounds(out), (Rect{-1, -1, 11, 11}));
    EXPECT_NEAR(test::nonzeroArea(out, {-2, -2, 12, 12}, 0.02), 144.0 - 64.0, 0.05);
    // Inner corners meet at the offset lines' intersection: no overlap, exact shoelace area.
    EXPECT_NEAR(std::abs(test::signedArea(out)), 80.0, 1e-3);
    EXPECT_EQ(test::maxAbsWinding(out, {-2, -2, 12, 12}, 0.05), 1);
    EXPECT_EQ(test::windingNumber(out, {5, 5}), 0); // the hole stays a hole
}

TEST(Stroke, ClosedSquareWithExplicitReturnMatches) {
    TestPath path;
    path.moveTo(0, 0).lineTo(10, 0).lineTo(10, 10).lineTo(0, 10).lineTo(0, 0).close();
    const FlatPath out = strokePath(path, pen(2));
    EXPECT_NEAR(std::abs(test::signedArea(out)), 80.0, 1e-3);
    EXPECT_EQ(test::bounds(out), (Rect{-1, -1, 11, 11}));
}

TEST(Stroke, OpenSquareHasCapsNotJoinAtStart) {
    TestPath path;
    path.moveTo(0, 0).lineTo(10, 0).lineTo(10, 10).lineTo(0, 10).lineTo(0, 0);
    const FlatPath out = strokePath(path, pen(2));
    ASSERT_EQ(out.contourCount(), 1u);
    EXPECT_EQ(test::windingNumber(out, {-0.9f, -0.9f}), 0); // butt caps leave the corner open
    EXPECT_NE(test::windingNumber(out, {10.9f, -0.9f}), 0); // a miter join fills this one
}

/// The corner joins of an L: quads [0,10]×[-2,2] and [8,12]×[0,10] (union 76) plus the outer
/// wedge in x > 10, y < 0: miter square 4, quarter disc pi·4/4, bevel triangle 2.
TEST(Stroke, JoinsAddTheirWedge) {
    TestPath path;
    path.moveTo(0, 0).lineTo(10, 0).lineTo(10, 10);
    const Rect box{-1, -3, 13, 11};
    const double step = 0.01;
    const FlatPath miter = strokePath(path, pen(4, LineCap::kButt, LineJoin::kMiter));
    const FlatPath round = strokePath(path, pen(4, LineCap::kButt, LineJoin::kRound), Affine::identity(), 0.01f);
    const FlatPath bevel = strokePath(path, pen(4, LineCap::kButt, LineJoin::kBevel));
    EXPECT_NEAR(test::nonzeroArea(miter, box, step), 80.0, 0.02);
    EXPECT_NEAR(test::nonzeroArea(round, box, step), 76.0 + kPi, 0.1);
    EXPECT_NEAR(test::nonzeroArea(bevel, box, step), 78.0, 0.02);
    EXPECT_EQ(test::bounds(miter), (Rect{0, -2, 12, 10}));
    for (const Point p : round.points) {
        if (p.x > 10 && p.y < 0) {
            EXPECT_NEAR(std::hypot(p.x - 10, p.y), 2.0, 1e-4);
        }
    }
    for (const FlatPath* o : {&miter, &round, &bevel}) {
        EXPECT_EQ(test::maxAbsWinding(*o, box, 0.05), 1); // kites: no self-overlap
    }
}

/// A spike: the turn leaves an angle phi with 1/sin(phi/2) ≈ 20.
TEST(Stroke, MiterLimitFallsBackToBevel) {
    TestPath path;
    path.moveTo(0, 0).lineTo(10, 0).lineTo(0, 1);
    const Point q{10, 0};
    const double phi = std::atan2(1.0, 10.0), ratio = 1 / std::sin(phi / 2); // ≈ 20.0
    auto farthest = [&](const FlatPath& o) {
        double d = 0;
        for (const Point p : o.points) {
            if (p.x > 9) d = std::max(d, std::hypot(double(p.x - q.x), double(p.y - q.y)));
        }
        return d;
    };
    StrokeParams p = pen(2);
    p.miterLimit = 10;
    EXPECT_NEAR(farthest(strokePath(path, p)), 1.0, 1e-4); // bevel corners are r from q
    p.miterLimit = static_cast<float>(ratio) * 1.01f;
    EXPECT_NEAR(farthest(strokePath(path, p)), ratio, 1e-2); // the miter tip
    p.miterLimit = static_cast<float>(ratio) * 0.99f;
    EXPECT_NEAR(farthest(strokePath(path, p)), 1.0, 1e-4);
}

TEST(Stroke, CollinearSegmentsAddNoJoinPoints) {
    TestPath path;
    path.moveTo(0, 0).lineTo(5, 0).lineTo(10, 0);
    for (const LineJoin join : {LineJoin::kMiter, LineJoin::kRound, LineJoin::kBevel}) {
        const FlatPath out = strokePath(path, pen(2, LineCap::kButt, join));
        EXPECT_EQ(out.points.size(), 6u);
        EXPECT_NEAR(std::abs(test::signedArea(out)), 20.0, 1e-4);
    }
}

TEST(Stroke, ZeroLengthSegmentsAreSkipped) {
    TestPath path;
    path.moveTo(0, 0).lineTo(5, 0).lineTo(5, 0).lineTo(5, 0).lineTo(10, 0).lineTo(10, 0);
    const FlatPath out = strokePath(path, pen(2, LineCap::kSquare, LineJoin::kRound));
    EXPECT_EQ(out.points.size(), 10u); // 6 as above + 2 per square cap
    EXPECT_NEAR(std::abs(test::signedArea(out)), 24.0, 1e-4);
}

TEST(Stroke, TurnBackIsFiniteAndCapLike) {
    TestPath path;
    path.moveTo(0, 0).lineTo(10, 0).lineTo(0, 0);
    const Rect box{-2, -2, 12, 2};
    const FlatPath round = strokePath(path, pen(2, LineCap::kButt, LineJoin::kRound), Affine::identity(), 0.01f);
    EXPECT_NEAR(test::nonzeroArea(round, box, 0.01), 20 + kPi / 2, 0.05);
    EXPECT_NEAR(test::bounds(round).x1, 11.0f, 1e-4);
    const FlatPath miter = strokePath(path, pen(2, LineCap::kButt, LineJoin::kMiter));
    EXPECT_NEAR(test::nonzeroArea(miter, box, 0.01), 20, 0.02); // bevel: nothing beyond x = 10
    EXPECT_NEAR(test::bounds(miter).x1, 10.0f, 1e-4);
}

// ---- Degenerate subpaths --------------------------------------------------------------------

TEST(Stroke, ZeroLengthSubpathsBecomeDots) {
    TestPath closed, line, lone;
    closed.moveTo(10, 10).close();
    line.moveTo(10, 10).lineTo(10, 10);
    lone.moveTo(10, 10);
    for (const TestPath* path : {&closed, &line}) {
        const FlatPath round = strokePath(*path, pen(2, LineCap::kRound), Affine::identity(), 0.001f);
        ASSERT_EQ(round.contourCount(), 1u);
        EXPECT_NEAR(std::abs(test::signedArea(round)), kPi, 0.01);
        const FlatPath square = strokePath(*path, pen(2, LineCap::kSquare));
        EXPECT_NEAR(std::abs(test::signedArea(square)), 4.0, 1e-4);
        EXPECT_EQ(test::bounds(square), (Rect{9, 9, 11, 11})); // aligned with user space
        EXPECT_EQ(strokePath(*path, pen(2, LineCap::kButt)).contourCount(), 0u);
    }
    EXPECT_EQ(strokePath(lone, pen(2, LineCap::kRound)).contourCount(), 0u);
}

TEST(Stroke, SquareDotFollowsUserSpaceUnderRotation) {
    TestPath path;
    path.moveTo(0, 0).close();
    const float c = std::cos(0.5f), s = std::sin(0.5f);
    const FlatPath out = strokePath(path, pen(2, LineCap::kSquare), Affine{c, s, -s, c, 0, 0});
    ASSERT_EQ(out.points.size(), 4u);
    EXPECT_NEAR(out.points[0].x, c * -1 - s * 1, 1e-5); // corner (-1, 1) rotated
    EXPECT_NEAR(out.points[0].y, s * -1 + c * 1, 1e-5);
}

// ---- Transforms and hairlines ---------------------------------------------------------------

TEST(Stroke, NonUniformTransformMakesAnEllipticalPen) {
    const FlatPath out = strokePath(horizontalLine(), pen(2), Affine::scale(1, 3));
    EXPECT_EQ(test::bounds(out), (Rect{0, -3, 10, 3}));
    TestPath vertical;
    vertical.moveTo(0, 0).lineTo(0, 10);
    const FlatPath v = strokePath(vertical, pen(2), Affine::scale(2, 1));
    EXPECT_EQ(test::bounds(v), (Rect{-2, 0, 2, 10}));
    // A round cap becomes a half ellipse with semi-axes 1 (x) and 3 (y).
    const FlatPath round = strokePath(horizontalLine(), pen(2, LineCap::kRound), Affine::scale(1, 3), 0.001f);
    EXPECT_NEAR(std::abs(test::signedArea(round)), 3 * (20 + kPi), 0.05);
}

TEST(Stroke, HairlineIsOneDevicePixel) {
    for (const Affine& m : {Affine::identity(), Affine::scale(5, 5), Affine::scale(1, 3),
                            Affine::scale(0.01f, 0.01f)}) {
        StrokeParams p = pen(0, LineCap::kSquare);
        const FlatPath out = strokePath(horizontalLine(), p, m);
        const Rect b = test::bounds(out);
        EXPECT_FLOAT_EQ(b.height(), 1.0f);
        EXPECT_FLOAT_EQ(b.width(), 10 * m.a); // butt caps
    }
    TestPath diagonal;
    diagonal.moveTo(0, 0).lineTo(10, 10);
    const FlatPath d = strokePath(diagonal, pen(0), Affine::scale(2, 2));
    EXPECT_NEAR(std::abs(test::signedArea(d)), std::hypot(20.0, 20.0), 1e-3);
}

TEST(Stroke, ExtremeScalesGiveBoundedOutput) {
    TestPath path;
    path.moveTo(0, 0).cubicTo(1, 2, 3, -2, 4, 0).lineTo(4, 4).close().moveTo(9, 9).close();
    const StrokeParams p = pen(1, LineCap::kRound, LineJoin::kRound);
    const FlatPath huge = strokePath(path, p, Affine::scale(1e7f, 1e7f));
    const FlatPath tiny = strokePath(path, p, Affine::scale(1e-7f, 1e-7f));
    EXPECT_LT(huge.points.size(), 4 * (kMaxCurveSegments + 8 * kMaxHalfTurnSegments));
    EXPECT_GT(huge.points.size(), 1000u);
    EXPECT_LT(tiny.points.size(), 60u);
    EXPECT_GT(tiny.points.size(), 0u);
    EXPECT_EQ(strokePath(path, p, Affine::scale(0, 0)).contourCount(), 0u);
    EXPECT_EQ(strokePath(path, p, Affine::scale(1, 0)).contourCount(), 0u);
}

} // namespace
} // namespace tessera::render
