// formatMetrics: the exposition parses as Prometheus text and carries the snapshot's values,
// with cumulative histogram buckets ending in le="+Inf" equal to _count.

#include "prometheus_text.h"
#include "tessera/server/ops_server.h"

#include <gtest/gtest.h>

namespace tessera::server {
namespace {

using testing::parsePromText;

SchedulerMetricsSnapshot sampleSnapshot() {
    SchedulerMetricsSnapshot s;
    s.jobsAccepted = {7, 2};
    s.jobsRejected[0][uint32_t(RejectReason::kBusy)] = 3;
    s.jobsCompleted[1][uint32_t(JobOutcome::kDeadlineExceeded)] = 1;
    s.tilesRendered[uint32_t(render::BackendKind::kCpu)] = 40;
    s.fallbackJobs = 1;
    s.queuedJobs = {4, 0};
    s.queuedTiles = {12, 0};
    s.workers = 3;
    s.busyWorkers = 2;
    s.accepting = true;
    s.jobLatency[0].buckets[0] = 2;                       // ≤ 1 ms
    s.jobLatency[0].buckets[5] = 3;                       // ≤ 50 ms
    s.jobLatency[0].buckets[kLatencyBucketCount - 1] = 1; // over 60 s
    s.jobLatency[0].count = 6;
    s.jobLatency[0].sumSeconds = 61.5;
    return s;
}

TEST(MetricsFormatTest, ParsesAsPrometheusTextWithHelpAndType) {
    DaemonCounters daemon;
    daemon.connectionsOpen = 2;
    daemon.bytesIn = 1234;
    const auto text = parsePromText(formatMetrics(sampleSnapshot(), daemon));
    EXPECT_TRUE(text.errors.empty()) << text.errors.front();
    ASSERT_TRUE(text.families.count("tessera_jobs_accepted_total"));
    EXPECT_EQ(text.families.at("tessera_jobs_accepted_total").type, "counter");
    EXPECT_EQ(text.families.at("tessera_queue_jobs").type, "gauge");
    EXPECT_EQ(text.families.at("tessera_job_latency_seconds").type, "histogram");
    for (const auto& [name, family] : text.families)
        EXPECT_EQ(name.rfind("tessera_", 0), 0u) << name;
}

TEST(MetricsFormatTest, CarriesEveryCache) {
    SchedulerMetricsSnapshot s = sampleSnapshot();
    s.preparedCache = {11, 3, 2, 4096, 5};
    DaemonCounters d;
    d.listCacheHits = 21, d.listCacheMisses = 4, d.listCacheEvictions = 1;
    d.listCacheBytes = 999, d.listCacheEntries = 3;
    d.bodyCacheHits = 31, d.bodyCacheMisses = 6, d.bodyCacheEvictions = 0;
    d.bodyCacheBytes = 777, d.bodyCacheEntries = 2;
    const auto t = parsePromText(formatMetrics(s, d));
    EXPECT_TRUE(t.errors.empty()) << t.errors.front();
    const auto value = [&](const std::string& name) { return t.value(name, name, {}); };
    EXPECT_EQ(value("tessera_prepared_cache_hits_total"), 11);
    EXPECT_EQ(value("tessera_prepared_cache_misses_total"), 3);
    EXPECT_EQ(value("tessera_prepared_cache_evictions_total"), 2);
    EXPECT_EQ(value("tessera_prepared_cache_bytes"), 4096);
    EXPECT_EQ(value("tessera_prepared_cache_entries"), 5);
    EXPECT_EQ(value("tessera_list_cache_hits_total"), 21);
    EXPECT_EQ(value("tessera_list_cache_evictions_total"), 1);
    EXPECT_EQ(value("tessera_list_cache_bytes"), 999);
    EXPECT_EQ(value("tessera_body_cache_hits_total"), 31);
    EXPECT_EQ(value("tessera_body_cache_misses_total"), 6);
    EXPECT_EQ(value("tessera_body_cache_entries"), 2);
    EXPECT_EQ(t.families.at("tessera_body_cache_hits_total").type, "counter");
    EXPECT_EQ(t.families.at("tessera_body_cache_bytes").type, "gauge");
}

TEST(MetricsFormatTest, CarriesCountersGaugesAndLabels) {
    DaemonCounters daemon;
    daemon.connectionsOpen = 2;
    daemon.bytesIn = 1234;
    daemon.resourceCount = 5;
    const auto t = parsePromText(formatMetrics(sampleSnapshot(), daemon));
    EXPECT_EQ(t.value("tessera_jobs_accepted_total", "tessera_jobs_accepted_total",
                      {{"class", "interactive"}}),
              7);
    EXPECT_EQ(
        t.value("tessera_jobs_accepted_total", "tessera_jobs_accepted_total", {{"class", "batch"}}),
        2);
    EXPECT_EQ(t.value("tessera_jobs_rejected_total", "tessera_jobs_rejected_total",
                      {{"class", "interactive"}, {"reason", "busy"}}),
              3);
    EXPECT_EQ(t.value("tessera_jobs_completed_total", "tessera_jobs_completed_total",
                      {{"class", "batch"}, {"outcome", "deadline_exceeded"}}),
              1);
    EXPECT_EQ(t.value("tessera_tiles_rendered_total", "tessera_tiles_rendered_total",
                      {{"backend", "cpu"}}),
              40);
    EXPECT_EQ(t.value("tessera_queue_tiles", "tessera_queue_tiles", {{"class", "interactive"}}),
              12);
    EXPECT_EQ(t.value("tessera_workers_busy", "tessera_workers_busy"), 2);
    EXPECT_EQ(t.value("tessera_accepting", "tessera_accepting"), 1);
    EXPECT_EQ(t.value("tessera_fallback_jobs_total", "tessera_fallback_jobs_total"), 1);
    EXPECT_EQ(t.value("tessera_connections_open", "tessera_connections_open"), 2);
    EXPECT_EQ(t.value("tessera_received_bytes_total", "tessera_received_bytes_total"), 1234);
    EXPECT_EQ(t.value("tessera_resource_cache_entries", "tessera_resource_cache_entries"), 5);
}

TEST(MetricsFormatTest, HistogramBucketsAreCumulativeAndEndAtInf) {
    const auto t = parsePromText(formatMetrics(sampleSnapshot(), {}));
    const std::string f = "tessera_job_latency_seconds";
    const auto le = [&](const char* bound) {
        return t.value(f, f + "_bucket", {{"class", "interactive"}, {"le", bound}});
    };
    EXPECT_EQ(le("0.001"), 2);
    EXPECT_EQ(le("0.025"), 2);
    EXPECT_EQ(le("0.05"), 5);
    EXPECT_EQ(le("60"), 5);
    EXPECT_EQ(le("+Inf"), 6);
    EXPECT_EQ(t.value(f, f + "_count", {{"class", "interactive"}}), 6);
    EXPECT_DOUBLE_EQ(t.value(f, f + "_sum", {{"class", "interactive"}}), 61.5);
    EXPECT_EQ(t.value(f, f + "_bucket", {{"class", "batch"}, {"le", "+Inf"}}), 0);
    // Every class has the full set of buckets: the 14 bounds and +Inf.
    size_t buckets = 0;
    for (const auto& s : t.families.at(f).samples)
        buckets += s.name == f + "_bucket";
    EXPECT_EQ(buckets, 2 * kLatencyBucketCount);
}

} // namespace
} // namespace tessera::server

namespace tessera::server {
namespace {

TEST(MetricsFormatTest, BackendReportsBecomeInfoAndOneFamilyPerFigure) {
    SchedulerMetricsSnapshot s = sampleSnapshot();
    for (uint32_t w = 0; w < 2; ++w) {
        render::BackendReport report;
        report.info = {{"renderer", "Test GPU"}, {"samples", "8"}};
        report.figures = {{"gpu_pool_instances", "Instances.", double(3 + w)},
                          {"gpu_pool_hits_total", "Hits.", double(10 * w), true}};
        s.backends.push_back({w, "gpu", report});
    }
    const auto t = testing::parsePromText(formatMetrics(s, DaemonCounters{}));
    EXPECT_TRUE(t.errors.empty()) << t.errors.front();
    EXPECT_EQ(
        t.value("tessera_backend_info", "tessera_backend_info",
                {{"worker", "1"}, {"backend", "gpu"}, {"renderer", "Test GPU"}, {"samples", "8"}}),
        1);
    EXPECT_EQ(t.families.at("tessera_gpu_pool_instances").type, "gauge");
    EXPECT_EQ(t.families.at("tessera_gpu_pool_hits_total").type, "counter");
    EXPECT_EQ(t.value("tessera_gpu_pool_instances", "tessera_gpu_pool_instances",
                      {{"worker", "1"}, {"backend", "gpu"}}),
              4);
    EXPECT_EQ(t.value("tessera_gpu_pool_hits_total", "tessera_gpu_pool_hits_total",
                      {{"worker", "1"}, {"backend", "gpu"}}),
              10);
}

TEST(MetricsFormatTest, NoBackendReportsNoBackendFamilies) {
    const auto t = testing::parsePromText(formatMetrics(sampleSnapshot(), DaemonCounters{}));
    EXPECT_EQ(t.families.count("tessera_backend_info"), 0u);
}

} // namespace
} // namespace tessera::server
