#pragma once
/// \file
/// What a load run measured, the percentile math, and the JSON and terminal forms of the
/// report. Pure functions; thread-safe.

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

namespace tessera::load {

/// Order statistics of one latency, milliseconds. All 0 when there were no samples.
struct LatencyStats {
    double p50 = 0, p90 = 0, p99 = 0, max = 0;
};

/// The nearest-rank percentile of `samples` (any order): the smallest sample with at least
/// `percent`% of the samples at or below it. 0 for no samples. Precondition: 0 < percent <= 100.
double percentile(std::vector<double> samples, double percent);

/// p50, p90, p99 and max of `samples`.
LatencyStats summarize(std::vector<double> samples);

/// The samples of one priority class.
struct ClassSamples {
    uint64_t jobs = 0;               ///< jobs of this class that finished ok
    std::vector<double> firstTileMs; ///< first submission → first tile of the answered try
    std::vector<double> jobMs;       ///< first submission → JobDone (Busy waits included)
};

/// Everything a run counted.
struct LoadReport {
    std::string server;
    std::string mode; ///< "closed" or "open"
    uint32_t concurrency = 0;
    double durationS = 0; ///< measured wall time of the run, seconds
    uint64_t jobs = 0;    ///< jobs that finished ok
    uint64_t errors = 0;  ///< jobs that failed (refused, failed, or lost with the connection)
    uint64_t busy = 0;    ///< Busy answers (each was retried after its retry-after)
    /// Jobs sent whose connection ended before their JobDone: the server lost them. Included
    /// in `errors`; a correct server keeps this 0, even while it drains.
    uint64_t lost = 0;
    ClassSamples interactive, batch;

    /// Jobs finished ok per second of the run.
    double throughput() const { return durationS > 0 ? double(jobs) / durationS : 0; }
};

/// The JSON report: top-level `jobs`, `errors`, `busy`, `lost`, `throughput` (jobs/s),
/// `duration_s`, `mode`, `concurrency`, `server`, and objects `interactive` and `batch`, each with
/// `jobs`, `first_tile_ms` and `job_ms` objects {p50, p90, p99, max}.
std::string toJson(const LoadReport& report);

/// The same numbers as a short human table.
void printSummary(const LoadReport& report, std::ostream& out);

} // namespace tessera::load
