// Hand-written PDFs: paths, colors in their spaces, stroke state, clips, transforms, text.
#include "test_pdf.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace tessera::import {
namespace {

using dl::CommandTag;
using test::commandsWithTag;
using test::importOrFail;
using test::makePdf;
using test::paintColor;

constexpr int kHeight = 200; // test pages are 200 × 200; MuPDF's page space is y down

const char* kSpot = "[/Separation /Spot1 /DeviceCMYK << /FunctionType 2 /Domain [0 1] "
                    "/C0 [0 0 0 0] /C1 [0 1 0.5 0] /N 1 >>]";

std::string basicContent() {
    return "q 0 0 1 rg 10 10 100 50 re f Q\n"                   // RGB fill
           "q 2 w 1 J 1 j 3 M [4 2] 1 d 0 G 10 100 m 190 100 l S Q\n" // stroke state
           "q 50 50 100 100 re W n 0.5 g 0 0 200 200 re f Q\n"     // clip + gray fill
           "q 2 0 0 2 10 10 cm /CS0 cs 0.75 scn 0 0 20 20 re f Q\n" // cm + separation
           "0 0 0 1 k 5 5 10 10 re f\n";                           // CMYK fill
}

ImportResult importBasic() {
    return importOrFail(makePdf(basicContent(), "/ColorSpace << /CS0 " + std::string(kSpot) + " >>"),
                        "pdf");
}

TEST(ImporterPdf, PageIsTheMediaBoxInMupdfSpace) {
    const ImportResult r = importBasic();
    EXPECT_EQ(r.pageCount, 1u);
    EXPECT_EQ(r.list.page(), (dl::Rect{0, 0, 200, 200}));
}

TEST(ImporterPdf, ColorsStayInTheirSpaces) {
    const ImportResult r = importBasic();
    const auto fills = commandsWithTag(r.list, CommandTag::kFillPath);
    ASSERT_EQ(fills.size(), 4u);
    EXPECT_EQ(r.list.paint(fills[0].paint).space, dl::kDeviceRGB);
    EXPECT_EQ(paintColor(r.list, fills[0].paint), (std::vector<float>{0, 0, 1}));
    EXPECT_EQ(r.list.paint(fills[1].paint).space, dl::kDeviceGray);
    EXPECT_EQ(paintColor(r.list, fills[1].paint), (std::vector<float>{0.5f}));
    EXPECT_EQ(r.list.paint(fills[3].paint).space, dl::kDeviceCMYK);
    EXPECT_EQ(paintColor(r.list, fills[3].paint), (std::vector<float>{0, 0, 0, 1}));
}

TEST(ImporterPdf, SeparationKeepsNameAlternateAndTint) {
    const ImportResult r = importBasic();
    const auto fills = commandsWithTag(r.list, CommandTag::kFillPath);
    ASSERT_EQ(fills.size(), 4u);
    const dl::Paint& paint = r.list.paint(fills[2].paint);
    const dl::ColorSpace& cs = r.list.colorSpace(paint.space);
    EXPECT_EQ(cs.kind, dl::ColorSpaceKind::kSeparation);
    EXPECT_EQ(cs.colorants, (std::vector<std::string>{"Spot1"}));
    EXPECT_EQ(cs.alternate, dl::kDeviceCMYK);
    EXPECT_EQ(paintColor(r.list, fills[2].paint), (std::vector<float>{0.75f}));
    ASSERT_NE(cs.tintTransform, dl::kNone);
    const dl::SampledFunction& tint = r.list.data().functions[cs.tintTransform];
    EXPECT_EQ(tint.inputs, 1u);
    EXPECT_EQ(tint.outputs, 4u);
    ASSERT_EQ(tint.size, (std::vector<uint32_t>{256}));
    // Last sample is C1 = (0, 1, 0.5, 0); the first is C0 = 0.
    const std::vector<float> last(tint.samples.end() - 4, tint.samples.end());
    EXPECT_NEAR(last[1], 1.0f, 1e-4);
    EXPECT_NEAR(last[2], 0.5f, 1e-4);
    EXPECT_NEAR(tint.samples[1], 0.0f, 1e-4);
}

TEST(ImporterPdf, StrokeStateComesThrough) {
    const ImportResult r = importBasic();
    const auto strokes = commandsWithTag(r.list, CommandTag::kStrokePath);
    ASSERT_EQ(strokes.size(), 1u);
    const dl::StrokeStyle& s = r.list.stroke(strokes[0].stroke);
    EXPECT_FLOAT_EQ(s.width, 2.0f);
    EXPECT_EQ(s.cap, dl::LineCap::kRound);
    EXPECT_EQ(s.join, dl::LineJoin::kRound);
    EXPECT_FLOAT_EQ(s.miterLimit, 3.0f);
    const auto dashes = r.list.dashes(s);
    EXPECT_EQ(std::vector<float>(dashes.begin(), dashes.end()), (std::vector<float>{4, 2}));
    EXPECT_FLOAT_EQ(s.dashPhase, 1.0f);
    EXPECT_EQ(r.list.paint(strokes[0].paint).space, dl::kDeviceGray);
}

TEST(ImporterPdf, TransformsAreMupdfCtms) {
    const ImportResult r = importBasic();
    const auto fills = commandsWithTag(r.list, CommandTag::kFillPath);
    ASSERT_EQ(fills.size(), 4u);
    // Page flip [1 0 0 -1 0 H] after `2 0 0 2 10 10 cm`.
    const dl::Affine& m = r.list.transform(fills[2].transform);
    EXPECT_EQ(m, (dl::Affine{2, 0, 0, -2, 10, kHeight - 10}));
    // Path points stay in user space.
    const auto points = r.list.points(r.list.path(fills[2].path));
    EXPECT_NE(std::find(points.begin(), points.end(), dl::Point{20, 20}), points.end());
}

TEST(ImporterPdf, ClipsPushAndPopBalanced) {
    const ImportResult r = importBasic();
    const auto pushes = commandsWithTag(r.list, CommandTag::kPushClipPath);
    const auto pops = commandsWithTag(r.list, CommandTag::kPopClip);
    ASSERT_EQ(pushes.size(), 1u);
    EXPECT_EQ(pops.size(), 1u);
    // The gray fill is inside the clip: push, fill, pop.
    const auto main = r.list.mainCommands();
    const auto push = std::find_if(main.begin(), main.end(), [](const dl::Command& c) {
        return c.tag == CommandTag::kPushClipPath;
    });
    ASSERT_NE(push, main.end());
    ASSERT_LT(push + 2, main.end());
    EXPECT_EQ((push + 1)->tag, CommandTag::kFillPath);
    EXPECT_EQ((push + 2)->tag, CommandTag::kPopClip);
    EXPECT_EQ(push->fillRule, dl::FillRule::kNonZero);
}

TEST(ImporterPdf, EvenOddClipAndNestedClips) {
    const ImportResult r = importOrFail(
        makePdf("q 0 0 100 100 re W* n q 10 10 50 50 re W n 1 0 0 rg 0 0 200 200 re f Q Q\n"
                "0 0 0 rg 0 0 5 5 re f\n"),
        "x.pdf");
    const auto main = r.list.mainCommands();
    ASSERT_EQ(main.size(), 6u);
    EXPECT_EQ(main[0].tag, CommandTag::kPushClipPath);
    EXPECT_EQ(main[0].fillRule, dl::FillRule::kEvenOdd);
    EXPECT_EQ(main[1].tag, CommandTag::kPushClipPath);
    EXPECT_EQ(main[2].tag, CommandTag::kFillPath);
    EXPECT_EQ(main[3].tag, CommandTag::kPopClip);
    EXPECT_EQ(main[4].tag, CommandTag::kPopClip);
    EXPECT_EQ(main[5].tag, CommandTag::kFillPath);
    EXPECT_EQ(r.list.maxNesting(), 2u);
}

TEST(ImporterPdf, SubpathAfterCloseStartsWithMoveTo) {
    // `h` then `l` continues from the subpath's start: MuPDF's walker does not say moveto.
    const ImportResult r = importOrFail(makePdf("10 10 m 50 10 l 50 50 l h 10 90 l S\n"), "pdf");
    const auto strokes = commandsWithTag(r.list, CommandTag::kStrokePath);
    ASSERT_EQ(strokes.size(), 1u);
    const auto verbs = r.list.verbs(r.list.path(strokes[0].path));
    const std::vector<dl::Verb> expected = {dl::Verb::kMoveTo, dl::Verb::kLineTo,
                                            dl::Verb::kLineTo, dl::Verb::kClose,
                                            dl::Verb::kMoveTo, dl::Verb::kLineTo};
    EXPECT_EQ(std::vector<dl::Verb>(verbs.begin(), verbs.end()), expected);
    const auto points = r.list.points(r.list.path(strokes[0].path));
    ASSERT_EQ(points.size(), 5u);
    EXPECT_EQ(points[3], (dl::Point{10, 10}));
}

TEST(ImporterPdf, DeviceNAndIndexedColors) {
    const std::string psFunction = test::streamObject(
        "/FunctionType 4 /Domain [0 1 0 1] /Range [0 1 0 1 0 1]", "{ pop 1 exch sub 0 0 }");
    const ImportResult r = importOrFail(
        makePdf("/CS0 cs 0.2 0.6 scn 0 0 10 10 re f\n/CS1 cs 1 sc 20 20 10 10 re f\n",
                "/ColorSpace << /CS0 [/DeviceN [/Orange /Green] /DeviceRGB 5 0 R] "
                "/CS1 [/Indexed /DeviceRGB 1 <FF000000FF00>] >>",
                {psFunction}),
        "pdf");
    const auto fills = commandsWithTag(r.list, CommandTag::kFillPath);
    ASSERT_EQ(fills.size(), 2u);
    const dl::ColorSpace& dn = r.list.colorSpace(r.list.paint(fills[0].paint).space);
    EXPECT_EQ(dn.kind, dl::ColorSpaceKind::kDeviceN);
    EXPECT_EQ(dn.colorants, (std::vector<std::string>{"Orange", "Green"}));
    EXPECT_EQ(dn.alternate, dl::kDeviceRGB);
    const std::vector<float> dnColor = paintColor(r.list, fills[0].paint);
    ASSERT_EQ(dnColor.size(), 2u);
    EXPECT_NEAR(dnColor[0], 0.2f, 1e-6);
    EXPECT_NEAR(dnColor[1], 0.6f, 1e-6);
    const dl::SampledFunction& tint = r.list.data().functions[dn.tintTransform];
    EXPECT_EQ(tint.inputs, 2u);
    EXPECT_EQ(tint.outputs, 3u);
    // Indexed entry 1 of the table is green.
    EXPECT_EQ(r.list.paint(fills[1].paint).space, dl::kDeviceRGB);
    EXPECT_EQ(paintColor(r.list, fills[1].paint), (std::vector<float>{0, 1, 0}));
}

TEST(ImporterPdf, LabIsConvertedWithAWarning) {
    const ImportResult r = importOrFail(
        makePdf("/CS0 cs 50 0 0 sc 0 0 10 10 re f\n",
                "/ColorSpace << /CS0 [/Lab << /WhitePoint [0.9505 1 1.089] >>] >>"),
        "pdf");
    const auto fills = commandsWithTag(r.list, CommandTag::kFillPath);
    ASSERT_EQ(fills.size(), 1u);
    EXPECT_EQ(r.list.paint(fills[0].paint).space, dl::kDeviceRGB);
    const std::vector<float> rgb = paintColor(r.list, fills[0].paint);
    ASSERT_EQ(rgb.size(), 3u);
    EXPECT_NEAR(rgb[0], rgb[1], 0.05f); // L = 50, a = b = 0: a mid gray
    EXPECT_GT(rgb[0], 0.2f);
    EXPECT_LT(rgb[0], 0.8f);
    EXPECT_EQ(test::warningCount(r, "color space Lab converted to RGB"), 1u);
}

TEST(ImporterPdf, InvalidDashArrayStrokesSolid) {
    const ImportResult r = importOrFail(makePdf("[4 -2] 0 d 10 10 m 100 10 l S\n"), "pdf");
    const auto strokes = commandsWithTag(r.list, CommandTag::kStrokePath);
    ASSERT_EQ(strokes.size(), 1u);
    EXPECT_EQ(r.list.stroke(strokes[0].stroke).dashCount, 0u);
    EXPECT_EQ(test::warningCount(r, "invalid dash array"), 1u);
}

} // namespace
} // namespace tessera::import
