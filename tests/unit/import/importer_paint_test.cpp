// Hand-written PDFs: transparency groups, soft masks, tiling patterns, shadings, images, text.
#include "test_pdf.h"

#include <algorithm>
#include <gtest/gtest.h>

namespace tessera::import {
namespace {

using dl::CommandTag;
using test::commandsWithTag;
using test::importOrFail;
using test::makePdf;
using test::paintColor;
using test::streamObject;

bool balanced(const dl::DisplayList& list, const dl::SubList& sub) {
    int depth = 0;
    for (const dl::Command& c : list.commands(sub)) {
        if (c.tag == CommandTag::kBeginGroup || c.tag == CommandTag::kPushClipPath ||
            c.tag == CommandTag::kPushClipStroke)
            ++depth;
        if (c.tag == CommandTag::kEndGroup || c.tag == CommandTag::kPopClip) --depth;
        if (depth < 0) return false;
    }
    return depth == 0;
}

TEST(ImporterPaint, BlendModeAndOpacityBecomeGroups) {
    const ImportResult r =
        importOrFail(makePdf("/GS0 gs 1 0 0 rg 10 10 50 50 re f\n", "/ExtGState << /GS0 5 0 R >>",
                             {"<< /Type /ExtGState /BM /Multiply >>"}),
                     "pdf");
    // MuPDF puts a page that uses transparency in an isolated page group, and the object with
    // a blend mode in a non-isolated group of its own.
    const auto begins = commandsWithTag(r.list, CommandTag::kBeginGroup);
    ASSERT_EQ(begins.size(), 2u);
    EXPECT_EQ(commandsWithTag(r.list, CommandTag::kEndGroup).size(), 2u);
    EXPECT_TRUE(r.list.data().groups[begins[0].resource].isolated);
    const dl::Group& g = r.list.data().groups[begins[1].resource];
    EXPECT_EQ(g.blend, dl::BlendMode::kMultiply);
    EXPECT_FALSE(g.isolated);
    EXPECT_EQ(g.bounds, (dl::Rect{10, 140, 60, 190}));
    EXPECT_TRUE(balanced(r.list, r.list.data().main));
}

TEST(ImporterPaint, TransparencyGroupXObject) {
    const std::string form = streamObject("/Type /XObject /Subtype /Form /BBox [0 0 100 100] "
                                          "/Group << /S /Transparency /I true /K true >>",
                                          "0 1 0 rg 0 0 50 50 re f");
    const ImportResult r = importOrFail(
        makePdf("/GS0 gs /Fm0 Do\n", "/XObject << /Fm0 5 0 R >> /ExtGState << /GS0 6 0 R >>",
                {form, "<< /Type /ExtGState /ca 0.5 >>"}),
        "pdf");
    const auto begins = commandsWithTag(r.list, CommandTag::kBeginGroup);
    ASSERT_GE(begins.size(), 1u);
    const auto isolatedKnockout =
        std::find_if(begins.begin(), begins.end(), [&](const dl::Command& c) {
            const dl::Group& g = r.list.data().groups[c.resource];
            return g.isolated && g.knockout;
        });
    ASSERT_NE(isolatedKnockout, begins.end());
    const dl::Group& g = r.list.data().groups[isolatedKnockout->resource];
    EXPECT_FLOAT_EQ(g.opacity, 0.5f);
    EXPECT_FALSE(g.bounds.isEmpty());
    EXPECT_TRUE(balanced(r.list, r.list.data().main));
}

TEST(ImporterPaint, LuminositySoftMaskWrapsMaskedContent) {
    const std::string maskForm = streamObject("/Type /XObject /Subtype /Form /BBox [0 0 200 200] "
                                              "/Group << /S /Transparency /CS /DeviceGray >>",
                                              "1 g 50 50 100 100 re f");
    const ImportResult r = importOrFail(
        makePdf(
            "/GS0 gs 1 0 0 rg 0 0 200 200 re f\n", "/ExtGState << /GS0 5 0 R >>",
            {"<< /Type /ExtGState /SMask << /Type /Mask /S /Luminosity /G 6 0 R /BC [0.25] >> >>",
             maskForm}),
        "pdf");
    ASSERT_EQ(r.list.data().softMasks.size(), 1u);
    const dl::SoftMask& mask = r.list.data().softMasks[0];
    EXPECT_EQ(mask.kind, dl::SoftMaskKind::kLuminosity);
    EXPECT_EQ(mask.backdropSpace, dl::kDeviceGray);
    EXPECT_EQ(mask.backdrop, (std::vector<float>{0.25f}));
    const dl::SubList& content = r.list.data().subLists[mask.content];
    EXPECT_FALSE(commandsWithTag(r.list, content, CommandTag::kFillPath).empty());
    EXPECT_TRUE(balanced(r.list, content));
    // The masked fill sits inside a group that carries the mask.
    const auto main = r.list.mainCommands();
    const auto begin = std::find_if(main.begin(), main.end(), [&](const dl::Command& c) {
        return c.tag == CommandTag::kBeginGroup && r.list.data().groups[c.resource].softMask == 0;
    });
    ASSERT_NE(begin, main.end());
    EXPECT_NE(std::find_if(begin, main.end(),
                           [](const dl::Command& c) { return c.tag == CommandTag::kFillPath; }),
              main.end());
    EXPECT_TRUE(balanced(r.list, r.list.data().main));
}

TEST(ImporterPaint, TilingPatternFillsWithACell) {
    const std::string pattern = streamObject(
        "/PatternType 1 /PaintType 1 /TilingType 1 /BBox [0 0 10 10] /XStep 20 /YStep 25",
        "0 0 1 rg 0 0 10 10 re f");
    const ImportResult r = importOrFail(
        makePdf("/Pattern cs /P0 scn 0 0 200 200 re f\n", "/Pattern << /P0 5 0 R >>", {pattern}),
        "pdf");
    ASSERT_EQ(r.list.data().patterns.size(), 1u);
    const dl::TilingPattern& p = r.list.data().patterns[0];
    EXPECT_FLOAT_EQ(p.xStep, 20.0f);
    EXPECT_FLOAT_EQ(p.yStep, 25.0f);
    EXPECT_EQ(p.bbox, (dl::Rect{0, 0, 10, 10}));
    // Pattern space → page: the default pattern matrix is the page's own flip.
    EXPECT_EQ(p.matrix, (dl::Affine{1, 0, 0, -1, 0, 200}));
    const dl::SubList& cell = r.list.data().subLists[p.cell];
    const auto cellFills = commandsWithTag(r.list, cell, CommandTag::kFillPath);
    ASSERT_EQ(cellFills.size(), 1u);
    // Cell commands are in cell space: the cell's square is (0,0)-(10,10) there.
    const dl::Affine& m = r.list.transform(cellFills[0].transform);
    EXPECT_EQ(m.apply({10, 10}), (dl::Point{10, 10}));
    const auto mainFills = commandsWithTag(r.list, CommandTag::kFillPath);
    ASSERT_EQ(mainFills.size(), 1u);
    EXPECT_EQ(r.list.paint(mainFills[0].paint).kind, dl::PaintKind::kPattern);
}

TEST(ImporterPaint, AxialShadingKeepsGeometryAndSamplesTheFunction) {
    const ImportResult r = importOrFail(
        makePdf(
            "q 0 0 100 100 re W n /Sh0 sh Q\n", "/Shading << /Sh0 5 0 R >>",
            {"<< /ShadingType 2 /ColorSpace /DeviceRGB /Coords [0 0 100 0] /Extend [true false] "
             "/Function << /FunctionType 2 /Domain [0 1] /C0 [1 0 0] /C1 [0 0 1] /N 1 >> >>"}),
        "pdf");
    const auto fills = commandsWithTag(r.list, CommandTag::kFillShading);
    ASSERT_EQ(fills.size(), 1u);
    const dl::Paint& paint = r.list.paint(fills[0].paint);
    ASSERT_EQ(paint.kind, dl::PaintKind::kShading);
    const dl::Shading& s = r.list.data().shadings[paint.shading];
    EXPECT_EQ(s.kind, dl::ShadingKind::kAxial);
    EXPECT_EQ(s.space, dl::kDeviceRGB);
    EXPECT_EQ(s.coords[2], 100.0f);
    EXPECT_TRUE(s.extend[0]);
    EXPECT_FALSE(s.extend[1]);
    const dl::SampledFunction& f = r.list.data().functions[s.function];
    EXPECT_EQ(f.size, (std::vector<uint32_t>{256}));
    EXPECT_NEAR(f.samples[0], 1.0f, 1e-4);                    // t = 0: red
    EXPECT_NEAR(f.samples[f.samples.size() - 1], 1.0f, 1e-4); // t = 1: blue
    EXPECT_EQ(r.list.transform(paint.transform), (dl::Affine{1, 0, 0, -1, 0, 200}));
}

TEST(ImporterPaint, MeshShadingBecomesTriangles) {
    // Type 4: one triangle (flag, x, y, gray per vertex), 8-bit coordinates over [0 100], 8-bit
    // gray.
    std::string data;
    for (int v : {0, 0, 0, 0, 0, 255, 0, 255, 0, 128, 255, 0})
        data += static_cast<char>(v);
    const std::string mesh = streamObject(
        "/ShadingType 4 /ColorSpace /DeviceGray /BitsPerCoordinate 8 /BitsPerComponent 8 "
        "/BitsPerFlag 8 /Decode [0 100 0 100 0 1]",
        data);
    const ImportResult r =
        importOrFail(makePdf("/Sh0 sh\n", "/Shading << /Sh0 5 0 R >>", {mesh}), "pdf");
    const auto fills = commandsWithTag(r.list, CommandTag::kFillShading);
    ASSERT_EQ(fills.size(), 1u);
    const dl::Shading& s = r.list.data().shadings[r.list.paint(fills[0].paint).shading];
    EXPECT_EQ(s.kind, dl::ShadingKind::kFreeFormTriangles);
    EXPECT_EQ(s.meshPoints.size(), 3u);
    EXPECT_EQ(s.meshColors.size(), 3u);
    EXPECT_EQ(s.space, dl::kDeviceGray);
}

TEST(ImporterPaint, ImageRowZeroMapsToUnitYOne) {
    // 1 × 2 RGB image: row 0 red, row 1 blue, drawn at (5,5)-(15,25) in PDF user space.
    std::string pixels = std::string("\xFF\x00\x00", 3) + std::string("\x00\x00\xFF", 3);
    const std::string image =
        streamObject("/Type /XObject /Subtype /Image /Width 1 /Height 2 /ColorSpace /DeviceRGB "
                     "/BitsPerComponent 8",
                     pixels);
    const ImportResult r = importOrFail(
        makePdf("q 10 0 0 20 5 5 cm /Im0 Do Q\n", "/XObject << /Im0 5 0 R >>", {image}), "pdf");
    const auto draws = commandsWithTag(r.list, CommandTag::kDrawImage);
    ASSERT_EQ(draws.size(), 1u);
    const dl::Image& im = r.list.data().images[draws[0].resource];
    ASSERT_EQ(im.width, 1u);
    ASSERT_EQ(im.height, 2u);
    EXPECT_EQ(im.space, dl::kDeviceRGB);
    EXPECT_FALSE(im.hasAlpha);
    EXPECT_EQ(im.pixels, (std::vector<uint8_t>{255, 0, 0, 0, 0, 255}));
    // dl::Image: row 0 at unit y = 1 → the image's top, PDF y = 25 → page y = 200 - 25.
    const dl::Affine& m = r.list.transform(draws[0].transform);
    EXPECT_EQ(m.apply({0, 1}), (dl::Point{5, 175}));
    EXPECT_EQ(m.apply({1, 0}), (dl::Point{15, 195}));
    EXPECT_EQ(draws[0].paint, dl::kNone);
}

TEST(ImporterPaint, StencilMaskPaintsWhereSamplesAreZero) {
    // 8 × 1 image mask 0b10101010 with the default Decode [0 1]: 0 bits paint (PDF §8.9.6.2).
    const std::string mask = streamObject(
        "/Type /XObject /Subtype /Image /Width 8 /Height 1 /ImageMask true /BitsPerComponent 1",
        std::string("\xAA", 1));
    const ImportResult r = importOrFail(
        makePdf("0 1 0 rg q 80 0 0 10 0 0 cm /Im0 Do Q\n", "/XObject << /Im0 5 0 R >>", {mask}),
        "pdf");
    const auto draws = commandsWithTag(r.list, CommandTag::kDrawImageMask);
    ASSERT_EQ(draws.size(), 1u);
    const dl::Image& im = r.list.data().images[draws[0].resource];
    EXPECT_TRUE(im.isMask);
    EXPECT_EQ(im.pixels, (std::vector<uint8_t>{0, 255, 0, 255, 0, 255, 0, 255}));
    EXPECT_EQ(paintColor(r.list, draws[0].paint), (std::vector<float>{0, 1, 0}));
}

TEST(ImporterPaint, ImageSoftMaskBecomesTheImagesSoftMask) {
    const std::string smask =
        streamObject("/Type /XObject /Subtype /Image /Width 2 /Height 1 /ColorSpace /DeviceGray "
                     "/BitsPerComponent 8",
                     std::string("\x40\xFF", 2));
    const std::string image =
        streamObject("/Type /XObject /Subtype /Image /Width 2 /Height 1 /ColorSpace /DeviceGray "
                     "/BitsPerComponent 8 /SMask 6 0 R",
                     std::string("\x00\x80", 2));
    const ImportResult r = importOrFail(
        makePdf("q 20 0 0 10 0 0 cm /Im0 Do Q\n", "/XObject << /Im0 5 0 R >>", {image, smask}),
        "pdf");
    // One image drawn, carrying its /SMask (PDF §11.6.5.3): no masked group, no soft mask.
    const auto draws = commandsWithTag(r.list, CommandTag::kDrawImage);
    ASSERT_EQ(draws.size(), 1u);
    EXPECT_TRUE(commandsWithTag(r.list, CommandTag::kBeginGroup).empty());
    EXPECT_TRUE(r.list.data().softMasks.empty());
    const dl::Image& im = r.list.data().images[draws[0].resource];
    EXPECT_EQ(im.pixels, (std::vector<uint8_t>{0x00, 0x80}));
    EXPECT_FALSE(im.hasAlpha);
    ASSERT_NE(im.softMask, dl::kNone);
    const dl::Image& mask = r.list.data().images[im.softMask];
    EXPECT_EQ(mask.space, dl::kDeviceGray);
    EXPECT_FALSE(mask.isMask);
    EXPECT_EQ(mask.pixels, (std::vector<uint8_t>{0x40, 0xFF}));
}

TEST(ImporterPaint, ImageSoftMaskOfAStencilKeepsTheMaskedGroup) {
    // An /ImageMask with an /SMask: MuPDF clips with the SMask, then fills the stencil, which
    // is no image that could carry a softMask: the luminosity-group path stays.
    const std::string smask =
        streamObject("/Type /XObject /Subtype /Image /Width 2 /Height 1 /ColorSpace /DeviceGray "
                     "/BitsPerComponent 8",
                     std::string("\x40\xFF", 2));
    const std::string stencil =
        streamObject("/Type /XObject /Subtype /Image /Width 8 /Height 1 /ImageMask true "
                     "/BitsPerComponent 1 /SMask 6 0 R",
                     std::string("\xAA", 1));
    const ImportResult r = importOrFail(makePdf("0 1 0 rg q 20 0 0 10 0 0 cm /Im0 Do Q\n",
                                                "/XObject << /Im0 5 0 R >>", {stencil, smask}),
                                        "pdf");
    EXPECT_TRUE(balanced(r.list, r.list.data().main));
    EXPECT_EQ(commandsWithTag(r.list, CommandTag::kDrawImageMask).size(), 1u);
    for (const dl::Image& im : r.list.data().images)
        EXPECT_EQ(im.softMask, dl::kNone);
    ASSERT_EQ(r.list.data().softMasks.size(), 1u);
    const auto groups = commandsWithTag(r.list, CommandTag::kBeginGroup);
    ASSERT_EQ(groups.size(), 1u);
    EXPECT_EQ(r.list.data().groups[groups[0].resource].softMask, 0u);
}

TEST(ImporterPaint, TextBecomesOneOutlinePathPerShow) {
    const std::string corpus =
        std::string(TESSERA_CORPUS_DIR) + "/ghostscript-examples/text_graphic_image.pdf";
    if (!test::fileExists(corpus)) GTEST_SKIP() << "no " << corpus;
    auto r = importDocument(corpus);
    ASSERT_TRUE(r) << r.status().toString();
    const auto fills = commandsWithTag(r->list, CommandTag::kFillPath);
    ASSERT_GE(fills.size(), 3u);
    // "Black RGB " is one fill_text: one path with many subpaths (one or more per glyph).
    const auto verbs = r->list.verbs(r->list.path(fills[0].path));
    EXPECT_GT(std::count(verbs.begin(), verbs.end(), dl::Verb::kMoveTo), 8);
    EXPECT_EQ(paintColor(r->list, fills[0].paint), (std::vector<float>{0, 0, 0}));
    EXPECT_EQ(r->list.transform(fills[0].transform), (dl::Affine{1, 0, 0, -1, 0, 792}));
    EXPECT_EQ(commandsWithTag(r->list, CommandTag::kDrawImage).size(), 1u);
}

TEST(ImporterPaint, CorpusDashedLinesKeepTheirDashes) {
    const std::string corpus =
        std::string(TESSERA_CORPUS_DIR) + "/pdfium-pixel/pdf/dashed_lines.pdf";
    if (!test::fileExists(corpus)) GTEST_SKIP() << "no " << corpus;
    auto r = importDocument(corpus);
    ASSERT_TRUE(r) << r.status().toString();
    size_t dashed = 0;
    for (const dl::Command& c : commandsWithTag(r->list, CommandTag::kStrokePath))
        if (r->list.stroke(c.stroke).dashCount > 0) ++dashed;
    EXPECT_GE(dashed, 15u);
}

} // namespace
} // namespace tessera::import
