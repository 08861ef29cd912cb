#include "separation_compare.h"
#include "separation_run.h"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>

namespace tessera::conformance {
namespace {

TEST(SeparationCases, RowsNeedFourFieldsAPageAndUniqueIds) {
    auto cases = parseSeparationCases("# header\n"
                                      "pdfjs/devicen\tpdfjs/pdfs/devicen.pdf\t1\tDeviceN ICCBased\n"
                                      "\n"
                                      "gs/x  gs/x.pdf  2  a note with spaces\n",
                                      "c");
    ASSERT_TRUE(cases) << cases.status().toString();
    ASSERT_EQ(cases->size(), 2u);
    EXPECT_EQ((*cases)[0].document, "pdfjs/pdfs/devicen.pdf");
    EXPECT_EQ((*cases)[1].page, 2u);
    EXPECT_EQ((*cases)[1].note, "a note with spaces");
    EXPECT_FALSE(parseSeparationCases("a\ta.pdf\t1\n", "c"));
    EXPECT_FALSE(parseSeparationCases("a\ta.pdf\t0\tnote\n", "c"));
    EXPECT_FALSE(parseSeparationCases("a\ta.pdf\tx\tnote\n", "c"));
    auto twice = parseSeparationCases("a\ta.pdf\t1\tn\na\tb.pdf\t1\tn\n", "cases.tsv");
    ASSERT_FALSE(twice);
    EXPECT_NE(twice.status().message().find("cases.tsv:2"), std::string::npos);
}

TEST(SeparationCases, TheListIsTheIssuesSet) {
    auto expected = expectedSeparationDocuments(TESSERA_TEST_CORPUS);
    if (!expected) GTEST_SKIP() << "no corpus: " << expected.status().toString();
    auto cases = loadSeparationCases(TESSERA_SEPARATION_CASES);
    ASSERT_TRUE(cases) << cases.status().toString();
    std::vector<std::string> listed;
    for (const SeparationCase& c : *cases)
        listed.push_back(c.document);
    EXPECT_EQ(listed, *expected);
}

TEST(InkNames, UnescapeUndoesSeparationFileName) {
    for (const std::string name : {"Cyan", "PANTONE 485 M", "a/b:c%d", "Gr\xC3\xBCn", "x\\y"}) {
        const std::string file = imageio::separationFileName("gs", name);
        ASSERT_TRUE(file.starts_with("gs(") && file.ends_with(").tif")) << file;
        auto back = unescapeInkName(file.substr(3, file.size() - 8));
        ASSERT_TRUE(back) << back.status().toString();
        EXPECT_EQ(*back, name);
    }
    EXPECT_FALSE(unescapeInkName("bad%4"));
    EXPECT_FALSE(unescapeInkName("bad%zz"));
}

TEST(InkNames, ListsTheInksOfAFolderButNotTheComposite) {
    const auto dir = std::filesystem::temp_directory_path() / "tessera-sep-list-test";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    for (const std::string name : {"Cyan", "PANTONE 485 M", "a/b"})
        std::ofstream(dir / imageio::separationFileName("gs", name)) << "x";
    std::ofstream(dir / "gs.tif") << "x";
    std::ofstream(dir / "other(Cyan).tif") << "x";
    auto inks = listSeparationInks(dir.string(), "gs");
    std::filesystem::remove_all(dir);
    ASSERT_TRUE(inks) << inks.status().toString();
    EXPECT_EQ(*inks, (std::vector<std::string>{"Cyan", "PANTONE 485 M", "a/b"}));
}

TEST(InkNames, SpotOrderComesFromPrintSpotCmyk) {
    const std::string log =
        "%%SeparationColor: \"MuddyCyan\" 100% ink = 32760 3276 3276 0 CMYK\n"
        "noise\n"
        "%%SeparationColor: \"PANTONE 485 M\" 100% ink = 86 30984 32354 30 CMYK\n"
        "%%SeparationColor: \"MuddyCyan\" 100% ink = 1 2 3 4 CMYK\n";
    const auto order = spotOrderFromGsLog(log);
    EXPECT_EQ(order, (std::vector<std::string>{"MuddyCyan", "PANTONE 485 M"}));
    // Inks gs wrote but did not list come after, by name; process inks are dropped.
    EXPECT_EQ(
        orderSpots({"Black", "Cyan", "Magenta", "MuddyCyan", "PANTONE 485 M", "Yellow", "Z", "A"},
                   order),
        (std::vector<std::string>{"MuddyCyan", "PANTONE 485 M", "A", "Z"}));
}

/// A 6×6 NChannel image without spots whose Cyan is `cyan(x, y)` (0..255), and the matching gs
/// plane whose ink is `gsInk(x, y)`.
template <typename F, typename G>
std::pair<render::NChannelImage, imageio::GrayPlane> planes(F cyan, G gsInk) {
    render::NChannelImage image(6, 6, {}, 8);
    imageio::GrayPlane gs{6, 6, std::vector<float>(36)};
    for (uint32_t y = 0; y < 6; ++y)
        for (uint32_t x = 0; x < 6; ++x) {
            image.data()[(y * 6 + x) * image.channels()] = uint8_t(cyan(x, y));
            image.data()[(y * 6 + x) * image.channels() + 4] = 255;
            gs.samples[y * 6 + x] = 1.0f - float(gsInk(x, y)) / 255.0f;
        }
    return {std::move(image), std::move(gs)};
}

TEST(ComparePlane, InkIsOneMinusTheStoredValue) {
    auto [image, gs] =
        planes([](uint32_t, uint32_t) { return 200; }, [](uint32_t, uint32_t) { return 200; });
    const PlaneTarget target;
    const PlaneStats s = comparePlane(image, 0, gs, target);
    EXPECT_EQ(s.ink, "Cyan");
    EXPECT_NEAR(s.meanAbs, 0.0, 1e-3);
    EXPECT_EQ(s.edgePixels, 0u);
    EXPECT_NEAR(s.gsInk, 200.0, 1e-3);
    EXPECT_TRUE(meetsTarget(s, target));
}

TEST(ComparePlane, AnEdgeDifferenceIsAtTheEdgeAFlatOneIsNot) {
    const PlaneTarget target;
    // gs: a hard step at x = 3; Tessera: the same step antialiased (x = 2 half covered).
    auto [edgeImage, edgeGs] =
        planes([](uint32_t x, uint32_t) { return x >= 3   ? 255
                                                 : x == 2 ? 128
                                                          : 0; },
               [](uint32_t x, uint32_t) { return x >= 3 ? 255 : 0; });
    const PlaneStats edge = comparePlane(edgeImage, 0, edgeGs, target);
    EXPECT_EQ(edge.edgePixels, 12u); // columns 2 and 3
    EXPECT_EQ(edge.pixelsOver, 6u);
    EXPECT_EQ(edge.interiorOver, 0u);
    EXPECT_NEAR(edge.interiorMeanAbs, 0.0, 1e-3);
    // A wrong flat color: every pixel interior and over.
    auto [flatImage, flatGs] =
        planes([](uint32_t, uint32_t) { return 100; }, [](uint32_t, uint32_t) { return 150; });
    const PlaneStats flat = comparePlane(flatImage, 0, flatGs, target);
    EXPECT_EQ(flat.edgePixels, 0u);
    EXPECT_EQ(flat.interiorOver, 36u);
    EXPECT_NEAR(flat.meanAbs, 50.0, 1e-3);
    EXPECT_FALSE(meetsTarget(flat, target));
    // A gentle shading (one level a pixel) is interior, not edge.
    auto [rampImage, rampGs] = planes([](uint32_t x, uint32_t) { return 100 + x; },
                                      [](uint32_t x, uint32_t) { return 100 + x; });
    EXPECT_EQ(comparePlane(rampImage, 0, rampGs, target).edgePixels, 0u);
}

TEST(SeparationOptions, FlagsAndDefaults) {
    auto config = parseSeparationOptions(
        {"--include", "pdfjs/*", "ghostscript-examples/spots2", "--jobs", "2", "--strict"});
    ASSERT_TRUE(config) << config.status().toString();
    EXPECT_EQ(config->includes.size(), 2u);
    EXPECT_EQ(config->jobs, 2u);
    EXPECT_TRUE(config->strict);
    EXPECT_FALSE(config->casesPath.empty());
    EXPECT_FALSE(parseSeparationOptions({"--jobs", "0"}));
    EXPECT_FALSE(parseSeparationOptions({"--frobnicate", "1"}));
    EXPECT_FALSE(parseSeparationOptions({"--include"}));
}

} // namespace
} // namespace tessera::conformance
