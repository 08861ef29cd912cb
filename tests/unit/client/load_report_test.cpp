#include "tessera/load/load_options.h"
#include "tessera/load/load_report.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sstream>

namespace tessera::load {
namespace {

TEST(PercentileTest, NearestRank) {
    std::vector<double> samples;
    for (int i = 100; i >= 1; --i)
        samples.push_back(i);
    EXPECT_EQ(percentile(samples, 50), 50);
    EXPECT_EQ(percentile(samples, 90), 90);
    EXPECT_EQ(percentile(samples, 99), 99);
    EXPECT_EQ(percentile(samples, 100), 100);
    EXPECT_EQ(percentile({7}, 99), 7);
    EXPECT_EQ(percentile({}, 50), 0);
    EXPECT_EQ(percentile({1, 2, 3, 4}, 50), 2);
    const LatencyStats stats = summarize({3, 1, 2, 10});
    EXPECT_EQ(stats.p50, 2);
    EXPECT_EQ(stats.p90, 10);
    EXPECT_EQ(stats.max, 10);
}

TEST(MixTest, ParsesAndNormalises) {
    auto mix = parseMix("interactive=0.8,batch=0.2");
    ASSERT_TRUE(mix.isOk());
    EXPECT_DOUBLE_EQ(mix->interactive, 0.8);
    EXPECT_DOUBLE_EQ(mix->batch, 0.2);
    auto weights = parseMix("interactive=3,batch=1");
    ASSERT_TRUE(weights.isOk());
    EXPECT_DOUBLE_EQ(weights->batch, 0.25);
    auto one = parseMix("batch=0.3");
    ASSERT_TRUE(one.isOk());
    EXPECT_DOUBLE_EQ(one->interactive, 0.7);
    EXPECT_EQ(parseMix("preview=1").status().code(), ErrorCode::kInvalidArgument);
    EXPECT_EQ(parseMix("batch=-1").status().code(), ErrorCode::kInvalidArgument);
    EXPECT_EQ(parseMix("batch=x").status().code(), ErrorCode::kInvalidArgument);
    EXPECT_EQ(parseMix("batch=1,batch=1").status().code(), ErrorCode::kInvalidArgument);
    EXPECT_EQ(parseMix("interactive=0,batch=0").status().code(), ErrorCode::kInvalidArgument);
}

TEST(LoadCommandLineTest, ParsesOptions) {
    const std::vector<std::string> args = {"tessera-load",  "--server",
                                           "unix:/s",       "--scene",
                                           "a.json",        "b.pdf",
                                           "--concurrency", "4",
                                           "--duration",    "2",
                                           "--rate",        "50",
                                           "--mix",         "interactive=0.5,batch=0.5",
                                           "--json",        "out.json"};
    std::ostringstream out;
    auto parsed = parseLoadCommandLine(args, out);
    ASSERT_TRUE(parsed.isOk()) << parsed.status().toString();
    ASSERT_TRUE(parsed->has_value());
    const LoadOptions& o = **parsed;
    EXPECT_EQ(o.scenes.size(), 2u);
    EXPECT_EQ(o.concurrency, 4u);
    EXPECT_EQ(o.rate, 50);
    EXPECT_DOUBLE_EQ(o.mix.batch, 0.5);
    EXPECT_EQ(o.jsonPath, "out.json");
    const std::vector<std::string> bad = {"tessera-load",  "--server", "unix:/s", "--scene", "a",
                                          "--concurrency", "0"};
    EXPECT_EQ(parseLoadCommandLine(bad, out).status().code(), ErrorCode::kInvalidArgument);
}

TEST(LoadReportTest, JsonHasTheReportedFields) {
    LoadReport report;
    report.server = "unix:/s";
    report.mode = "closed";
    report.durationS = 2;
    report.jobs = 4;
    report.errors = 1;
    report.busy = 3;
    report.interactive = {3, {1, 2, 3}, {10, 20, 30}};
    report.batch = {1, {5}, {50}};
    const auto json = nlohmann::json::parse(toJson(report));
    EXPECT_EQ(json["jobs"], 4);
    EXPECT_EQ(json["errors"], 1);
    EXPECT_EQ(json["busy"], 3);
    EXPECT_DOUBLE_EQ(json["throughput"].get<double>(), 2.0);
    for (const char* cls : {"interactive", "batch"})
        for (const char* metric : {"first_tile_ms", "job_ms"})
            for (const char* stat : {"p50", "p90", "p99", "max"})
                EXPECT_TRUE(json[cls][metric].contains(stat))
                    << cls << "." << metric << "." << stat;
    EXPECT_EQ(json["interactive"]["job_ms"]["p50"], 20);
    EXPECT_EQ(json["interactive"]["job_ms"]["max"], 30);
    EXPECT_EQ(json["batch"]["first_tile_ms"]["p99"], 5);
    std::ostringstream summary;
    printSummary(report, summary);
    EXPECT_NE(summary.str().find("throughput 2.00 jobs/s"), std::string::npos);
    EXPECT_NE(summary.str().find("busy 3"), std::string::npos);
}

} // namespace
} // namespace tessera::load
