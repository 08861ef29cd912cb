#include "tessera/render/dash.h"
#include "tessera/render/stroke.h"

#include "outline_measure.h"

#include <gtest/gtest.h>

#include <vector>

namespace tessera::render {
namespace {

using dl::Point;

FlatPath polyline(std::initializer_list<Point> points, bool closed) {
    FlatPath p;
    p.points.assign(points.begin(), points.end());
    p.contourEnds.push_back(static_cast<uint32_t>(p.points.size()));
    p.contourClosed.push_back(closed ? 1 : 0);
    return p;
}

FlatPath lineOfLength10() { return polyline({{0, 0}, {10, 0}}, false); }

/// [start x, end x] of each dash of a horizontal result.
std::vector<std::pair<float, float>> spans(const FlatPath& d) {
    std::vector<std::pair<float, float>> out;
    for (size_t c = 0; c < d.contourCount(); ++c) {
        const auto pts = d.contour(c);
        out.push_back({pts.front().x, pts.back().x});
    }
    return out;
}

void expectSpans(const FlatPath& d, std::vector<std::pair<float, float>> expected) {
    const auto got = spans(d);
    ASSERT_EQ(got.size(), expected.size());
    for (size_t i = 0; i < got.size(); ++i) {
        EXPECT_NEAR(got[i].first, expected[i].first, 1e-5) << i;
        EXPECT_NEAR(got[i].second, expected[i].second, 1e-5) << i;
    }
    for (const uint8_t closed : d.contourClosed) EXPECT_EQ(closed, 0);
}

TEST(Dash, AlternatesOnAndOff) {
    const float dashes[] = {2, 1};
    FlatPath out;
    ASSERT_TRUE(dashPath(lineOfLength10(), dashes, 0, out));
    expectSpans(out, {{0, 2}, {3, 5}, {6, 8}, {9, 10}});
    float on = 0;
    for (const auto& [a, b] : spans(out)) on += b - a;
    EXPECT_FLOAT_EQ(on, 7);
}

TEST(Dash, PhaseShiftsThePattern) {
    const float dashes[] = {2, 1};
    FlatPath out;
    ASSERT_TRUE(dashPath(lineOfLength10(), dashes, 1, out));
    expectSpans(out, {{0, 1}, {2, 4}, {5, 7}, {8, 10}});
    FlatPath wrapped, negative;
    ASSERT_TRUE(dashPath(lineOfLength10(), dashes, 7, wrapped)); // 7 = 2 periods + 1
    expectSpans(wrapped, {{0, 1}, {2, 4}, {5, 7}, {8, 10}});
    ASSERT_TRUE(dashPath(lineOfLength10(), dashes, -1, negative)); // = phase 2: starts off
    expectSpans(negative, {{1, 3}, {4, 6}, {7, 9}});
}

TEST(Dash, OddArrayRepeats) {
    const float one[] = {3};
    FlatPath out;
    ASSERT_TRUE(dashPath(lineOfLength10(), one, 0, out));
    expectSpans(out, {{0, 3}, {6, 9}});
    const float three[] = {1, 2, 3}; // on 1, off 2, on 3, off 1, on 2, off 3, ...
    FlatPath out3;
    ASSERT_TRUE(dashPath(lineOfLength10(), three, 0, out3));
    expectSpans(out3, {{0, 1}, {3, 6}, {7, 9}});
}

TEST(Dash, DashesFollowCornersAndKeepVertices) {
    FlatPath path = polyline({{0, 0}, {4, 0}, {4, 4}}, false);
    const float dashes[] = {5, 1};
    FlatPath out;
    ASSERT_TRUE(dashPath(path, dashes, 0, out));
    ASSERT_EQ(out.contourCount(), 2u);
    const auto first = out.contour(0);
    ASSERT_EQ(first.size(), 3u); // (0,0) (4,0) (4,1)
    EXPECT_EQ(first[1], Point(4, 0));
    EXPECT_NEAR(first[2].y, 1, 1e-6);
    EXPECT_NEAR(out.contour(1)[0].y, 2, 1e-6);
}

TEST(Dash, RestartsAtEachSubpath) {
    FlatPath path = lineOfLength10();
    path.points.push_back({0, 5});
    path.points.push_back({10, 5});
    path.contourEnds.push_back(4);
    path.contourClosed.push_back(0);
    const float dashes[] = {4, 4};
    FlatPath out;
    ASSERT_TRUE(dashPath(path, dashes, 0, out));
    ASSERT_EQ(out.contourCount(), 4u);
    EXPECT_EQ(out.contour(2)[0], Point(0, 5));
}

TEST(Dash, DashContinuesAcrossTheClosingPoint) {
    // Perimeter 40; phase 2 puts a dash on [38, 40] and [0, 4]: one dash through the corner.
    const FlatPath square = polyline({{0, 0}, {10, 0}, {10, 10}, {0, 10}}, true);
    const float dashes[] = {6, 4};
    FlatPath out;
    ASSERT_TRUE(dashPath(square, dashes, 2, out));
    ASSERT_EQ(out.contourCount(), 4u);
    bool found = false;
    for (size_t c = 0; c < out.contourCount(); ++c) {
        const auto pts = out.contour(c);
        EXPECT_EQ(out.contourClosed[c], 0);
        EXPECT_NE(pts.front(), Point(0, 0)); // no dash starts at the closing point
        if (pts.size() == 3 && pts[1] == Point(0, 0)) {
            found = true;
            EXPECT_NEAR(pts[0].x, 0, 1e-6);
            EXPECT_NEAR(pts[0].y, 2, 1e-5);
            EXPECT_NEAR(pts[2].x, 4, 1e-5);
            EXPECT_NEAR(pts[2].y, 0, 1e-6);
        }
    }
    EXPECT_TRUE(found);
}

TEST(Dash, OneDashCoveringAClosedContourStaysClosed) {
    const FlatPath square = polyline({{0, 0}, {10, 0}, {10, 10}, {0, 10}}, true);
    const float dashes[] = {50, 1};
    FlatPath out;
    ASSERT_TRUE(dashPath(square, dashes, 0, out));
    ASSERT_EQ(out.contourCount(), 1u);
    EXPECT_EQ(out.contourClosed[0], 1);
    EXPECT_EQ(out.points, square.points);
}

TEST(Dash, ZeroLengthDashesAreKeptAsDots) {
    const float dashes[] = {0, 2};
    FlatPath out;
    ASSERT_TRUE(dashPath(lineOfLength10(), dashes, 0, out));
    ASSERT_EQ(out.contourCount(), 5u); // at 0, 2, 4, 6, 8 (10 is where an off ends: not drawn)
    for (size_t c = 0; c < out.contourCount(); ++c) {
        const auto pts = out.contour(c);
        ASSERT_EQ(pts.size(), 2u);
        EXPECT_EQ(pts[0], pts[1]);
        EXPECT_NEAR(pts[0].x, 2.0f * static_cast<float>(c), 1e-5);
    }
}

TEST(Dash, UnusablePatternsMeanSolid) {
    FlatPath out;
    const float zeros[] = {0, 0}, negative[] = {2, -1}, nan[] = {1, NAN};
    EXPECT_FALSE(dashPath(lineOfLength10(), {}, 0, out));
    EXPECT_FALSE(dashPath(lineOfLength10(), zeros, 0, out));
    EXPECT_FALSE(dashPath(lineOfLength10(), negative, 0, out));
    EXPECT_FALSE(dashPath(lineOfLength10(), nan, 0, out));
    EXPECT_TRUE(out.points.empty());
    const float tiny[] = {1e-6f, 1e-6f};
    const FlatPath longLine = polyline({{0, 0}, {1e4f, 0}}, false);
    EXPECT_FALSE(dashPath(longLine, tiny, 0, out)); // > kMaxDashes
    EXPECT_TRUE(out.points.empty());
}

TEST(Dash, ZeroLengthContourIsKeptWhenOn) {
    const FlatPath dot = polyline({{3, 3}}, true);
    const float dashes[] = {1, 1};
    FlatPath on, off;
    ASSERT_TRUE(dashPath(dot, dashes, 0, on));
    ASSERT_TRUE(dashPath(dot, dashes, 1.5f, off));
    ASSERT_EQ(on.contourCount(), 1u);
    EXPECT_EQ(on.contourClosed[0], 1);
    EXPECT_EQ(off.contourCount(), 0u);
}

// ---- Through the stroker ---------------------------------------------------------------------

TEST(DashedStroke, CornerInsideADashGetsItsJoin) {
    test::TestPath path;
    path.moveTo(0, 0).lineTo(10, 0).lineTo(10, 10).lineTo(0, 10).close();
    const float dashes[] = {6, 4};
    StrokeParams p;
    p.width = 2;
    p.dashes = dashes;
    p.dashPhase = 2;
    Stroker stroker;
    FlatPath out;
    stroker.stroke(path.verbs, path.points, dl::Affine::identity(), p, 0.1f, out);
    // The dash through (0, 0) is mitered there; separate butt-capped dashes would leave it empty.
    EXPECT_NE(test::windingNumber(out, {-0.9f, -0.9f}), 0);
    // Dashes [38, 4], [8, 14], [18, 24], [28, 34] of the perimeter: the gap [4, 8] is empty.
    EXPECT_EQ(test::windingNumber(out, {6, 0}), 0);
    EXPECT_NE(test::windingNumber(out, {2, 0.5f}), 0);
    // Each dash bends round one corner: an L of area 6 × 2 (miter square in, inner square out).
    const double area = test::nonzeroArea(out, {-2, -2, 12, 12}, 0.02);
    EXPECT_NEAR(area, 4 * 12.0, 0.05);
}

TEST(DashedStroke, RoundDotsAlongALine) {
    test::TestPath path;
    path.moveTo(0, 0).lineTo(10, 0);
    const float dashes[] = {0, 4};
    StrokeParams p;
    p.width = 2;
    p.cap = dl::LineCap::kRound;
    p.dashes = dashes;
    Stroker stroker;
    FlatPath out;
    stroker.stroke(path.verbs, path.points, dl::Affine::identity(), p, 0.001f, out);
    ASSERT_EQ(out.contourCount(), 3u); // at 0, 4, 8
    EXPECT_NEAR(std::abs(test::signedArea(out)), 3 * 3.14159265, 0.02);
}

TEST(DashedStroke, SquareDotsFollowThePathDirection) {
    test::TestPath path;
    path.moveTo(0, 0).lineTo(10, 10);
    const float dashes[] = {0, 100};
    StrokeParams p;
    p.width = 2;
    p.cap = dl::LineCap::kSquare;
    p.dashes = dashes;
    Stroker stroker;
    FlatPath out;
    stroker.stroke(path.verbs, path.points, dl::Affine::identity(), p, 0.1f, out);
    ASSERT_EQ(out.contourCount(), 1u);
    const dl::Rect b = test::bounds(out);
    EXPECT_NEAR(b.x1, std::sqrt(2.0f), 1e-5); // a square turned 45°
    EXPECT_NEAR(std::abs(test::signedArea(out)), 4, 1e-4);
}

TEST(DashedStroke, DashLengthsAreInUserSpace) {
    test::TestPath path;
    path.moveTo(0, 0).lineTo(10, 0);
    const float dashes[] = {2, 3};
    StrokeParams p;
    p.width = 1;
    p.dashes = dashes;
    Stroker stroker;
    FlatPath out;
    stroker.stroke(path.verbs, path.points, dl::Affine::scale(4, 1), p, 0.1f, out);
    ASSERT_EQ(out.contourCount(), 2u);
    EXPECT_NEAR(test::bounds(out).x1, 4 * 7.0f, 1e-4); // dashes [0,2], [5,7] scaled by 4
    FlatPath hair;
    p.width = 0;
    stroker.stroke(path.verbs, path.points, dl::Affine::scale(4, 1), p, 0.1f, hair);
    ASSERT_EQ(hair.contourCount(), 2u);
    EXPECT_NEAR(test::bounds(hair).x1, 28.0f, 1e-4);
    EXPECT_NEAR(test::bounds(hair).height(), 1.0f, 1e-6);
}

} // namespace
} // namespace tessera::render
