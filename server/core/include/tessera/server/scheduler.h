#pragma once
/// \file
/// Scheduler: the part of tesserad that turns decoded jobs into tiles on worker threads. No
/// sockets and no wire format here; the session layer submits jobs and forwards what the
/// callbacks report.
///
/// - Rendering happens only on the scheduler's worker threads, never on the caller's.
/// - Jobs wait in bounded per-class queues (JobQueue) and are scheduled tile by tile, so an
///   interactive job waits for at most a few tiles of a batch job, and batch never starves.
/// - A full queue, a duplicate idempotency key or a draining scheduler is answered at once;
///   submit() never blocks on rendering.
/// - Deadlines are checked while queued (a timer thread) and at every tile boundary; cancel()
///   and cancelSession() stop in-flight tiles at the renderer's next tile boundary
///   (RenderOptions::cancel), so a worker is free within one tile.
/// - Each worker renders with its preferred renderer (GPU when warm) and falls back to its CPU
///   renderer for the rest of a job when the preferred one fails a tile with anything but
///   kCancelled; every tile says which backend made it.
/// - Every accepted job ends with exactly one JobCallbacks::onComplete, after every onTile of
///   that job has returned.

#include "tessera/dl/display_list.h"
#include "tessera/server/buffer_pool.h"
#include "tessera/server/job_plan.h"
#include "tessera/server/job_queue.h"
#include "tessera/server/prepared_cache.h"
#include "tessera/server/renderer_factory.h"
#include "tessera/server/scheduler_metrics.h"
#include "tessera/wire/job_params.h"

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace tessera::server {

/// One per client connection, chosen by the session layer; jobs are cancelled by session on
/// disconnect. Any value is allowed (0 included).
using SessionId = uint64_t;
using Clock = std::chrono::steady_clock;

/// One finished tile, streamed as soon as it is rendered.
struct TileResult {
    JobId job = 0;
    SessionId session = 0;
    uint32_t tile = 0;      ///< row-major index in the job's tile grid
    render::PixelRect rect; ///< output pixels covered by `pixels`
    render::PixelFormat format = render::PixelFormat::kRgba8Premultiplied;
    size_t strideBytes = 0; ///< rect.width × bytes per pixel: rows are tightly packed
    PooledBuffer pixels;    ///< rect.height rows; owned by the receiver (recycled when freed)
    render::BackendKind backend = render::BackendKind::kCpu; ///< the renderer that made it
    std::string backendName; ///< its Renderer::name(), e.g. "gpu", "cpu"
    /// The job's preferred renderer failed this tile or an earlier one; the CPU made this one.
    bool fellBack = false;
    uint32_t tilesDone = 0; ///< tiles of the job delivered so far, this one included
    uint32_t tilesTotal = 0;
};

/// How a job ended: ok, or the error it stopped with (kCancelled, kDeadlineExceeded,
/// kUnavailable when the scheduler drained or stopped, or a render error).
struct JobCompletion {
    JobId job = 0;
    SessionId session = 0;
    Status status;
    uint32_t tilesDone = 0; ///< tiles delivered before the end
    uint32_t tilesTotal = 0;
    /// kUnavailable: the job was not rendered to the end and may be resubmitted, here after
    /// this many milliseconds or elsewhere at once (0).
    uint32_t retryAfterMs = 0;
    Clock::duration elapsed{}; ///< from receipt to completion
};

/// What the caller hears about a job. Both are called on scheduler threads (workers or the
/// timer thread), never on the thread that called submit(), cancel(), cancelSession() or
/// drain(), and never while the scheduler holds its lock: they may call submit(), cancel(),
/// cancelSession() and metrics(), but not drain(), stop() or the destructor. They must not throw
/// and should return quickly (a worker waits for them). Tiles of one job may be delivered
/// concurrently from several workers, in any order; each carries its index. Either may be empty.
struct JobCallbacks {
    std::function<void(TileResult&&)> onTile;
    /// Exactly once per accepted job, after its last onTile returned.
    std::function<void(JobCompletion&&)> onComplete;
};

/// The answer of submit(). [[nodiscard]]: a refused job must be answered to the client.
struct [[nodiscard]] SubmitOutcome {
    /// ok, or kBusy (queue full), kAlreadyExists (idempotency key in use), kUnavailable (not
    /// started, draining, stopped) or the planning error (kInvalidArgument, kLimitExceeded,
    /// kUnsupported).
    Status status;
    /// ok: the new job's id. kAlreadyExists: the id of the queued or running job with that key.
    JobId job = 0;
    /// kBusy: milliseconds after which a retry is likely to be accepted.
    uint32_t retryAfterMs = 0;
    /// ok: the job's geometry (output size, region, tile grid), for the acceptance reply.
    JobPlan plan;
};

/// Whether later jobs may render the same dl::DisplayList object (DisplayList is a shared
/// handle): then what the job prepares of it is kept for them (PreparedCache); a list decoded
/// for this job alone is prepared for it only, so that one-off print jobs do not fill the cache
/// with geometry nothing can reuse.
enum class ListReuse : uint8_t { kShared, kThisJobOnly };

/// Configuration; checked by start().
struct SchedulerConfig {
    uint32_t workers = 1;         ///< worker threads, each with its own renderers (1..256)
    JobQueueConfig queue;         ///< class weights and bounds
    wire::JobLimits jobLimits;    ///< what planJob() enforces
    uint32_t minRetryAfterMs = 5; ///< bounds of the kBusy retry hint
    uint32_t maxRetryAfterMs = 10'000;
    /// Freed tile buffers kept for reuse (BufferPool): at most this many, and this many bytes.
    uint32_t recycledTileBuffers = 64;
    uint64_t recycledTileBytes = 64ull << 20;
    /// Most tiles of one job a worker claims at once (1..64) when more jobs are queued than
    /// there are workers: a run of tiles costs one claim and reaches the client in one write,
    /// where one tile at a time costs a wakeup of the socket thread and of the client per tile.
    /// With fewer jobs than workers, tiles go one at a time, spread over the workers.
    uint32_t maxTilesPerClaim = 4;
    /// Preparations kept across jobs of the same list and transform (PreparedCache).
    PreparedCacheConfig preparedCache;
    /// The nice value of the worker threads (and the threads their renderers start), 0..19:
    /// above the socket threads' 0, so that a socket thread that has a tile to send or a job to
    /// decode runs at once instead of waiting for a worker's time slice to end (measured: first
    /// tile p50 3.3 → 2.2 ms at 16 clients on 2 cores, throughput within 1%).
    int workerNice = 5;
};

/// A renderer set of one worker, as started: for logs and /readyz.
struct WorkerInfo {
    std::string preferred; ///< the preferred renderer's name; empty when the worker is CPU only
    std::string cpu;       ///< the CPU renderer's name
};

/// What drain() did.
struct DrainReport {
    uint32_t jobsAtStart = 0;   ///< accepted jobs not yet completed when the drain began
    uint32_t jobsCancelled = 0; ///< of those, ended with kUnavailable when the grace ran out
};

/// The scheduling core. Thread-safety: every public method may be called from any thread,
/// concurrently, except that start() is called once, before the others matter, and drain(),
/// stop() and the destructor must not be called from a callback.
class Scheduler {
  public:
    /// Precondition: factory is not null. Starts no thread.
    Scheduler(SchedulerConfig config, std::shared_ptr<RendererFactory> factory);
    /// stop(): jobs not finished complete with kUnavailable, then the threads are joined.
    ~Scheduler();
    Scheduler(const Scheduler&) = delete;
    Scheduler& operator=(const Scheduler&) = delete;

    /// Starts the workers and has each create its renderers on its own thread; returns once
    /// every worker is warm, so the daemon may report ready. Errors: kInvalidArgument for a bad
    /// config or a second call, the factory's error when a worker's renderers fail to start
    /// (the scheduler then stays stopped), kInternal when a thread cannot start.
    [[nodiscard]] Status start();

    /// Plans and queues a job. Never blocks on rendering: it takes the scheduler lock only
    /// for queue bookkeeping. `receivedAt` is when the request arrived (deadlines and latency
    /// count from it). `list` is shared, not copied (DisplayList is a shared handle).
    SubmitOutcome submit(SessionId session, const wire::JobParams& params, dl::DisplayList list,
                         JobCallbacks callbacks, Clock::time_point receivedAt = Clock::now(),
                         ListReuse reuse = ListReuse::kShared);

    /// Cancels a job of `session`: queued tiles are dropped, in-flight ones stop at the
    /// renderer's next tile boundary, and the job completes with kCancelled (on a scheduler
    /// thread, maybe after this returns). kNotFound when the session has no such live job.
    /// A job already ending is left as it is (ok).
    Status cancel(SessionId session, JobId job);

    /// Cancels every live job of `session` (its connection closed), as cancel() does. Returns
    /// how many it cancelled.
    uint32_t cancelSession(SessionId session);

    /// Stops accepting (submit answers kUnavailable), lets queued and in-flight jobs finish for
    /// up to `grace`, then ends the rest with a retryable kUnavailable. Returns after every
    /// accepted job's onComplete has returned. The worker threads keep running until stop().
    DrainReport drain(std::chrono::milliseconds grace);

    /// drain(0), then joins the threads. Idempotent.
    void stop();

    /// Counters, gauges and histograms at this instant.
    SchedulerMetricsSnapshot metrics() const;

    /// The workers' renderers, after a successful start(); empty before.
    std::vector<WorkerInfo> workers() const;

  private:
    class Core;
    std::unique_ptr<Core> mCore;
};

} // namespace tessera::server
