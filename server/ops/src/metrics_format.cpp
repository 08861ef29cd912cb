// formatMetrics: the scheduler snapshot and the daemon counters as Prometheus text exposition
// 0.0.4, through prometheus-cpp's TextSerializer. The snapshot is already aggregated (counters
// and per-bucket histogram counts), so we build MetricFamily values directly instead of keeping
// a prometheus::Registry of live metrics that would duplicate the scheduler's recorder.

#include "tessera/server/ops_server.h"

#include <algorithm>
#include <array>
#include <limits>
#include <prometheus/metric_family.h>
#include <prometheus/text_serializer.h>
#include <sstream>
#include <vector>

namespace tessera::server {
namespace {

using prometheus::ClientMetric;
using prometheus::MetricFamily;
using prometheus::MetricType;
using Labels = std::vector<ClientMetric::Label>;

constexpr std::array<const char*, wire::kPriorityClassCount> kClassNames = {"interactive", "batch"};
constexpr std::array<const char*, kRejectReasonCount> kReasonNames = {"busy", "duplicate",
                                                                      "unavailable", "invalid"};
constexpr std::array<const char*, kJobOutcomeCount> kOutcomeNames = {
    "ok", "error", "cancelled", "deadline_exceeded", "unavailable"};
constexpr std::array<const char*, kBackendKindCount> kBackendNames = {"auto", "cpu", "gpu", "null"};

/// One sample of a counter or gauge family.
ClientMetric sample(MetricType type, double value, Labels labels = {}) {
    ClientMetric metric;
    metric.label = std::move(labels);
    if (type == MetricType::Counter)
        metric.counter.value = value;
    else
        metric.gauge.value = value;
    return metric;
}

/// A family with one unlabelled sample.
MetricFamily single(std::string name, std::string help, MetricType type, double value) {
    return {std::move(name), std::move(help), type, {sample(type, value)}};
}

/// What a cache reports.
struct CacheFigures {
    uint64_t hits = 0, misses = 0, evictions = 0, bytes = 0, entries = 0;
};

/// The families of one cache: `tessera_<name>_cache_{hits,misses,evictions}_total`, `…_bytes`
/// and `…_entries`; `what` says what it keeps.
void addCacheFamilies(const std::string& name, const std::string& what, const CacheFigures& f,
                      std::vector<MetricFamily>& out) {
    const std::string prefix = "tessera_" + name + "_cache_";
    const auto counter = MetricType::Counter, gauge = MetricType::Gauge;
    out.push_back(single(prefix + "hits_total", "Lookups answered with " + what + " kept before.",
                         counter, double(f.hits)));
    out.push_back(single(prefix + "misses_total", "Lookups that made " + what + " anew.", counter,
                         double(f.misses)));
    out.push_back(single(prefix + "evictions_total", "Entries dropped for room: " + what + ".",
                         counter, double(f.evictions)));
    out.push_back(single(prefix + "bytes", "Bytes held: " + what + ".", gauge, double(f.bytes)));
    out.push_back(
        single(prefix + "entries", "Entries kept: " + what + ".", gauge, double(f.entries)));
}

/// A family with one sample per priority class.
template <typename PerClass>
MetricFamily perClass(std::string name, std::string help, MetricType type, const PerClass& values) {
    MetricFamily family{std::move(name), std::move(help), type, {}};
    for (uint32_t c = 0; c < wire::kPriorityClassCount; ++c)
        family.metric.push_back(sample(type, double(values[c]), {{"class", kClassNames[c]}}));
    return family;
}

/// A family over class × a second label (reason or outcome).
template <typename Table, size_t N>
MetricFamily perClassAnd(std::string name, std::string help, const char* label,
                         const std::array<const char*, N>& names, const Table& table) {
    MetricFamily family{std::move(name), std::move(help), MetricType::Counter, {}};
    for (uint32_t c = 0; c < wire::kPriorityClassCount; ++c)
        for (uint32_t k = 0; k < N; ++k)
            family.metric.push_back(sample(MetricType::Counter, double(table[c][k]),
                                           {{"class", kClassNames[c]}, {label, names[k]}}));
    return family;
}

/// A per-class latency histogram; the snapshot's buckets are per bucket, Prometheus's are
/// cumulative, and the last (+Inf) bucket is written by the serializer from sample_count.
MetricFamily latency(std::string name, std::string help,
                     const std::array<LatencyHistogram, wire::kPriorityClassCount>& histograms) {
    MetricFamily family{std::move(name), std::move(help), MetricType::Histogram, {}};
    for (uint32_t c = 0; c < wire::kPriorityClassCount; ++c) {
        const LatencyHistogram& h = histograms[c];
        ClientMetric metric;
        metric.label = {{"class", kClassNames[c]}};
        metric.histogram.sample_count = h.count;
        metric.histogram.sample_sum = h.sumSeconds;
        uint64_t cumulative = 0;
        for (size_t b = 0; b < kLatencyBucketBounds.size(); ++b) {
            cumulative += h.buckets[b];
            metric.histogram.bucket.push_back({cumulative, kLatencyBucketBounds[b]});
        }
        family.metric.push_back(std::move(metric));
    }
    return family;
}

void addSchedulerFamilies(const SchedulerMetricsSnapshot& s, std::vector<MetricFamily>& out) {
    const auto counter = MetricType::Counter, gauge = MetricType::Gauge;
    out.push_back(perClass("tessera_jobs_accepted_total", "Jobs the scheduler accepted.", counter,
                           s.jobsAccepted));
    out.push_back(perClassAnd("tessera_jobs_rejected_total", "Jobs the scheduler refused.",
                              "reason", kReasonNames, s.jobsRejected));
    out.push_back(perClassAnd("tessera_jobs_completed_total", "Accepted jobs that ended.",
                              "outcome", kOutcomeNames, s.jobsCompleted));
    MetricFamily tiles{"tessera_tiles_rendered_total", "Tiles delivered, by backend.", counter, {}};
    for (uint32_t k = 0; k < kBackendKindCount; ++k)
        tiles.metric.push_back(
            sample(counter, double(s.tilesRendered[k]), {{"backend", kBackendNames[k]}}));
    out.push_back(std::move(tiles));
    out.push_back(single("tessera_fallback_jobs_total",
                         "Jobs moved to the CPU after their preferred renderer failed.", counter,
                         double(s.fallbackJobs)));
    out.push_back(single("tessera_fallback_tiles_total",
                         "Tiles the preferred renderer failed and the CPU re-rendered.", counter,
                         double(s.fallbackTiles)));
    out.push_back(
        perClass("tessera_queue_jobs", "Jobs with tiles not yet handed out.", gauge, s.queuedJobs));
    out.push_back(
        perClass("tessera_queue_tiles", "Tiles waiting in the queue.", gauge, s.queuedTiles));
    out.push_back(
        single("tessera_live_jobs", "Accepted jobs not yet ended.", gauge, double(s.liveJobs)));
    out.push_back(single("tessera_workers", "Scheduler worker threads.", gauge, double(s.workers)));
    out.push_back(single("tessera_workers_busy", "Workers rendering a tile now.", gauge,
                         double(s.busyWorkers)));
    out.push_back(single("tessera_accepting", "1 while the scheduler accepts jobs.", gauge,
                         s.accepting ? 1.0 : 0.0));
    const PreparedCache::Stats& p = s.preparedCache;
    addCacheFamilies("prepared", "prepared geometry (with the lists it keeps)",
                     {p.hits, p.misses, p.evictions, p.bytes, p.entries}, out);
    out.push_back(latency("tessera_first_tile_latency_seconds", "Receipt to first tile delivered.",
                          s.firstTileLatency));
    out.push_back(
        latency("tessera_job_latency_seconds", "Receipt to completion of ok jobs.", s.jobLatency));
}

void addDaemonFamilies(const DaemonCounters& d, std::vector<MetricFamily>& out) {
    const auto counter = MetricType::Counter, gauge = MetricType::Gauge;
    out.push_back(single("tessera_connections_open", "Client connections open now.", gauge,
                         double(d.connectionsOpen)));
    out.push_back(single("tessera_connections_total", "Client connections accepted.", counter,
                         double(d.connectionsTotal)));
    out.push_back(single("tessera_handshake_failures_total", "Connections refused at hello.",
                         counter, double(d.handshakeFailures)));
    out.push_back(single("tessera_frames_received_total", "Protocol frames received.", counter,
                         double(d.framesIn)));
    out.push_back(
        single("tessera_frames_sent_total", "Protocol frames sent.", counter, double(d.framesOut)));
    out.push_back(single("tessera_received_bytes_total", "Bytes received on client sockets.",
                         counter, double(d.bytesIn)));
    out.push_back(single("tessera_sent_bytes_total", "Bytes sent on client sockets.", counter,
                         double(d.bytesOut)));
    out.push_back(single("tessera_protocol_errors_total", "Frames that broke the protocol.",
                         counter, double(d.protocolErrors)));
    out.push_back(single("tessera_resource_cache_bytes", "Bytes held by the resource cache.", gauge,
                         double(d.resourceBytes)));
    out.push_back(single("tessera_resource_cache_entries", "Resources in the resource cache.",
                         gauge, double(d.resourceCount)));
    addCacheFamilies("list", "decoded display lists of protocol 2 jobs",
                     {d.listCacheHits, d.listCacheMisses, d.listCacheEvictions, d.listCacheBytes,
                      d.listCacheEntries},
                     out);
    addCacheFamilies("body", "decoded POST /v1/render bodies",
                     {d.bodyCacheHits, d.bodyCacheMisses, d.bodyCacheEvictions, d.bodyCacheBytes,
                      d.bodyCacheEntries},
                     out);
}

/// Each worker's preferred backend: `tessera_backend_info{worker, backend, <facts>} 1`, and its
/// figures as `tessera_<name>{worker, backend}`, one family per figure name across workers.
void addBackendFamilies(const SchedulerMetricsSnapshot& s, std::vector<MetricFamily>& out) {
    if (s.backends.empty()) return;
    MetricFamily info{"tessera_backend_info",
                      "The preferred backend of each worker and its device (value 1).",
                      MetricType::Gauge,
                      {}};
    std::vector<MetricFamily> figures;
    for (const auto& b : s.backends) {
        const Labels who = {{"worker", std::to_string(b.worker)}, {"backend", b.backend}};
        Labels labels = who;
        for (const auto& [key, value] : b.report.info)
            labels.push_back({key, value});
        info.metric.push_back(sample(MetricType::Gauge, 1, std::move(labels)));
        for (const auto& f : b.report.figures) {
            const std::string name = "tessera_" + f.name;
            auto family = std::find_if(figures.begin(), figures.end(),
                                       [&](const MetricFamily& m) { return m.name == name; });
            const MetricType type = f.counter ? MetricType::Counter : MetricType::Gauge;
            if (family == figures.end())
                family = figures.insert(figures.end(), MetricFamily{name, f.help, type, {}});
            family->metric.push_back(sample(type, f.value, who));
        }
    }
    out.push_back(std::move(info));
    for (MetricFamily& f : figures)
        out.push_back(std::move(f));
}

} // namespace

std::string formatMetrics(const SchedulerMetricsSnapshot& scheduler, const DaemonCounters& daemon) {
    std::vector<MetricFamily> families;
    addSchedulerFamilies(scheduler, families);
    addBackendFamilies(scheduler, families);
    addDaemonFamilies(daemon, families);
    std::ostringstream text;
    prometheus::TextSerializer().Serialize(text, families);
    return text.str();
}

} // namespace tessera::server
