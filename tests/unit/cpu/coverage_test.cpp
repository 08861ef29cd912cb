// Coverage exactness: analytic area coverage must reproduce the area of shapes with known area.
#include "render_helpers.h"

#include <cmath>

namespace tessera::testing {
namespace {

using dl::FillRule;
using dl::PathBuilder;

TEST(Coverage, AxisAlignedRectAtFractionalCoordinatesHasExactArea) {
    PathBuilder p;
    p.rect(10.25f, 20.5f, 30.3f, 15.7f);
    const auto image = renderCpu(fillList(p, FillRule::kNonZero), 64, 64);
    // Per-pixel rounding to 1/255 bounds the error by half a level per edge pixel.
    EXPECT_NEAR(coveredArea(image), 30.3 * 15.7, 0.2);
    // An interior pixel is fully covered; one outside is untouched; a half-covered edge pixel
    // at x = 10.25 has 3/4 coverage.
    EXPECT_EQ(image.pixel(20, 30)[3], 255);
    EXPECT_EQ(image.pixel(5, 5)[3], 0);
    EXPECT_NEAR(image.pixel(10, 30)[3], 0.75 * 255, 1.0);
}

TEST(Coverage, AliasedPaintCoversWholePixelsByTheirCentres) {
    // dl::Paint::antialias off (SVG shape-rendering crispEdges): a pixel is in iff its centre
    // is, the antialiased paint beside it keeps its fractional edge.
    dl::DisplayListBuilder b({0, 0, 64, 64});
    PathBuilder left, right;
    left.rect(10.25f, 10.25f, 10.5f, 10.5f);
    right.rect(40.25f, 10.25f, 10.5f, 10.5f);
    const float red[] = {1, 0, 0};
    dl::Paint aliased;
    aliased.antialias = false;
    const uint32_t aliasedPaint = b.addPaint(aliased, red);
    b.fillPath(b.addPath(left), 0, FillRule::kNonZero, aliasedPaint);
    b.fillPath(b.addPath(right), 0, FillRule::kNonZero, b.addSolidPaint(dl::kDeviceRGB, red));
    auto list = b.build();
    ASSERT_TRUE(list) << list.status().toString();
    const auto image = renderCpu(*list, 64, 64);
    // x = 10.25 .. 20.75: centres 10.5 .. 20.5 are inside, so columns 10..20 (11 pixels).
    for (int x = 8; x < 24; ++x) {
        const uint8_t alpha = image.pixel(x, 15)[3];
        EXPECT_EQ(alpha, x >= 10 && x <= 20 ? 255 : 0) << x;
    }
    EXPECT_NEAR(image.pixel(40, 15)[3], 0.75 * 255, 1.0);
}

TEST(Coverage, PathsNearTheFloatRangeDoNotBreakTheRaster) {
    // Edges reaching 1e37 device pixels still cover the page exactly (the raster clips them in
    // double); an ellipse that the device transform pushes past the float range (3e38 × 30)
    // draws nothing there, and neither it nor an edge whose height is far below a float's step
    // at its width breaks the raster.
    const float red[] = {1, 0, 0};
    const auto render = [&](float radius, bool sliver) {
        dl::DisplayListBuilder b({0, 0, 10, 10});
        PathBuilder p;
        p.ellipse(0, 0, radius, radius);
        b.fillPath(b.addPath(p), 0, FillRule::kNonZero, b.addSolidPaint(dl::kDeviceRGB, red));
        if (sliver) {
            PathBuilder s;
            s.moveTo(0, 5).lineTo(1e30f, 5.0000001f).lineTo(0, 5.0000002f).close();
            b.fillPath(b.addPath(s), 0, FillRule::kNonZero, b.addSolidPaint(dl::kDeviceRGB, red));
        }
        auto list = b.build();
        EXPECT_TRUE(list) << list.status().toString();
        return renderCpu(*list, 300, 300, 1, 256, dl::Affine::scale(30, 30));
    };
    const auto within = render(3e35f, true);
    EXPECT_EQ(within.pixel(150, 150)[3], 255);
    EXPECT_EQ(within.pixel(299, 299)[3], 255);
    const auto past = render(3e38f, true);
    EXPECT_EQ(past.width(), 300u);
}

TEST(Coverage, RotatedSquareHasExactArea) {
    PathBuilder p;
    p.moveTo(50, 10).lineTo(90, 50).lineTo(50, 90).lineTo(10, 50).close();
    const auto image = renderCpu(fillList(p, FillRule::kNonZero), 100, 100);
    EXPECT_NEAR(coveredArea(image), 2 * 40.0 * 40.0, 0.5);
    // The vertex pixel at a 45° diagonal through a pixel's corners is exactly half covered.
    EXPECT_NEAR(image.pixel(30, 29)[3], 127.5, 1.0);
}

TEST(Coverage, CircleAreaMatchesPiRSquared) {
    PathBuilder p;
    p.ellipse(50.3f, 49.6f, 37.0f, 37.0f);
    const auto image = renderCpu(fillList(p, FillRule::kNonZero), 100, 100);
    // The four-cubic circle is within 0.03% of the true radius; flattening adds < 0.1 px.
    EXPECT_NEAR(coveredArea(image), M_PI * 37.0 * 37.0, M_PI * 37 * 37 * 0.004);
}

TEST(Coverage, EvenOddLeavesTheHoleOfNestedSquares) {
    PathBuilder p;
    p.rect(10, 10, 80, 80).rect(30, 30, 40, 40);
    const auto evenOdd = renderCpu(fillList(p, FillRule::kEvenOdd), 100, 100);
    EXPECT_NEAR(coveredArea(evenOdd), 80.0 * 80 - 40 * 40, 0.01);
    EXPECT_EQ(evenOdd.pixel(50, 50)[3], 0);
    // Same orientation: nonzero fills the hole.
    const auto nonZero = renderCpu(fillList(p, FillRule::kNonZero), 100, 100);
    EXPECT_NEAR(coveredArea(nonZero), 80.0 * 80, 0.01);
    EXPECT_EQ(nonZero.pixel(50, 50)[3], 255);
}

TEST(Coverage, OppositeWindingHoleIsEmptyUnderNonZero) {
    PathBuilder p;
    p.rect(10, 10, 80, 80);
    p.moveTo(30, 30).lineTo(30, 70).lineTo(70, 70).lineTo(70, 30).close();
    const auto image = renderCpu(fillList(p, FillRule::kNonZero), 100, 100);
    EXPECT_NEAR(coveredArea(image), 80.0 * 80 - 40 * 40, 0.01);
}

TEST(Coverage, GeometryOutsideTheTargetIsClippedExactly) {
    PathBuilder p;
    p.rect(-50.5f, -20.0f, 100.0f, 60.25f); // covers x in [0, 49.5), y in [0, 40.25)
    const auto image = renderCpu(fillList(p, FillRule::kNonZero), 64, 64);
    // Rounding: at most half a level on each of the 90 edge pixels.
    EXPECT_NEAR(coveredArea(image), 49.5 * 40.25, 90 * 0.5 / 255);
    EXPECT_EQ(image.pixel(0, 0)[3], 255);
}

TEST(Coverage, SolidColorIsPremultipliedAndOpaqueInside) {
    PathBuilder p;
    p.rect(0, 0, 10, 10);
    const auto image = renderCpu(fillList(p, FillRule::kNonZero, 1.0f, 0.5f, 0.0f), 16, 16);
    const uint8_t* px = image.pixel(5, 5);
    EXPECT_EQ(px[0], 255);
    EXPECT_EQ(px[1], 128);
    EXPECT_EQ(px[2], 0);
    EXPECT_EQ(px[3], 255);
}

TEST(Coverage, NestedClipsIntersect) {
    dl::DisplayListBuilder builder({0, 0, 100, 100});
    PathBuilder a, b, fill;
    a.rect(10, 10, 50, 50);
    b.rect(30, 30, 50, 50);
    fill.rect(0, 0, 100, 100);
    const float black[3] = {0, 0, 0};
    builder.pushClipPath(builder.addPath(a), 0, FillRule::kNonZero);
    builder.pushClipPath(builder.addPath(b), 0, FillRule::kNonZero);
    builder.fillPath(builder.addPath(fill), 0, FillRule::kNonZero,
                     builder.addSolidPaint(dl::kDeviceRGB, black));
    builder.popClip();
    builder.popClip();
    auto list = builder.build();
    ASSERT_TRUE(list.isOk()) << list.status().toString();
    const auto image = renderCpu(*list, 100, 100, 2, 32);
    EXPECT_NEAR(coveredArea(image), 30.0 * 30.0, 0.01);
}

TEST(Coverage, HalfAlphaFillComposesAsSourceOver) {
    dl::DisplayListBuilder builder({0, 0, 10, 10});
    PathBuilder p;
    p.rect(0, 0, 10, 10);
    const uint32_t path = builder.addPath(p);
    const float white[3] = {1, 1, 1}, red[3] = {1, 0, 0};
    builder.fillPath(path, 0, FillRule::kNonZero, builder.addSolidPaint(dl::kDeviceRGB, white));
    builder.fillPath(path, 0, FillRule::kNonZero, builder.addSolidPaint(dl::kDeviceRGB, red, 0.5f));
    auto list = builder.build();
    ASSERT_TRUE(list.isOk());
    const auto image = renderCpu(*list, 10, 10);
    const uint8_t* px = image.pixel(3, 3);
    EXPECT_EQ(px[0], 255);
    EXPECT_NEAR(px[1], 127, 1);
    EXPECT_NEAR(px[2], 127, 1);
    EXPECT_EQ(px[3], 255);
}

TEST(Groups, OpacityAppliesToTheGroupAsAWhole) {
    // Two overlapping opaque squares in a group of opacity 0.5: the overlap is no darker than
    // the rest (PDF §11.4.8), unlike two half-transparent squares painted directly.
    dl::DisplayListBuilder builder({0, 0, 40, 20});
    PathBuilder a, b;
    a.rect(0, 0, 25, 20);
    b.rect(15, 0, 25, 20);
    const float black[3] = {0, 0, 0};
    dl::Group group;
    group.opacity = 0.5f;
    builder.beginGroup(builder.addGroup(group));
    const uint32_t paint = builder.addSolidPaint(dl::kDeviceRGB, black);
    builder.fillPath(builder.addPath(a), 0, FillRule::kNonZero, paint);
    builder.fillPath(builder.addPath(b), 0, FillRule::kNonZero, paint);
    builder.endGroup();
    auto list = builder.build();
    ASSERT_TRUE(list.isOk()) << list.status().toString();
    const auto image = renderCpu(*list, 40, 20, 2, 16);
    EXPECT_NEAR(image.pixel(5, 10)[3], 128, 1);
    EXPECT_NEAR(image.pixel(20, 10)[3], 128, 1);
    EXPECT_NEAR(image.pixel(35, 10)[3], 128, 1);
}

TEST(Groups, TrivialGroupIsDrawnInPlace) {
    dl::DisplayListBuilder builder({0, 0, 10, 10});
    PathBuilder a;
    a.rect(2, 2, 6, 6);
    const float black[3] = {0, 0, 0};
    builder.beginGroup(builder.addGroup(dl::Group{}));
    builder.fillPath(builder.addPath(a), 0, FillRule::kNonZero,
                     builder.addSolidPaint(dl::kDeviceRGB, black, 0.5f));
    builder.endGroup();
    auto list = builder.build();
    ASSERT_TRUE(list.isOk());
    const auto image = renderCpu(*list, 10, 10);
    EXPECT_NEAR(image.pixel(5, 5)[3], 128, 1);
    EXPECT_NEAR(coveredArea(image), 36 * 0.5, 0.2);
}

} // namespace
} // namespace tessera::testing
