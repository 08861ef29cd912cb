#include "tessera/server/scheduler_metrics.h"

#include <algorithm>

namespace tessera::server {
namespace {
constexpr auto kRelaxed = std::memory_order_relaxed;

void bump(std::atomic<uint64_t>& counter) { counter.fetch_add(1, kRelaxed); }
} // namespace

void SchedulerMetrics::Histogram::record(Duration latency) {
    const double seconds = std::chrono::duration<double>(latency).count();
    const auto bound =
        std::lower_bound(kLatencyBucketBounds.begin(), kLatencyBucketBounds.end(), seconds);
    bump(buckets[size_t(bound - kLatencyBucketBounds.begin())]);
    bump(count);
    const int64_t nanos = std::chrono::duration_cast<std::chrono::nanoseconds>(latency).count();
    sumNanos.fetch_add(uint64_t(std::max<int64_t>(nanos, 0)), kRelaxed);
}

LatencyHistogram SchedulerMetrics::Histogram::snapshot() const {
    LatencyHistogram out;
    for (size_t i = 0; i < buckets.size(); ++i)
        out.buckets[i] = buckets[i].load(kRelaxed);
    out.count = count.load(kRelaxed);
    out.sumSeconds = double(sumNanos.load(kRelaxed)) * 1e-9;
    return out;
}

void SchedulerMetrics::jobAccepted(wire::PriorityClass priority) {
    bump(mAccepted[size_t(priority)]);
}

void SchedulerMetrics::jobRejected(wire::PriorityClass priority, RejectReason reason) {
    // An unplannable job may carry a priority outside the enum; count it as batch.
    const size_t c = std::min<size_t>(size_t(priority), wire::kPriorityClassCount - 1);
    bump(mRejected[c][size_t(reason)]);
}

void SchedulerMetrics::jobCompleted(wire::PriorityClass priority, JobOutcome outcome,
                                    Duration latency) {
    bump(mCompleted[size_t(priority)][size_t(outcome)]);
    if (outcome == JobOutcome::kOk) mJob[size_t(priority)].record(latency);
}

void SchedulerMetrics::tileRendered(render::BackendKind backend) { bump(mTiles[size_t(backend)]); }

void SchedulerMetrics::firstTile(wire::PriorityClass priority, Duration latency) {
    mFirstTile[size_t(priority)].record(latency);
}

void SchedulerMetrics::fallbackJob() { bump(mFallbackJobs); }
void SchedulerMetrics::fallbackTile() { bump(mFallbackTiles); }

void SchedulerMetrics::fillCounters(SchedulerMetricsSnapshot& out) const {
    for (size_t c = 0; c < wire::kPriorityClassCount; ++c) {
        out.jobsAccepted[c] = mAccepted[c].load(kRelaxed);
        for (size_t r = 0; r < kRejectReasonCount; ++r)
            out.jobsRejected[c][r] = mRejected[c][r].load(kRelaxed);
        for (size_t o = 0; o < kJobOutcomeCount; ++o)
            out.jobsCompleted[c][o] = mCompleted[c][o].load(kRelaxed);
        out.firstTileLatency[c] = mFirstTile[c].snapshot();
        out.jobLatency[c] = mJob[c].snapshot();
    }
    for (size_t b = 0; b < kBackendKindCount; ++b)
        out.tilesRendered[b] = mTiles[b].load(kRelaxed);
    out.fallbackJobs = mFallbackJobs.load(kRelaxed);
    out.fallbackTiles = mFallbackTiles.load(kRelaxed);
}

} // namespace tessera::server
