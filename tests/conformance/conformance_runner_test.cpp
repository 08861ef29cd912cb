#include "case_discovery.h"
#include "conformance_run.h"
#include "expectation_tables.h"
#include "runner_options.h"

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
    for (Outcome o : {Outcome::kPassed, Outcome::kKnownFailure, Outcome::kExcluded,
                      Outcome::kUnexpectedPass}) {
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
    auto config = parseRunnerOptions({"--suite", "resvg", "--include", "shapes/*", "structure/*",
                                      "--jobs", "2", "--strict"});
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

} // namespace
} // namespace tessera::conformance
