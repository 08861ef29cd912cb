// SVG input that MuPDF 1.21 alone would never finish: malformed polyline points, <use> trees
// that grow exponentially. The importer must end each quickly with a result or a clear error.
#include "svg_repair.h"
#include "test_pdf.h"

#include <chrono>
#include <gtest/gtest.h>
#include <string>

namespace tessera::import {
namespace {

using dl::CommandTag;
using test::bytesOf;
using test::commandsWithTag;

std::string repaired(const std::string& svg) {
    const auto out = repairSvgPoints(bytesOf(svg));
    return out ? std::string(out->begin(), out->end()) : svg;
}

TEST(SvgRepair, ValidPointsAreLeftAlone) {
    for (const char* svg :
         {R"(<polyline points="1,2 3,4"/>)", R"(<polygon points=' 1e2-3.5 .5+4 '/>)",
          R"(<path d="M0 0"/>)", R"(<x xpoints="a b"/>)"})
        EXPECT_FALSE(repairSvgPoints(bytesOf(svg))) << svg;
}

TEST(SvgRepair, PointsAreCutBeforeTheFirstBadToken) {
    EXPECT_EQ(repaired(R"(<polyline points="20 40 160 180 30 150 text" fill="none"/>)"),
              R"(<polyline points="20 40 160 180 30 150" fill="none"/>)");
    EXPECT_EQ(repaired("<polygon points = '1 2,3 4 - 5 6'/><polyline\npoints=\"7 8 #\"/>"),
              "<polygon points = '1 2,3 4'/><polyline\npoints=\"7 8\"/>");
    EXPECT_EQ(repaired(R"(<polyline points="1 2&#10;3 4"/>)"), R"(<polyline points="1 2"/>)");
    EXPECT_EQ(repaired(R"(<polyline points="x"/>)"), R"(<polyline points=""/>)");
}

TEST(SvgRepair, UnterminatedValueIsLeftToTheParser) {
    EXPECT_FALSE(repairSvgPoints(bytesOf(R"(<polyline points="1 2 x)")));
}

TEST(ImporterSvgHostile, PolylineStopsAtInvalidData) {
    const auto r = importDocumentFromMemory(
        bytesOf(R"(<svg xmlns="http://www.w3.org/2000/svg" width="200" height="200">
                   <polyline points="20 40 160 180 30 150 text" fill="none" stroke="green"/>
                   </svg>)"),
        "image/svg+xml");
    ASSERT_TRUE(r) << r.status().toString();
    const auto strokes = commandsWithTag(r->list, CommandTag::kStrokePath);
    ASSERT_EQ(strokes.size(), 1u);
    EXPECT_EQ(r->list.points(r->list.path(strokes[0].path)).size(), 3u);
}

TEST(ImporterSvgHostile, AnArcToAPointPastFloatsRangeIsNotUndefined) {
    // Found by the SVG fuzzer (UBSan: a NaN sweep turned into a segment count): the endpoint
    // is inf as a float, so the arc's construction has no finite numbers. The import must end
    // cleanly, with the list or with a named error.
    const auto r = importDocumentFromMemory(
        bytesOf(R"(<svg xmlns="http://www.w3.org/2000/svg" width="200" height="200">
                   <path d="M 30 49 A 40 30 20 1 1 150401440 4444444444444444444444444444444444444444"
                         stroke="black"/>
                   <path d="M 30 49 A 1e38 1e38 20 1 1 -3e38 3e38" stroke="black"/>
                   </svg>)"),
        "image/svg+xml");
    if (!r) {
        EXPECT_NE(r.status().code(), ErrorCode::kInternal) << r.status().toString();
    }
}

TEST(ImporterSvgHostile, ExponentialUseTreeEndsAtTheCommandLimit) {
    ImportOptions options;
    options.limits.maxCommands = 10'000;
    const auto start = std::chrono::steady_clock::now();
    const auto r = importDocumentFromMemory(
        bytesOf(
            R"(<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink"
                   width="200" height="200"><g id="g1">
                   <use x="1" xlink:href="#g1"/><use y="1" xlink:href="#g1"/>
                   <rect width="10" height="10" fill="green"/></g></svg>)"),
        "svg", options);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (r) {
        EXPECT_LE(r->list.data().commands.size(), 10'000u); // MuPDF stopped the recursion itself
    } else {
        EXPECT_EQ(r.status().code(), ErrorCode::kLimitExceeded) << r.status().toString();
    }
    EXPECT_LT(seconds, 10.0);
}

} // namespace
} // namespace tessera::import
