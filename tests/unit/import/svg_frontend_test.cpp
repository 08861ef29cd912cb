// Tessera's SVG front end end to end (bytes → display list): inheritance and units, paint
// servers, clipping, masking and compositing as display-list constructs, images, switch, and
// every limit of SvgLimits at limit + 1.
#include "test_pdf.h"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <gtest/gtest.h>
#include <string>
#include <thread>
#include <vector>
#include <zlib.h>

namespace tessera::import {
namespace {

using dl::CommandTag;
using test::commandsWithTag;
using test::importOrFail;
using test::paintColor;

std::string svg(const std::string& body,
                const std::string& attributes = "width=\"100\" height=\"100\"") {
    return "<svg xmlns=\"http://www.w3.org/2000/svg\" "
           "xmlns:xlink=\"http://www.w3.org/1999/xlink\" " +
           attributes + ">" + body + "</svg>";
}

Result<ImportResult> importText(const std::string& text, const ImportOptions& options = {}) {
    return importDocumentFromMemory(test::bytesOf(text), "svg", options);
}

dl::Rect mappedBounds(const dl::DisplayList& list, const dl::Command& c) {
    dl::Rect box = dl::Rect::empty();
    for (const dl::Point p : list.points(list.path(c.path)))
        box.include(list.transform(c.transform).apply(p));
    return box;
}

TEST(SvgFrontEnd, FillInheritsThroughGroupsAndCurrentColorResolvesAtUse) {
    const ImportResult r =
        importOrFail(svg("<g fill=\"currentColor\"><g color=\"#00ff00\"><rect width=\"10\" "
                         "height=\"10\"/></g></g>"
                         "<g fill=\"#0000ff\"><rect x=\"20\" width=\"10\" height=\"10\"/></g>"),
                     "svg");
    const auto fills = commandsWithTag(r.list, CommandTag::kFillPath);
    ASSERT_EQ(fills.size(), 2u);
    EXPECT_EQ(paintColor(r.list, fills[0].paint), (std::vector<float>{0, 1, 0}));
    EXPECT_EQ(paintColor(r.list, fills[1].paint), (std::vector<float>{0, 0, 1}));
}

TEST(SvgFrontEnd, LengthUnitsAndPercentages) {
    // 1in = 96 px, 10mm = 37.795 px, 50% of a 200-wide viewport = 100, 2em at font-size 10 = 20.
    const ImportResult r = importOrFail(
        svg("<rect x=\"1in\" y=\"10mm\" width=\"50%\" height=\"2em\" font-size=\"10\"/>",
            "width=\"200\" height=\"200\""),
        "svg");
    const auto fills = commandsWithTag(r.list, CommandTag::kFillPath);
    ASSERT_EQ(fills.size(), 1u);
    const dl::Rect box = mappedBounds(r.list, fills[0]);
    EXPECT_FLOAT_EQ(box.x0, 96);
    EXPECT_NEAR(box.y0, 37.795, 1e-3);
    EXPECT_FLOAT_EQ(box.width(), 100);
    EXPECT_FLOAT_EQ(box.height(), 20);
}

TEST(SvgFrontEnd, ViewBoxMapsOntoThePage) {
    const ImportResult r = importOrFail(svg("<rect x=\"10\" y=\"10\" width=\"10\" height=\"10\"/>",
                                            "width=\"200\" height=\"100\" viewBox=\"0 0 100 100\""),
                                        "svg");
    EXPECT_EQ(r.list.page(), (dl::Rect{0, 0, 200, 100}));
    const auto fills = commandsWithTag(r.list, CommandTag::kFillPath);
    ASSERT_EQ(fills.size(), 1u);
    // xMidYMid meet: scale 1, centred horizontally (+50).
    EXPECT_EQ(mappedBounds(r.list, fills[0]), (dl::Rect{60, 10, 70, 20}));
}

TEST(SvgFrontEnd, LinearGradientIsAnAxialShadingAndStopOpacityAMask) {
    const ImportResult r = importOrFail(
        svg("<linearGradient id=\"g\"><stop offset=\"0\" stop-color=\"red\"/>"
            "<stop offset=\"1\" stop-color=\"blue\" stop-opacity=\"0.5\"/></linearGradient>"
            "<rect width=\"100\" height=\"50\" fill=\"url(#g)\"/>"),
        "svg");
    const auto fills = commandsWithTag(r.list, CommandTag::kFillPath);
    ASSERT_EQ(fills.size(), 1u);
    const dl::Paint& paint = r.list.paint(fills[0].paint);
    ASSERT_EQ(paint.kind, dl::PaintKind::kShading);
    EXPECT_EQ(r.list.data().shadings[paint.shading].kind, dl::ShadingKind::kAxial);
    // objectBoundingBox: the unit square onto the rect.
    const dl::Affine& m = r.list.transform(paint.transform);
    EXPECT_EQ(m.apply({1, 1}), (dl::Point{100, 50}));
    const auto groups = commandsWithTag(r.list, CommandTag::kBeginGroup);
    ASSERT_EQ(groups.size(), 1u);
    const dl::Group& group = r.list.data().groups[groups[0].resource];
    ASSERT_NE(group.softMask, dl::kNone);
    EXPECT_EQ(r.list.data().softMasks[group.softMask].kind, dl::SoftMaskKind::kLuminosity);
}

TEST(SvgFrontEnd, ShapeRenderingCrispEdgesIsAnAliasedPaintAndInherits) {
    const ImportResult r = importOrFail(
        svg("<g shape-rendering=\"crispEdges\"><rect width=\"10\" height=\"10\" fill=\"red\"/>"
            "<rect x=\"20\" width=\"10\" height=\"10\" fill=\"red\" "
            "shape-rendering=\"geometricPrecision\"/></g>"),
        "svg");
    const auto fills = commandsWithTag(r.list, CommandTag::kFillPath);
    ASSERT_EQ(fills.size(), 2u);
    EXPECT_FALSE(r.list.paint(fills[0].paint).antialias);
    EXPECT_TRUE(r.list.paint(fills[1].paint).antialias);
}

TEST(SvgFrontEnd, GradientWithoutStopsUsesTheFallbackColor) {
    const ImportResult r = importOrFail(svg("<linearGradient id=\"g\"/><rect width=\"10\" "
                                            "height=\"10\" fill=\"url(#g) #00ff00\"/>"),
                                        "svg");
    const auto fills = commandsWithTag(r.list, CommandTag::kFillPath);
    ASSERT_EQ(fills.size(), 1u);
    EXPECT_EQ(paintColor(r.list, fills[0].paint), (std::vector<float>{0, 1, 0}));
}

TEST(SvgFrontEnd, ClipPathOfOneShapeIsAClipAndOfSeveralAnAlphaMask) {
    const ImportResult one =
        importOrFail(svg("<clipPath id=\"c\"><circle cx=\"50\" cy=\"50\" r=\"40\"/></clipPath>"
                         "<rect width=\"100\" height=\"100\" clip-path=\"url(#c)\"/>"),
                     "svg");
    EXPECT_EQ(commandsWithTag(one.list, CommandTag::kPushClipPath).size(), 1u);
    EXPECT_TRUE(commandsWithTag(one.list, CommandTag::kBeginGroup).empty());
    const ImportResult two =
        importOrFail(svg("<clipPath id=\"c\"><rect width=\"10\" height=\"10\"/><rect x=\"50\" "
                         "width=\"10\" height=\"10\"/></clipPath>"
                         "<rect width=\"100\" height=\"100\" clip-path=\"url(#c)\"/>"),
                     "svg");
    const auto groups = commandsWithTag(two.list, CommandTag::kBeginGroup);
    ASSERT_EQ(groups.size(), 1u);
    const dl::Group& group = two.list.data().groups[groups[0].resource];
    ASSERT_NE(group.softMask, dl::kNone);
    const dl::SoftMask& mask = two.list.data().softMasks[group.softMask];
    EXPECT_EQ(mask.kind, dl::SoftMaskKind::kAlpha);
    EXPECT_EQ(
        commandsWithTag(two.list, two.list.data().subLists[mask.content], CommandTag::kFillPath)
            .size(),
        2u);
}

TEST(SvgFrontEnd, MaskOpacityAndBlendModeMakeGroups) {
    const ImportResult r = importOrFail(
        svg("<style>.m { mix-blend-mode: multiply }</style>"
            "<mask id=\"m\" mask-type=\"alpha\"><rect width=\"50\" height=\"50\" "
            "fill=\"white\"/></mask>"
            "<rect width=\"100\" height=\"100\" mask=\"url(#m)\" opacity=\"0.5\" class=\"m\"/>"),
        "svg");
    const auto groups = commandsWithTag(r.list, CommandTag::kBeginGroup);
    ASSERT_EQ(groups.size(), 1u);
    const dl::Group& group = r.list.data().groups[groups[0].resource];
    EXPECT_TRUE(group.isolated);
    EXPECT_FLOAT_EQ(group.opacity, 0.5f);
    EXPECT_EQ(group.blend, dl::BlendMode::kMultiply);
    ASSERT_NE(group.softMask, dl::kNone);
    EXPECT_EQ(r.list.data().softMasks[group.softMask].kind, dl::SoftMaskKind::kAlpha);
}

TEST(SvgFrontEnd, LuminanceMaskUsesCssLuminance) {
    const ImportResult r =
        importOrFail(svg("<mask id=\"m\"><rect width=\"50\" height=\"50\" fill=\"white\"/></mask>"
                         "<rect width=\"100\" height=\"100\" mask=\"url(#m)\"/>"),
                     "svg");
    const auto groups = commandsWithTag(r.list, CommandTag::kBeginGroup);
    ASSERT_EQ(groups.size(), 1u);
    const dl::Group& group = r.list.data().groups[groups[0].resource];
    ASSERT_NE(group.softMask, dl::kNone);
    EXPECT_EQ(r.list.data().softMasks[group.softMask].kind, dl::SoftMaskKind::kLuminance);
}

TEST(SvgFrontEnd, UseDrawsItsTargetTranslatedAndACycleDrawsNothing) {
    const ImportResult r =
        importOrFail(svg("<defs><rect id=\"r\" width=\"10\" height=\"10\"/></defs><use href=\"#r\" "
                         "x=\"30\" y=\"40\"/>"),
                     "svg");
    const auto fills = commandsWithTag(r.list, CommandTag::kFillPath);
    ASSERT_EQ(fills.size(), 1u);
    EXPECT_EQ(mappedBounds(r.list, fills[0]), (dl::Rect{30, 40, 40, 50}));
    const ImportResult cycle = importOrFail(
        svg("<g id=\"a\"><use xlink:href=\"#b\"/></g><g id=\"b\"><use xlink:href=\"#a\"/></g>"),
        "svg");
    EXPECT_TRUE(commandsWithTag(cycle.list, CommandTag::kFillPath).empty());
}

TEST(SvgFrontEnd, SwitchTakesTheFirstChildThatPasses) {
    const ImportResult r = importOrFail(
        svg("<switch><rect systemLanguage=\"x-klingon\" width=\"1\" height=\"1\" fill=\"red\"/>"
            "<rect systemLanguage=\"en-US\" width=\"1\" height=\"1\" fill=\"#00ff00\"/>"
            "<rect width=\"1\" height=\"1\" fill=\"blue\"/></switch>"),
        "svg");
    const auto fills = commandsWithTag(r.list, CommandTag::kFillPath);
    ASSERT_EQ(fills.size(), 1u);
    EXPECT_EQ(paintColor(r.list, fills[0].paint), (std::vector<float>{0, 1, 0}));
}

TEST(SvgFrontEnd, DataUrlPngIsAnEncodedImageAndFilesNeedAFile) {
    // A 1x1 opaque red PNG.
    const std::string png = "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAIAAACQd1PeAAAADElEQVR4nGP4z8AAAAMBAQ"
                            "DJ/pLvAAAAAElFTkSuQmCC";
    const ImportResult r =
        importOrFail(svg("<image width=\"10\" height=\"10\" href=\"data:image/png;base64," + png +
                         "\"/>"
                         "<image width=\"10\" height=\"10\" href=\"picture.png\"/>"),
                     "svg");
    const auto images = commandsWithTag(r.list, CommandTag::kDrawImage);
    ASSERT_EQ(images.size(), 1u);
    const dl::Image& image = r.list.data().images[images[0].resource];
    EXPECT_EQ(image.encoding, dl::ImageEncoding::kPng);
    EXPECT_EQ(image.width, 1u);
    EXPECT_EQ(test::warningCount(r, "svg image: file references need a document read from a file"),
              1u);
}

TEST(SvgFrontEnd, AnImageIsClippedOnlyWhereItCrossesItsViewport) {
    // A 1x1 opaque red PNG.
    const std::string png =
        "data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAIAAACQd1PeAAAADE"
        "lEQVR4nGP4z8AAAAMBAQDJ/pLvAAAAAElFTkSuQmCC";
    // Fitted exactly (and meet) the image lies inside its viewport: a clip there would cover
    // each edge pixel by area a second time, so there is none.
    const ImportResult fitted =
        importOrFail(svg("<image x=\"2.25\" y=\"3\" width=\"63.5\" height=\"63.5\" href=\"" + png +
                         "\"/>"
                         "<image x=\"2\" y=\"3\" width=\"40\" height=\"20\" href=\"" +
                         png + "\"/>"),
                     "svg");
    EXPECT_EQ(commandsWithTag(fitted.list, CommandTag::kDrawImage).size(), 2u);
    EXPECT_TRUE(commandsWithTag(fitted.list, CommandTag::kPushClipPath).empty());
    // Sliced, it crosses the viewport's top and bottom: the clip keeps those two edges and lies
    // outside the image on the left and right.
    const ImportResult sliced =
        importOrFail(svg("<image x=\"10\" y=\"10\" width=\"40\" height=\"20\" "
                         "preserveAspectRatio=\"xMidYMid slice\" href=\"" +
                         png + "\"/>"),
                     "svg");
    const auto clips = commandsWithTag(sliced.list, CommandTag::kPushClipPath);
    ASSERT_EQ(clips.size(), 1u);
    const dl::Rect clip = mappedBounds(sliced.list, clips[0]);
    EXPECT_FLOAT_EQ(clip.y0, 10);
    EXPECT_FLOAT_EQ(clip.y1, 30);
    EXPECT_LT(clip.x0, 10);
    EXPECT_GT(clip.x1, 50);
}

TEST(SvgFrontEnd, WithNeitherSizeNorViewBoxThePageReachesTheDrawingFromTheOrigin) {
    // The user space's origin stays the page's top-left; the page ends at the far edges of the
    // drawing, strokes included.
    const ImportResult r =
        importOrFail(svg("<rect x=\"20\" y=\"30\" width=\"100\" height=\"50\" stroke=\"black\" "
                         "stroke-width=\"4\"/>",
                         ""),
                     "svg");
    EXPECT_EQ(r.list.page(), (dl::Rect{0, 0, 122, 82}));
    const auto fills = commandsWithTag(r.list, CommandTag::kFillPath);
    ASSERT_EQ(fills.size(), 1u);
    EXPECT_EQ(mappedBounds(r.list, fills[0]), (dl::Rect{20, 30, 120, 80}));
}

TEST(SvgFrontEnd, APathDrawnAgainInsideItsOwnMarkersChainIsNoUseCycle) {
    // resvg's painting/marker/recursive-5: marker m1 uses path p, whose end marker m2 uses p
    // again. Each use draws a copy of p; only a marker met again is a cycle. So the outer path
    // draws itself, m1's copy of p, that copy's m2 with its own copy of p, whose m2 is the cycle
    // left out: three strokes.
    const ImportResult r = importOrFail(
        svg("<defs><marker id=\"m1\" markerWidth=\"6\" markerHeight=\"6\"><use href=\"#p\"/>"
            "</marker><marker id=\"m2\" markerWidth=\"6\" markerHeight=\"6\" refX=\"5\" "
            "refY=\"3\"><use href=\"#p\"/></marker>"
            "<path id=\"p\" d=\"M 1 1 5 3 1 5\" fill=\"none\" stroke=\"blue\" "
            "marker-end=\"url(#m2)\"/></defs>"
            "<path d=\"M 10 10 L 90 90\" fill=\"none\" stroke=\"green\" "
            "marker-start=\"url(#m1)\"/>"),
        "svg");
    EXPECT_EQ(commandsWithTag(r.list, CommandTag::kStrokePath).size(), 3u);
    // A use that reaches itself through uses alone is still a cycle and draws nothing.
    const ImportResult cycle =
        importOrFail(svg("<g id=\"a\"><rect width=\"1\" height=\"1\"/><use href=\"#b\"/></g>"
                         "<g id=\"b\"><use href=\"#a\"/></g><use href=\"#a\" x=\"5\"/>"),
                     "svg");
    EXPECT_EQ(commandsWithTag(cycle.list, CommandTag::kFillPath).size(), 2u);
}

TEST(SvgFrontEnd, FiltersAreWarnedAndTheRestDrawn) {
    const ImportResult r = importOrFail(
        svg("<text x=\"1\" y=\"10\">Hi</text><rect width=\"5\" height=\"5\" filter=\"url(#f)\"/>"),
        "svg");
    EXPECT_EQ(test::warningCount(r, "svg filter (drawn unfiltered)"), 1u);
    EXPECT_EQ(commandsWithTag(r.list, CommandTag::kFillPath).size(), 2u); // the text and the rect
}

/// The bounds of the display list's fills, each in page space.
std::vector<dl::Rect> fillBounds(const dl::DisplayList& list) {
    std::vector<dl::Rect> out;
    for (const dl::Command& c : commandsWithTag(list, CommandTag::kFillPath))
        out.push_back(mappedBounds(list, c));
    return out;
}

// Noto Sans (fonts-noto-core): "H" is 0.738 em wide with side bearings of 0.093 em, caps are
// 0.714 em tall; a space advances 0.26 em.
TEST(SvgText, GlyphOutlinesSitOnTheBaselineFromTheTextPosition) {
    const ImportResult r = importOrFail(
        svg("<text x=\"10\" y=\"50\" font-family=\"Noto Sans\" font-size=\"20\">H</text>"), "svg");
    EXPECT_TRUE(r.warnings.empty());
    const auto boxes = fillBounds(r.list);
    ASSERT_EQ(boxes.size(), 1u);
    EXPECT_NEAR(boxes[0].x0, 10 + 0.093 * 20, 0.3);
    EXPECT_NEAR(boxes[0].x1, 10 + (0.738 - 0.093) * 20, 0.3);
    EXPECT_NEAR(boxes[0].y1, 50, 0.05);
    EXPECT_NEAR(boxes[0].y0, 50 - 0.714 * 20, 0.3);
}

TEST(SvgText, AnchorsAChunkByItsAdvanceWithoutTrailingSpace) {
    // text-anchor end: the chunk "H" ends at x = 100 (its right bearing before it); the
    // trailing spaces of the default white-space handling are gone, so they do not shift it.
    const ImportResult end =
        importOrFail(svg("<text x=\"100\" y=\"50\" font-family=\"Noto Sans\" font-size=\"20\" "
                         "text-anchor=\"end\">  H   \n  </text>"),
                     "svg");
    const auto e = fillBounds(end.list);
    ASSERT_EQ(e.size(), 1u);
    EXPECT_NEAR(e[0].x1, 100 - 0.093 * 20, 0.3);
    const ImportResult middle =
        importOrFail(svg("<text x=\"100\" y=\"50\" font-family=\"Noto Sans\" font-size=\"20\" "
                         "text-anchor=\"middle\">H</text>"),
                     "svg");
    const auto m = fillBounds(middle.list);
    ASSERT_EQ(m.size(), 1u);
    EXPECT_NEAR((m[0].x0 + m[0].x1) / 2, 100, 0.3);
}

TEST(SvgText, PositionListsStartChunksAndSpacesCollapse) {
    // x="10 60": the second character starts a chunk at 60. Inside one chunk, runs of white
    // space collapse to one space's advance.
    const ImportResult r = importOrFail(
        svg("<text x=\"10 60\" y=\"50\" font-family=\"Noto Sans\" font-size=\"20\">HH</text>"
            "<text x=\"10\" y=\"90\" font-family=\"Noto Sans\" font-size=\"20\">H  \t\n  H</text>"),
        "svg");
    const auto boxes = fillBounds(r.list);
    ASSERT_EQ(boxes.size(), 2u);
    EXPECT_NEAR(boxes[0].x1, 60 + (0.738 - 0.093) * 20, 0.3);
    EXPECT_NEAR(boxes[1].x1, 10 + (0.738 + 0.26 + 0.738 - 0.093) * 20, 0.3);
}

TEST(SvgText, EachSpanPaintsWithItsOwnStyleInOrder) {
    const ImportResult r = importOrFail(
        svg("<text x=\"10\" y=\"50\" font-family=\"Noto Sans\" fill=\"#ff0000\">A<tspan "
            "fill=\"#0000ff\" text-decoration=\"underline\">B</tspan>C</text>"),
        "svg");
    const auto fills = commandsWithTag(r.list, CommandTag::kFillPath);
    // the underline (before the glyphs, in the tspan's paint), then A, B, C
    ASSERT_EQ(fills.size(), 4u);
    EXPECT_EQ(paintColor(r.list, fills[0].paint), (std::vector<float>{0, 0, 1}));
    EXPECT_EQ(paintColor(r.list, fills[1].paint), (std::vector<float>{1, 0, 0}));
    EXPECT_EQ(paintColor(r.list, fills[2].paint), (std::vector<float>{0, 0, 1}));
    EXPECT_EQ(paintColor(r.list, fills[3].paint), (std::vector<float>{1, 0, 0}));
    const dl::Rect underline = mappedBounds(r.list, fills[0]), b = mappedBounds(r.list, fills[2]);
    EXPECT_GT(underline.y0, 50); // below the baseline
    EXPECT_LT(underline.x0, b.x0);
    EXPECT_GT(underline.x1, b.x1);
}

TEST(SvgText, PositionsPastFloatRangeLeaveOnlyTheirGlyphsOut) {
    const ImportResult r = importOrFail(
        svg("<text x=\"1e39\" y=\"50\" font-family=\"Noto Sans\" "
            "text-decoration=\"underline\">A</text>"
            "<text x=\"10\" y=\"50\" letter-spacing=\"1e38\" text-decoration=\"underline\" "
            "fill=\"url(#g)\">AAAA</text><linearGradient id=\"g\"><stop "
            "stop-color=\"red\"/></linearGradient>"
            "<text x=\"10\" y=\"50\" font-size=\"1e39\">B</text>"
            "<text x=\"10\" y=\"50\" rotate=\"1e30\" font-family=\"Noto Sans\">C</text>"),
        "svg");
    EXPECT_GE(test::warningCount(r, "svg text: positions out of range (glyphs not drawn)"), 1u);
    // The spaced text's first A (its underline reaches past float range, like its other As),
    // and C turned by some angle.
    EXPECT_EQ(fillBounds(r.list).size(), 2u);
}

TEST(SvgText, TextInAClipPathClipsByItsGlyphs) {
    const ImportResult r =
        importOrFail(svg("<clipPath id=\"c\"><text x=\"10\" y=\"50\" font-family=\"Noto Sans\" "
                         "font-size=\"20\">H</text></clipPath><rect width=\"100\" height=\"100\" "
                         "clip-path=\"url(#c)\"/>"),
                     "svg");
    const auto clips = commandsWithTag(r.list, CommandTag::kPushClipPath);
    ASSERT_EQ(clips.size(), 1u);
    EXPECT_NEAR(mappedBounds(r.list, clips[0]).y1, 50, 0.05);
}

TEST(SvgFrontEnd, ImportsRunConcurrently) {
    // The daemon's HTTP port imports from several threads at once: libxml2 is set up once and
    // every parse has its own context.
    const std::string text =
        svg("<style>rect { fill: url(#g) }</style><linearGradient id=\"g\"><stop offset=\"0\"/>"
            "<stop offset=\"1\" stop-color=\"red\"/></linearGradient>"
            "<rect width=\"10\" height=\"10\"/><bad attr=\"&amp;\"/>");
    std::vector<std::thread> threads;
    std::atomic<int> good{0};
    for (int t = 0; t < 4; ++t)
        threads.emplace_back([&] {
            for (int i = 0; i < 25; ++i) {
                const auto r = importText(text);
                const auto broken = importText("<svg xmlns=\"http://www.w3.org/2000/svg\"><g>");
                if (r && commandsWithTag(r->list, CommandTag::kFillPath).size() == 1 && !broken)
                    ++good;
            }
        });
    for (std::thread& t : threads)
        t.join();
    EXPECT_EQ(good.load(), 100);
}

TEST(SvgFrontEnd, SvgzIsInflated) {
    const std::string text = svg("<rect width=\"5\" height=\"5\"/>");
    std::vector<uint8_t> gz(text.size() + 64);
    z_stream z{};
    ASSERT_EQ(deflateInit2(&z, 9, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY), Z_OK);
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(text.data()));
    z.avail_in = uInt(text.size());
    z.next_out = gz.data();
    z.avail_out = uInt(gz.size());
    ASSERT_EQ(deflate(&z, Z_FINISH), Z_STREAM_END);
    gz.resize(z.total_out);
    deflateEnd(&z);
    auto r = importDocumentFromMemory(gz, "drawing.svgz");
    ASSERT_TRUE(r) << r.status().toString();
    EXPECT_EQ(commandsWithTag(r->list, CommandTag::kFillPath).size(), 1u);
}

TEST(SvgFrontEnd, MalformedInputIsAParseError) {
    for (const std::string& text : {std::string("<svg xmlns=\"http://www.w3.org/2000/svg\"><rect>"),
                                    std::string("<html xmlns=\"http://www.w3.org/1999/xhtml\"/>"),
                                    std::string("<svg><rect/></svg>")}) {
        const auto r = importText(text);
        ASSERT_FALSE(r) << text;
        EXPECT_EQ(r.status().code(), ErrorCode::kParse) << text;
    }
}

TEST(SvgFrontEnd, EntityExpansionBombFailsFast) {
    std::string doctype = "<!DOCTYPE svg [<!ENTITY a0 \"aaaaaaaaaa\">";
    for (int i = 1; i < 12; ++i)
        doctype += "<!ENTITY a" + std::to_string(i) + " \"" +
                   std::string("&a" + std::to_string(i - 1) + ";") + std::string(9, ' ') + "&a" +
                   std::to_string(i - 1) + ";&a" + std::to_string(i - 1) + ";&a" +
                   std::to_string(i - 1) + ";&a" + std::to_string(i - 1) + ";&a" +
                   std::to_string(i - 1) + ";&a" + std::to_string(i - 1) + ";&a" +
                   std::to_string(i - 1) + ";&a" + std::to_string(i - 1) + ";&a" +
                   std::to_string(i - 1) + ";\">";
    doctype += "]>";
    const auto r = importText(doctype + svg("<desc>&a11;</desc>"));
    ASSERT_FALSE(r);
    EXPECT_EQ(r.status().code(), ErrorCode::kParse);
}

TEST(SvgFrontEnd, ExternalEntitiesAreNeverLoaded) {
    // XXE: a SYSTEM entity naming a local file must not bring the file into the document (the
    // daemon imports SVG that clients send).
    const std::string css = ::testing::TempDir() + "tessera_xxe.css";
    std::FILE* f = std::fopen(css.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("rect { fill: #00ff00 }", f);
    std::fclose(f);
    const std::string text = "<?xml version=\"1.0\"?><!DOCTYPE svg [<!ENTITY css SYSTEM \"file://" +
                             css + "\">]>" +
                             svg("<style>&css;</style><rect width=\"10\" height=\"10\"/>");
    const auto r = importText(text);
    if (r) {
        const auto fills = commandsWithTag(r->list, CommandTag::kFillPath);
        ASSERT_EQ(fills.size(), 1u);
        EXPECT_EQ(paintColor(r->list, fills[0].paint), (std::vector<float>{0, 0, 0}));
    } else {
        EXPECT_EQ(r.status().code(), ErrorCode::kParse);
    }
    std::remove(css.c_str());
}

TEST(SvgFrontEnd, CoordinatesPastFloatRangeLeaveOnlyTheirShapeOut) {
    const ImportResult r =
        importOrFail(svg("<rect width=\"1e39\" height=\"5\"/><path d=\"M 0 0 L 1e300 5 L 0 5 Z\"/>"
                         "<rect width=\"5\" height=\"5\" transform=\"scale(1e30) scale(1e30)\"/>"
                         "<rect width=\"5\" height=\"5\" fill=\"#00ff00\"/>"),
                     "svg");
    const auto fills = commandsWithTag(r.list, CommandTag::kFillPath);
    ASSERT_EQ(fills.size(), 1u);
    EXPECT_EQ(paintColor(r.list, fills[0].paint), (std::vector<float>{0, 1, 0}));
    // The rect's size is refused with the shape's other attributes; the path's points are
    // checked once parsed, and warned about.
    EXPECT_EQ(test::warningCount(r, "svg: coordinates out of range (shape not drawn)"), 1u);
}

// --- limits at limit + 1 ----------------------------------------------------------------------

TEST(SvgLimits, FileSize) {
    const std::string text = svg("<rect width=\"5\" height=\"5\"/>");
    ImportOptions options;
    options.svg.maxFileBytes = text.size();
    EXPECT_TRUE(importText(text, options));
    options.svg.maxFileBytes = text.size() - 1;
    const auto r = importText(text, options);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.status().code(), ErrorCode::kLimitExceeded);
    EXPECT_NE(r.status().message().find("maxFileBytes"), std::string::npos);
}

TEST(SvgLimits, FileSizeOnceInflated) {
    // A .svgz small on the wire is held to maxFileBytes once inflated.
    const std::string text = svg("<rect width=\"5\" height=\"5\"/>" + std::string(4000, ' '));
    std::vector<uint8_t> gz(text.size() + 64);
    z_stream z{};
    ASSERT_EQ(deflateInit2(&z, 9, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY), Z_OK);
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(text.data()));
    z.avail_in = uInt(text.size());
    z.next_out = gz.data();
    z.avail_out = uInt(gz.size());
    ASSERT_EQ(deflate(&z, Z_FINISH), Z_STREAM_END);
    gz.resize(z.total_out);
    deflateEnd(&z);
    ImportOptions options;
    options.svg.maxFileBytes = text.size();
    EXPECT_TRUE(importDocumentFromMemory(gz, "drawing.svgz", options));
    options.svg.maxFileBytes = text.size() - 1;
    const auto r = importDocumentFromMemory(gz, "drawing.svgz", options);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.status().code(), ErrorCode::kLimitExceeded);
    EXPECT_NE(r.status().message().find("inflated"), std::string::npos);
}

TEST(SvgLimits, ElementCount) {
    std::string body;
    for (int i = 0; i < 9; ++i)
        body += "<rect width=\"1\" height=\"1\"/>";
    ImportOptions options;
    options.svg.maxElements = 10; // the svg and nine rects
    EXPECT_TRUE(importText(svg(body), options));
    const auto r = importText(svg(body + "<g/>"), options);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.status().code(), ErrorCode::kLimitExceeded);
    EXPECT_NE(r.status().message().find("maxElements"), std::string::npos);
}

TEST(SvgLimits, NestingDepth) {
    const auto nested = [](int depth) {
        std::string open, close;
        for (int i = 1; i < depth; ++i) {
            open += "<g>";
            close += "</g>";
        }
        return svg(open + close);
    };
    ImportOptions options;
    options.svg.maxNestingDepth = 20;
    EXPECT_TRUE(importText(nested(20), options));
    const auto r = importText(nested(21), options);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.status().code(), ErrorCode::kLimitExceeded);
    EXPECT_NE(r.status().message().find("maxNestingDepth"), std::string::npos);
}

TEST(SvgLimits, DrawDepth) {
    // The svg, 19 groups and a rect are 21 elements open at once while drawing.
    std::string open, close;
    for (int i = 0; i < 19; ++i) {
        open += "<g>";
        close += "</g>";
    }
    const std::string text = svg(open + "<rect width=\"1\" height=\"1\"/>" + close);
    ImportOptions options;
    options.svg.maxDrawDepth = 21;
    const auto ok = importText(text, options);
    ASSERT_TRUE(ok) << ok.status().toString();
    EXPECT_EQ(commandsWithTag(ok->list, CommandTag::kFillPath).size(), 1u);
    options.svg.maxDrawDepth = 20;
    const auto r = importText(text, options);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.status().code(), ErrorCode::kLimitExceeded);
    EXPECT_NE(r.status().message().find("maxDrawDepth"), std::string::npos);
}

TEST(SvgLimits, DrawnObjectsStopAtTheDisplayListsCommandLimit) {
    std::string rects;
    for (int i = 0; i < 5; ++i)
        rects += "<rect width=\"1\" height=\"1\"/>";
    ImportOptions options;
    options.limits.maxCommands = 5;
    EXPECT_TRUE(importText(svg(rects), options));
    const auto r = importText(svg(rects + "<circle r=\"1\"/>"), options);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.status().code(), ErrorCode::kLimitExceeded);
    EXPECT_NE(r.status().message().find("maxCommands"), std::string::npos);
}

TEST(SvgLimits, UseExpansionsStopABillionLaughs) {
    // Each level uses the previous one ten times: 10^9 rects if nothing stopped it.
    std::string defs = "<rect id=\"l0\" width=\"1\" height=\"1\"/>";
    for (int i = 1; i <= 9; ++i) {
        defs += "<g id=\"l" + std::to_string(i) + "\">";
        for (int k = 0; k < 10; ++k)
            defs += "<use href=\"#l" + std::to_string(i - 1) + "\"/>";
        defs += "</g>";
    }
    const auto r = importText(svg("<defs>" + defs + "</defs><use href=\"#l9\"/>"));
    ASSERT_FALSE(r);
    EXPECT_EQ(r.status().code(), ErrorCode::kLimitExceeded);
    EXPECT_NE(r.status().message().find("maxUseExpansions"), std::string::npos);
    // At the limit: two levels of ten uses draw 100 rects through 110 expansions.
    ImportOptions options;
    options.svg.maxUseExpansions = 111;
    std::string two = "<defs><rect id=\"l0\" width=\"1\" height=\"1\"/><g id=\"l1\">";
    for (int k = 0; k < 10; ++k)
        two += "<use href=\"#l0\"/>";
    two += "</g><g id=\"l2\">";
    for (int k = 0; k < 10; ++k)
        two += "<use href=\"#l1\"/>";
    two += "</g></defs><use href=\"#l2\"/>";
    const auto ok = importText(svg(two), options);
    ASSERT_TRUE(ok) << ok.status().toString();
    EXPECT_EQ(commandsWithTag(ok->list, CommandTag::kFillPath).size(), 100u);
    options.svg.maxUseExpansions = 110;
    EXPECT_FALSE(importText(svg(two), options));
}

TEST(SvgLimits, BoundingBoxWalksStopABillionLaughs) {
    // The bomb drawn under a clip in objectBoundingBox units, or with a context paint, needs
    // the box of all it draws: finding it walks 10^9 elements unless the budget stops it.
    std::string defs = "<rect id=\"l0\" width=\"1\" height=\"1\"/>";
    for (int i = 1; i <= 9; ++i) {
        defs += "<g id=\"l" + std::to_string(i) + "\">";
        for (int k = 0; k < 10; ++k)
            defs += "<use href=\"#l" + std::to_string(i - 1) + "\"/>";
        defs += "</g>";
    }
    defs += "<clipPath id=\"c\" clipPathUnits=\"objectBoundingBox\"><rect width=\"1\" "
            "height=\"1\"/></clipPath>";
    const auto start = std::chrono::steady_clock::now();
    const auto r = importText(
        svg("<defs>" + defs + "</defs><g clip-path=\"url(#c)\"><use href=\"#l9\"/></g>"));
    ASSERT_FALSE(r);
    EXPECT_EQ(r.status().code(), ErrorCode::kLimitExceeded);
    EXPECT_NE(r.status().message().find("bounding boxes"), std::string::npos)
        << r.status().toString();
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
    // At the limit: the box of 10 rects through one use and a g walks 12 elements.
    ImportOptions options;
    const std::string small =
        "<defs><g id=\"g\">" +
        [] {
            std::string rects;
            for (int k = 0; k < 10; ++k)
                rects += "<rect width=\"1\" height=\"1\"/>";
            return rects;
        }() +
        "</g><clipPath id=\"c\" clipPathUnits=\"objectBoundingBox\"><rect width=\"1\" "
        "height=\"1\"/></clipPath></defs><g clip-path=\"url(#c)\"><use href=\"#g\"/></g>";
    options.svg.maxUseExpansions = 12;
    ASSERT_TRUE(importText(svg(small), options));
    options.svg.maxUseExpansions = 11;
    const auto over = importText(svg(small), options);
    ASSERT_FALSE(over);
    EXPECT_NE(over.status().message().find("bounding boxes"), std::string::npos);
}

TEST(SvgLimits, ReferenceDepth) {
    const auto chain = [](int n) {
        std::string defs = "<rect id=\"u0\" width=\"1\" height=\"1\"/>";
        for (int i = 1; i < n; ++i)
            defs +=
                "<use id=\"u" + std::to_string(i) + "\" href=\"#u" + std::to_string(i - 1) + "\"/>";
        return svg("<defs>" + defs + "</defs><use href=\"#u" + std::to_string(n - 1) + "\"/>");
    };
    ImportOptions options;
    options.svg.maxReferenceDepth = 8;
    const auto ok = importText(chain(8), options);
    ASSERT_TRUE(ok) << ok.status().toString();
    EXPECT_EQ(commandsWithTag(ok->list, CommandTag::kFillPath).size(), 1u);
    const auto r = importText(chain(9), options);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.status().code(), ErrorCode::kLimitExceeded);
    EXPECT_NE(r.status().message().find("maxReferenceDepth"), std::string::npos);
}

} // namespace
} // namespace tessera::import
