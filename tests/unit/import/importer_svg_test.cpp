// SVG through Tessera's SVG front end (client/import/src/svg): shapes, stroke state,
// transforms, nested groups, and the acceptance scenes.
#include "test_pdf.h"

#include <gtest/gtest.h>

namespace tessera::import {
namespace {

using dl::CommandTag;
using test::commandsWithTag;
using test::importOrFail;
using test::paintColor;

const char* kShapesSvg = R"svg(<svg xmlns="http://www.w3.org/2000/svg" width="200" height="100">
  <rect x="10" y="20" width="30" height="40" fill="#ff0000"/>
  <line x1="0" y1="50" x2="100" y2="50" stroke="#0000ff" stroke-width="4"
        stroke-dasharray="6 3" stroke-dashoffset="2" stroke-linecap="square"
        stroke-linejoin="round" stroke-miterlimit="7"/>
  <g transform="translate(10,20)">
    <g transform="scale(2)">
      <rect width="5" height="5" fill="#00ff00" fill-opacity="0.5"/>
    </g>
  </g>
</svg>)svg";

TEST(ImporterSvg, PageIsTheSvgViewport) {
    const ImportResult r = importOrFail(kShapesSvg, "svg");
    EXPECT_EQ(r.pageCount, 1u);
    EXPECT_EQ(r.list.page(), (dl::Rect{0, 0, 200, 100}));
}

TEST(ImporterSvg, RectFillHasItsColorAndGeometry) {
    const ImportResult r = importOrFail(kShapesSvg, "svg");
    const auto fills = commandsWithTag(r.list, CommandTag::kFillPath);
    ASSERT_EQ(fills.size(), 2u);
    const dl::Command& rect = fills[0];
    const dl::Paint& paint = r.list.paint(rect.paint);
    EXPECT_EQ(paint.kind, dl::PaintKind::kSolid);
    EXPECT_EQ(paint.space, dl::kDeviceRGB);
    EXPECT_EQ(paintColor(r.list, rect.paint), (std::vector<float>{1, 0, 0}));
    EXPECT_FLOAT_EQ(paint.alpha, 1.0f);
    EXPECT_EQ(rect.fillRule, dl::FillRule::kNonZero);
    // The rectangle's corners, whatever verbs MuPDF used, land on (10,20)-(40,60).
    const dl::Affine& m = r.list.transform(rect.transform);
    dl::Rect bounds = dl::Rect::empty();
    for (dl::Point p : r.list.points(r.list.path(rect.path)))
        bounds.include(m.apply(p));
    EXPECT_EQ(bounds, (dl::Rect{10, 20, 40, 60}));
    const auto verbs = r.list.verbs(r.list.path(rect.path));
    ASSERT_FALSE(verbs.empty());
    EXPECT_EQ(verbs.front(), dl::Verb::kMoveTo);
    EXPECT_EQ(verbs.back(), dl::Verb::kClose);
}

TEST(ImporterSvg, StrokeKeepsWidthJoinCapAndMiter) {
    const ImportResult r = importOrFail(kShapesSvg, "svg");
    const auto strokes = commandsWithTag(r.list, CommandTag::kStrokePath);
    ASSERT_EQ(strokes.size(), 1u);
    const dl::StrokeStyle& s = r.list.stroke(strokes[0].stroke);
    EXPECT_FLOAT_EQ(s.width, 4.0f);
    EXPECT_EQ(s.join, dl::LineJoin::kRound);
    EXPECT_EQ(s.cap, dl::LineCap::kSquare);
    EXPECT_FLOAT_EQ(s.miterLimit, 7.0f);
    const auto dashes = r.list.dashes(s);
    EXPECT_EQ(std::vector<float>(dashes.begin(), dashes.end()), (std::vector<float>{6, 3}));
    EXPECT_FLOAT_EQ(s.dashPhase, 2.0f);
    EXPECT_EQ(paintColor(r.list, strokes[0].paint), (std::vector<float>{0, 0, 1}));
    const auto points = r.list.points(r.list.path(strokes[0].path));
    ASSERT_EQ(points.size(), 2u);
    const dl::Affine& m = r.list.transform(strokes[0].transform);
    EXPECT_EQ(m.apply(points[0]), (dl::Point{0, 50}));
    EXPECT_EQ(m.apply(points[1]), (dl::Point{100, 50}));
}

TEST(ImporterSvg, NestedGroupTransformsCompose) {
    const ImportResult r = importOrFail(kShapesSvg, "svg");
    const auto fills = commandsWithTag(r.list, CommandTag::kFillPath);
    ASSERT_EQ(fills.size(), 2u);
    const dl::Command& inner = fills[1];
    // translate(10,20) then scale(2): x' = 2x + 10, y' = 2y + 20.
    const dl::Affine& m = r.list.transform(inner.transform);
    EXPECT_EQ(m.apply({0, 0}), (dl::Point{10, 20}));
    EXPECT_EQ(m.apply({5, 5}), (dl::Point{20, 30}));
    EXPECT_EQ(paintColor(r.list, inner.paint), (std::vector<float>{0, 1, 0}));
    EXPECT_FLOAT_EQ(r.list.paint(inner.paint).alpha, 0.5f);
}

TEST(ImporterSvg, EvenOddFillRuleAndCurves) {
    const ImportResult r = importOrFail(
        R"svg(<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100">
             <path d="M10 10 Q 50 0 90 10 C 90 50 50 90 10 90 Z" fill-rule="evenodd"/>
           </svg>)svg",
        "image.svg");
    const auto fills = commandsWithTag(r.list, CommandTag::kFillPath);
    ASSERT_EQ(fills.size(), 1u);
    EXPECT_EQ(fills[0].fillRule, dl::FillRule::kEvenOdd);
    const auto verbs = r.list.verbs(r.list.path(fills[0].path));
    EXPECT_NE(std::find(verbs.begin(), verbs.end(), dl::Verb::kCubicTo), verbs.end());
    // Default fill is black.
    EXPECT_EQ(paintColor(r.list, fills[0].paint), (std::vector<float>{0, 0, 0}));
}

TEST(ImporterSvg, SameStrokeStyleIsReused) {
    const ImportResult r = importOrFail(
        R"svg(<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100">
             <line x1="0" y1="0" x2="10" y2="10" stroke="red" stroke-width="3"/>
             <line x1="0" y1="5" x2="10" y2="15" stroke="red" stroke-width="3"/>
           </svg>)svg",
        "svg");
    const auto strokes = commandsWithTag(r.list, CommandTag::kStrokePath);
    ASSERT_EQ(strokes.size(), 2u);
    EXPECT_EQ(strokes[0].stroke, strokes[1].stroke);
    EXPECT_EQ(strokes[0].paint, strokes[1].paint);
    EXPECT_EQ(r.list.data().strokes.size(), 1u);
}

TEST(ImporterSvg, ZeroStrokeWidthDrawsNothing) {
    // SVG: stroke-width 0 disables the stroke. PDF: 0 is a one-pixel hairline.
    const ImportResult r = importOrFail(
        R"svg(<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100">
             <rect x="10" y="10" width="50" height="50" fill="none" stroke="red" stroke-width="0"/>
             <line x1="0" y1="5" x2="10" y2="15" stroke="red" stroke-width="1"/>
           </svg>)svg",
        "svg");
    EXPECT_EQ(commandsWithTag(r.list, CommandTag::kStrokePath).size(), 1u);
}

std::string scene(const char* name) { return std::string(TESSERA_SCENES_DIR) + "/" + name; }

TEST(ImporterScenes, TigerImportsWithFillsAndStrokes) {
    const std::string path = scene("tiger.svg");
    if (!test::fileExists(path)) GTEST_SKIP() << "no " << path;
    auto r = importDocument(path);
    ASSERT_TRUE(r) << r.status().toString();
    EXPECT_GT(r->list.mainCommands().size(), 200u);
    EXPECT_GT(commandsWithTag(r->list, CommandTag::kFillPath).size(), 100u);
    EXPECT_GT(commandsWithTag(r->list, CommandTag::kStrokePath).size(), 20u);
    EXPECT_TRUE(r->warnings.empty());
}

TEST(ImporterScenes, AcceptanceScenesImport) {
    for (const char* name : {"boston.svg", "mcseem2.svg", "ghostscript_tiger.svg"}) {
        const std::string path = scene(name);
        if (!test::fileExists(path)) continue;
        auto r = importDocument(path);
        ASSERT_TRUE(r) << name << ": " << r.status().toString();
        EXPECT_GT(r->list.mainCommands().size(), 100u) << name;
    }
}

} // namespace
} // namespace tessera::import
