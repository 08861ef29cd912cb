#include "case_discovery.h"
#include "conformance_run.h"
#include "expectation_tables.h"
#include "reference_judging.h"
#include "reference_renders.h"
#include "runner_options.h"
#include "subprocess.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>

namespace tessera::conformance {
namespace {

TEST(Glob, StarCrossesSlashes) {
    EXPECT_TRUE(globMatches("shapes/*", "shapes/rect/simple-case"));
    EXPECT_TRUE(globMatches("painting/stroke-*", "painting/stroke-linecap/butt"));
    EXPECT_FALSE(globMatches("painting/stroke-*", "painting/stroke/simple"));
    EXPECT_TRUE(globMatches("pdfium/bug_1338", "pdfium/bug_1338"));
}

TEST(ToleranceTable, FirstMatchingRowWins) {
    auto table = ToleranceTable::parse("# header\n"
                                       "resvg/shapes/*\t8\t100\tnote with spaces\n"
                                       "*  24  0.5%  default\n",
                                       "t");
    ASSERT_TRUE(table) << table.status().toString();
    auto rect = table->lookup("resvg/shapes/rect/x");
    ASSERT_TRUE(rect);
    EXPECT_EQ(rect->maxDelta, 8u);
    EXPECT_EQ(rect->pixelBudget(90000), 100u);
    auto other = table->lookup("pdfium/bug_1338");
    ASSERT_TRUE(other);
    EXPECT_EQ(other->maxDelta, 24u);
    EXPECT_EQ(other->pixelBudget(90000), 450u); // 0.5% of 300 × 300
}

TEST(ToleranceTable, RejectsBadRowsWithTheirLine) {
    auto badDelta = ToleranceTable::parse("\n*\t256\t0\tx\n", "tol.tsv");
    ASSERT_FALSE(badDelta);
    EXPECT_EQ(badDelta.status().code(), ErrorCode::kParse);
    EXPECT_NE(badDelta.status().message().find("tol.tsv:2"), std::string::npos);
    EXPECT_FALSE(ToleranceTable::parse("*\t24\t101%\tx\n", "t"));
    EXPECT_FALSE(ToleranceTable::parse("*\t24\t-1\tx\n", "t"));
    EXPECT_FALSE(ToleranceTable::parse("*\t24\n", "t"));
}

TEST(ToleranceTable, NoMatchingRowIsAnError) {
    auto table = ToleranceTable::parse("resvg/*\t24\t0\tx\n", "t");
    ASSERT_TRUE(table);
    EXPECT_EQ(table->lookup("pdfium/x").status().code(), ErrorCode::kNotFound);
}

TEST(KnownFailures, EveryEntryNeedsAReasonAndAppearsOnce) {
    auto list = KnownFailures::parse("resvg/a/b/c\tMuPDF SVG reader drops <clipPath>\n", "k");
    ASSERT_TRUE(list);
    ASSERT_NE(list->reason("resvg/a/b/c"), nullptr);
    EXPECT_EQ(*list->reason("resvg/a/b/c"), "MuPDF SVG reader drops <clipPath>");
    EXPECT_EQ(list->reason("resvg/a/b/d"), nullptr);
    EXPECT_FALSE(KnownFailures::parse("resvg/a/b/c\n", "k"));
    EXPECT_FALSE(KnownFailures::parse("x\tone\nx\ttwo\n", "k"));
}

TEST(Classify, KnownFailuresAndUnexpectedPasses) {
    EXPECT_EQ(classify(Verdict::kPass, false), Outcome::kPassed);
    EXPECT_EQ(classify(Verdict::kPass, true), Outcome::kUnexpectedPass);
    EXPECT_EQ(classify(Verdict::kFail, false), Outcome::kFailed);
    EXPECT_EQ(classify(Verdict::kFail, true), Outcome::kKnownFailure);
    EXPECT_EQ(classify(Verdict::kExcluded, true), Outcome::kExcluded);
}

TEST(Classify, StrictTurnsUnexpectedPassesIntoFailures) {
    RunSummary lenient, strict;
    for (Outcome o :
         {Outcome::kPassed, Outcome::kKnownFailure, Outcome::kExcluded, Outcome::kUnexpectedPass}) {
        countOutcome(o, false, lenient);
        countOutcome(o, true, strict);
    }
    EXPECT_EQ(lenient.passed, 2u);
    EXPECT_EQ(lenient.failed, 0u);
    EXPECT_EQ(lenient.skipped, 2u);
    EXPECT_EQ(strict.passed, 1u);
    EXPECT_EQ(strict.failed, 1u);
}

TEST(RunnerOptions, IncludeTakesGlobsUntilTheNextFlag) {
    auto config = parseRunnerOptions(
        {"--suite", "resvg", "--include", "shapes/*", "structure/*", "--jobs", "2", "--strict"});
    ASSERT_TRUE(config) << config.status().toString();
    EXPECT_EQ(config->suite, Suite::kResvg);
    EXPECT_EQ(config->includes, (std::vector<std::string>{"shapes/*", "structure/*"}));
    EXPECT_EQ(config->jobs, 2u);
    EXPECT_TRUE(config->strict);
    EXPECT_FALSE(config->tolerancesPath.empty()); // the build's default table
}

TEST(RunnerOptions, RejectsMissingSuiteAndUnknownFlags) {
    EXPECT_FALSE(parseRunnerOptions({"--include", "x"}));
    EXPECT_FALSE(parseRunnerOptions({"--suite", "svg"}));
    EXPECT_FALSE(parseRunnerOptions({"--suite", "resvg", "--frobnicate", "1"}));
    EXPECT_FALSE(parseRunnerOptions({"--suite", "resvg", "--include"}));
    EXPECT_FALSE(parseRunnerOptions({"--suite", "resvg", "--jobs", "0"}));
}

TEST(Discovery, AnIncludeThatMatchesNothingIsAnError) {
    auto cases = discoverCases(Suite::kResvg, TESSERA_TEST_CORPUS, {"no-such-area/*"});
    ASSERT_FALSE(cases);
    EXPECT_EQ(cases.status().code(), ErrorCode::kNotFound);
}

TEST(Discovery, ResvgCasesHaveTheirPngAndPdfiumGapsAreExcluded) {
    auto resvg = discoverCases(Suite::kResvg, TESSERA_TEST_CORPUS, {"shapes/rect/*"});
    ASSERT_TRUE(resvg) << resvg.status().toString();
    ASSERT_FALSE(resvg->empty());
    EXPECT_TRUE(resvg->front().id.starts_with("resvg/shapes/rect/"));
    EXPECT_TRUE(resvg->front().expectedPath.ends_with(".png"));
    // long_dashed_line is indexed in FEATURES.tsv but its PDF is not in the corpus copy.
    auto pdfium = discoverCases(Suite::kPdfium, TESSERA_TEST_CORPUS, {"long_dashed_line"});
    ASSERT_TRUE(pdfium) << pdfium.status().toString();
    ASSERT_EQ(pdfium->size(), 1u);
    EXPECT_FALSE(pdfium->front().excludedReason.empty());
}

TEST(Discovery, PdfjsCasesAreThePdfsAndAbsentFilesAreExcluded) {
    auto cases =
        discoverCases(Suite::kPdfjs, TESSERA_TEST_CORPUS, {"knockout_nested", "pdfjs/TAMReview"});
    ASSERT_TRUE(cases) << cases.status().toString();
    ASSERT_EQ(cases->size(), 2u);
    EXPECT_EQ((*cases)[0].id, "pdfjs/TAMReview"); // in FEATURES.tsv, not in the corpus copy
    EXPECT_FALSE((*cases)[0].excludedReason.empty());
    EXPECT_EQ((*cases)[1].id, "pdfjs/knockout_nested");
    EXPECT_TRUE((*cases)[1].documentPath.ends_with("pdfjs/pdfs/knockout_nested.pdf"));
    EXPECT_TRUE((*cases)[1].expectedPath.empty()); // judged by reference renders
    EXPECT_TRUE((*cases)[1].excludedReason.empty());
}

TEST(Discovery, PdfDifferencesCasesAreThePdfsOneFolderDownJudgedByReferences) {
    auto cases =
        discoverCases(Suite::kPdfDifferences, TESSERA_TEST_CORPUS, {"ColorBurn-ColorDodge/*"});
    ASSERT_TRUE(cases) << cases.status().toString();
    ASSERT_EQ(cases->size(), 2u);
    EXPECT_EQ((*cases)[0].id, "pdf-differences/ColorBurn-ColorDodge/ColorBurn");
    EXPECT_EQ((*cases)[1].id, "pdf-differences/ColorBurn-ColorDodge/ColorDodge");
    EXPECT_TRUE((*cases)[0].documentPath.ends_with("ColorBurn-ColorDodge/ColorBurn.pdf"));
    EXPECT_TRUE((*cases)[0].expectedPath.empty()); // the screenshots are no pixel references
    EXPECT_TRUE(judgedByReferences(Suite::kPdfDifferences));
    EXPECT_FALSE(judgedByReferences(Suite::kPdfium));
    EXPECT_FALSE(parseRunnerOptions({"--suite", "pdf-differences", "--against", "cpu"}));
}

TEST(RunnerOptions, PdfjsTakesAReferenceCacheAndNoReferenceBackend) {
    auto config = parseRunnerOptions({"--suite", "pdfjs", "--reference-cache", "/tmp/refs"});
    ASSERT_TRUE(config) << config.status().toString();
    EXPECT_EQ(config->suite, Suite::kPdfjs);
    EXPECT_EQ(config->referenceCacheDir, "/tmp/refs");
    // --against cpu takes its size from the expected image, which pdfjs cases lack.
    EXPECT_FALSE(parseRunnerOptions({"--suite", "pdfjs", "--against", "cpu"}));
}

/// `over` of 10000 pixels over the threshold, the largest delta `maxDelta`.
test::DiffStats diffStats(uint64_t over, uint32_t maxDelta = 200) {
    test::DiffStats stats;
    stats.pixels = 10000;
    stats.pixelsOver = over;
    stats.maxDelta = over == 0 ? 10 : maxDelta;
    return stats;
}

/// max delta 24, at most 1% (100 of 10000 pixels) over it.
Tolerance onePercent() {
    Tolerance tolerance;
    tolerance.maxDelta = 24;
    tolerance.budget = 1;
    tolerance.budgetIsPercent = true;
    return tolerance;
}

TEST(ReferenceJudging, AgreeingReferencesAndOursMatchingOneOfThemPass) {
    const ReferenceJudgement gs =
        judgeAgainstReferences({diffStats(50), diffStats(30), diffStats(150)}, onePercent());
    EXPECT_EQ(gs.verdict, Verdict::kPass);
    EXPECT_EQ(gs.match, ReferenceMatch::kGs);
    const ReferenceJudgement mutool =
        judgeAgainstReferences({diffStats(100), diffStats(101), diffStats(0)}, onePercent());
    EXPECT_EQ(mutool.verdict, Verdict::kPass);
    EXPECT_EQ(mutool.match, ReferenceMatch::kMutool);
    const ReferenceJudgement both =
        judgeAgainstReferences({diffStats(0), diffStats(1), diffStats(2)}, onePercent());
    EXPECT_EQ(both.verdict, Verdict::kPass);
    EXPECT_EQ(both.match, ReferenceMatch::kBoth);
}

TEST(ReferenceJudging, AgreeingReferencesAndOursMatchingNeitherFail) {
    const ReferenceJudgement j =
        judgeAgainstReferences({diffStats(10), diffStats(101), diffStats(500)}, onePercent());
    EXPECT_EQ(j.verdict, Verdict::kFail);
    EXPECT_EQ(j.match, ReferenceMatch::kNeither);
}

TEST(ReferenceJudging, DisagreeingReferencesJudgeNothing) {
    // Ours matches gs exactly, but gs and mutool are 101 px apart: no verdict either way.
    const ReferenceJudgement j =
        judgeAgainstReferences({diffStats(101), diffStats(0), diffStats(101)}, onePercent());
    EXPECT_EQ(j.verdict, Verdict::kReferencesDisagree);
    EXPECT_EQ(classify(j.verdict, false), Outcome::kReferencesDisagree);
    EXPECT_EQ(classify(j.verdict, true), Outcome::kReferencesDisagree); // listed or not
    RunSummary summary;
    countOutcome(Outcome::kReferencesDisagree, true, summary);
    EXPECT_EQ(summary.skipped, 1u);
    EXPECT_EQ(summary.referencesDisagree, 1u);
    EXPECT_EQ(summary.failed, 0u);
}

TEST(ReferenceJudging, AMaxDeltaWithinTheToleranceAgreesWhateverTheCount) {
    test::DiffStats close = diffStats(0);
    close.maxDelta = 24;
    EXPECT_TRUE(agreeWithin(close, onePercent()));
    EXPECT_FALSE(agreeWithin(diffStats(101, 25), onePercent()));
}

TEST(ReferenceJudging, TheReasonGivesTheThreeShares) {
    const PairwiseDiffs diffs{diffStats(310), diffStats(20), diffStats(290)};
    EXPECT_EQ(describePairwise(diffs, true),
              "gs vs mutool 3.10% over; ours vs gs 0.20%, ours vs mutool 2.90%");
    EXPECT_EQ(describePairwise(diffs, false), "gs vs mutool 3.10% over");
}

TEST(ReferenceJudging, GsIsFittedToMutoolsSizeFromTheTopLeft) {
    render::RgbaImage gs(2, 2);
    for (uint32_t i = 0; i < 4; ++i)
        gs.data()[i * 4] = uint8_t(10 * (i + 1)); // red 10, 20 / 30, 40
    const render::RgbaImage wider = fitToReferenceSize(gs, 3, 1);
    ASSERT_EQ(wider.width(), 3u);
    ASSERT_EQ(wider.height(), 1u);
    EXPECT_EQ(wider.pixel(0, 0)[0], 10);
    EXPECT_EQ(wider.pixel(1, 0)[0], 20);
    EXPECT_EQ(wider.pixel(2, 0)[0], 20); // the last column repeated
    const render::RgbaImage taller = fitToReferenceSize(gs, 1, 3);
    EXPECT_EQ(taller.pixel(0, 2)[0], 30); // the last row repeated
}

TEST(Subprocess, FindsProgramsOnPath) {
    EXPECT_FALSE(findOnPath("sh").empty());
    EXPECT_TRUE(findOnPath("tessera-no-such-program").empty());
    const std::string log = ::testing::TempDir() + "subprocess-test.log";
    auto rc = runProcess({"sh", "-c", "echo one; echo two >&2; exit 3"}, log);
    ASSERT_TRUE(rc) << rc.status().toString();
    EXPECT_EQ(*rc, 3);
    EXPECT_EQ(lastLine(readLog(log)), "two");
    EXPECT_FALSE(runProcess({"tessera-no-such-program"}, log));
}

TEST(ReferenceRenders, ASecondRenderComesFromTheCacheUnlessTheVersionChanged) {
    namespace fs = std::filesystem;
    const fs::path cache = fs::path(::testing::TempDir()) / "tessera-reference-cache-test";
    fs::remove_all(cache);
    auto renders = ReferenceRenders::open(cache.string());
    ASSERT_TRUE(renders) << renders.status().toString();
    if (!renders->missingTools().empty())
        GTEST_SKIP() << "reference renderer missing: " << renders->missingTools();
    const std::string pdf = std::string(TESSERA_TEST_CORPUS) + "/pdfjs/pdfs/knockout_nested.pdf";
    for (ReferenceTool tool : {ReferenceTool::kGs, ReferenceTool::kMutool}) {
        const ReferenceRender first = renders->render(tool, pdf, "case");
        ASSERT_TRUE(first.error.empty()) << first.error;
        EXPECT_FALSE(first.cached);
        EXPECT_TRUE(fs::is_regular_file(first.path));
        const ReferenceRender second = renders->render(tool, pdf, "case");
        EXPECT_TRUE(second.cached);
        EXPECT_EQ(second.path, first.path);
        // Another tool version (the sidecar disagrees): rendered again.
        std::ofstream(cache / ("case." + std::string(referenceToolName(tool)) + ".version"))
            << "0.0\n";
        EXPECT_FALSE(renders->render(tool, pdf, "case").cached);
    }
    const ReferenceRender missing = renders->render(ReferenceTool::kGs, "/no/such.pdf", "none");
    EXPECT_FALSE(missing.error.empty());
    EXPECT_TRUE(missing.path.empty());
    fs::remove_all(cache);
}

} // namespace
} // namespace tessera::conformance
