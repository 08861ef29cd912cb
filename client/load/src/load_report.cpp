#include "tessera/load/load_report.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>

namespace tessera::load {
namespace {

nlohmann::json statsJson(const LatencyStats& stats) {
    return {{"p50", stats.p50}, {"p90", stats.p90}, {"p99", stats.p99}, {"max", stats.max}};
}

nlohmann::json classJson(const ClassSamples& samples) {
    return {{"jobs", samples.jobs},
            {"first_tile_ms", statsJson(summarize(samples.firstTileMs))},
            {"job_ms", statsJson(summarize(samples.jobMs))}};
}

void printStatsRow(std::ostream& out, const char* name, const LatencyStats& stats) {
    out << "    " << std::left << std::setw(15) << name << std::right << std::fixed
        << std::setprecision(1) << " p50 " << std::setw(8) << stats.p50 << "  p90 " << std::setw(8)
        << stats.p90 << "  p99 " << std::setw(8) << stats.p99 << "  max " << std::setw(8)
        << stats.max << " ms\n";
}

void printClass(std::ostream& out, const char* name, const ClassSamples& samples) {
    out << "  " << name << ": " << samples.jobs << " jobs\n";
    if (samples.jobs == 0) return;
    printStatsRow(out, "first_tile_ms", summarize(samples.firstTileMs));
    printStatsRow(out, "job_ms", summarize(samples.jobMs));
}

} // namespace

double percentile(std::vector<double> samples, double percent) {
    if (samples.empty()) return 0;
    std::sort(samples.begin(), samples.end());
    // Nearest rank: rank ceil(p/100 · n), 1-based.
    const double rank = std::ceil(percent / 100.0 * double(samples.size()));
    const size_t index = size_t(std::clamp(rank, 1.0, double(samples.size()))) - 1;
    return samples[index];
}

LatencyStats summarize(std::vector<double> samples) {
    if (samples.empty()) return {};
    std::sort(samples.begin(), samples.end());
    return {percentile(samples, 50), percentile(samples, 90), percentile(samples, 99),
            samples.back()};
}

std::string toJson(const LoadReport& report) {
    const nlohmann::json json = {{"server", report.server},
                                 {"mode", report.mode},
                                 {"concurrency", report.concurrency},
                                 {"duration_s", report.durationS},
                                 {"jobs", report.jobs},
                                 {"errors", report.errors},
                                 {"busy", report.busy},
                                 {"lost", report.lost},
                                 {"throughput", report.throughput()},
                                 {"interactive", classJson(report.interactive)},
                                 {"batch", classJson(report.batch)}};
    return json.dump(2) + "\n";
}

void printSummary(const LoadReport& report, std::ostream& out) {
    out << "tessera-load: " << report.server << ", " << report.mode << " loop, concurrency "
        << report.concurrency << ", " << std::fixed << std::setprecision(1) << report.durationS
        << " s\n";
    out << "  jobs " << report.jobs << "  errors " << report.errors << "  busy " << report.busy
        << "  lost " << report.lost << "  throughput " << std::setprecision(2)
        << report.throughput() << " jobs/s\n";
    printClass(out, "interactive", report.interactive);
    printClass(out, "batch", report.batch);
}

} // namespace tessera::load
