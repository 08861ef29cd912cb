#pragma once
/// \file
/// Scheduler metrics: the counters, gauges and latency histograms the ops port exports. The
/// recorder is lock-free (relaxed atomics); a snapshot is a plain struct, with no Prometheus
/// dependency here — the ops port formats it.

#include "tessera/render/renderer.h"
#include "tessera/server/prepared_cache.h"
#include "tessera/wire/job_params.h"

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace tessera::server {

/// Number of render::BackendKind values, for tables indexed by kind.
inline constexpr uint32_t kBackendKindCount = 4;

/// Why Scheduler::submit() refused a job.
enum class RejectReason : uint8_t {
    kBusy = 0,        ///< the class's queue was full (kBusy)
    kDuplicate = 1,   ///< the idempotency key matched a live job (kAlreadyExists)
    kUnavailable = 2, ///< not started, draining or stopped (kUnavailable)
    kInvalid = 3,     ///< the parameters did not plan (kInvalidArgument, kLimitExceeded, ...)
};
inline constexpr uint32_t kRejectReasonCount = 4;

/// How an accepted job ended; exactly one per accepted job.
enum class JobOutcome : uint8_t {
    kOk = 0,
    kError = 1,     ///< a tile failed on every renderer it was tried on
    kCancelled = 2, ///< cancel() or cancelSession()
    kDeadlineExceeded = 3,
    kUnavailable = 4, ///< the scheduler drained or stopped before the job finished
};
inline constexpr uint32_t kJobOutcomeCount = 5;

/// Upper bounds of the latency buckets, seconds; one more bucket (+Inf) follows the last.
inline constexpr std::array<double, 14> kLatencyBucketBounds = {
    0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0, 60.0};
inline constexpr uint32_t kLatencyBucketCount = uint32_t(kLatencyBucketBounds.size()) + 1;

/// A latency histogram; counts are per bucket (not cumulative), the last bucket is +Inf.
struct LatencyHistogram {
    std::array<uint64_t, kLatencyBucketCount> buckets{};
    uint64_t count = 0;
    double sumSeconds = 0;
};

/// Everything the scheduler reports at one instant. Counters only grow; gauges are current.
struct SchedulerMetricsSnapshot {
    using PerClass = std::array<uint64_t, wire::kPriorityClassCount>;

    // Counters.
    PerClass jobsAccepted{};
    std::array<std::array<uint64_t, kRejectReasonCount>, wire::kPriorityClassCount> jobsRejected{};
    std::array<std::array<uint64_t, kJobOutcomeCount>, wire::kPriorityClassCount> jobsCompleted{};
    /// Tiles delivered, by the kind of the renderer that made them (index: render::BackendKind).
    std::array<uint64_t, kBackendKindCount> tilesRendered{};
    uint64_t fallbackJobs = 0;  ///< jobs moved to the CPU after their preferred renderer failed
    uint64_t fallbackTiles = 0; ///< tiles the preferred renderer failed and the CPU re-rendered

    // Gauges.
    std::array<uint32_t, wire::kPriorityClassCount> queuedJobs{}; ///< with tiles not handed out
    PerClass queuedTiles{};
    uint32_t liveJobs = 0; ///< accepted and not ended (completion not yet taken)
    uint32_t workers = 0;
    uint32_t busyWorkers = 0;           ///< rendering a tile now
    bool accepting = false;             ///< started and neither draining nor stopped
    PreparedCache::Stats preparedCache; ///< preparations kept across jobs

    /// Each worker's preferred renderer's report (Renderer::report()), for workers that have one.
    struct WorkerBackend {
        uint32_t worker = 0;
        std::string backend; ///< the renderer's name
        render::BackendReport report;
    };
    std::vector<WorkerBackend> backends;

    // Latency from receipt (JobRequest::receivedAt), per class.
    std::array<LatencyHistogram, wire::kPriorityClassCount> firstTileLatency{};
    std::array<LatencyHistogram, wire::kPriorityClassCount> jobLatency{}; ///< ok jobs only
};

/// The lock-free recorder behind SchedulerMetricsSnapshot's counters and histograms.
/// Thread-safety: every method may be called from any thread at any time.
class SchedulerMetrics {
  public:
    using Duration = std::chrono::steady_clock::duration;

    void jobAccepted(wire::PriorityClass priority);
    void jobRejected(wire::PriorityClass priority, RejectReason reason);
    /// `latency` is recorded in jobLatency when `outcome` is kOk.
    void jobCompleted(wire::PriorityClass priority, JobOutcome outcome, Duration latency);
    void tileRendered(render::BackendKind backend);
    void firstTile(wire::PriorityClass priority, Duration latency);
    void fallbackJob();
    void fallbackTile();

    /// Copies the counters and histograms into `out`; leaves its gauges alone.
    void fillCounters(SchedulerMetricsSnapshot& out) const;

  private:
    struct Histogram {
        std::array<std::atomic<uint64_t>, kLatencyBucketCount> buckets{};
        std::atomic<uint64_t> count = 0;
        std::atomic<uint64_t> sumNanos = 0;
        void record(Duration latency);
        LatencyHistogram snapshot() const;
    };
    using Counter = std::atomic<uint64_t>;

    std::array<Counter, wire::kPriorityClassCount> mAccepted{};
    std::array<std::array<Counter, kRejectReasonCount>, wire::kPriorityClassCount> mRejected{};
    std::array<std::array<Counter, kJobOutcomeCount>, wire::kPriorityClassCount> mCompleted{};
    std::array<Counter, kBackendKindCount> mTiles{};
    Counter mFallbackJobs = 0;
    Counter mFallbackTiles = 0;
    std::array<Histogram, wire::kPriorityClassCount> mFirstTile;
    std::array<Histogram, wire::kPriorityClassCount> mJob;
};

} // namespace tessera::server
