#pragma once
// Internal: the state behind Scheduler and the threads that work on it. scheduler.cpp holds the
// public operations (start, submit, cancel, drain); scheduler_threads.cpp the worker and timer
// loops and the rendering of one tile.

#include "tessera/server/scheduler.h"

#include <array>
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <unordered_map>
#include <utility>

namespace tessera::server {

/// One accepted job. The immutable part is set before the job is published; the atomics are
/// read by workers without the lock; the rest is guarded by Core::mMutex.
struct ScheduledJob {
    ScheduledJob(dl::DisplayList displayList, JobPlan jobPlan)
        : list(std::move(displayList)), plan(std::move(jobPlan)) {}

    // Immutable after submit().
    JobId id = 0;
    SessionId session = 0;
    wire::PriorityClass priority = wire::PriorityClass::kInteractive;
    render::BackendKind requested = render::BackendKind::kAuto;
    const dl::DisplayList list;
    const JobPlan plan;
    JobCallbacks callbacks;
    Clock::time_point receivedAt;
    ListReuse reuse = ListReuse::kShared;
    std::optional<Clock::time_point> deadline;
    std::string idempotencyKey;

    // Lock-free.
    std::atomic<bool> cancel = false;        ///< RenderOptions::cancel of its tiles
    std::atomic<bool> useCpu = false;        ///< the preferred renderer failed a tile
    std::atomic<bool> firstTileSeen = false; ///< first-tile latency recorded

    // Guarded by prepareMutex: what each backend prepared of `list` (Renderer::prepare), got
    // by the job's first tile on that backend (from Core::mPreparedCache) and shared by the
    // rest, on any worker.
    std::mutex prepareMutex;
    struct Prepared {
        bool done = false;
        std::shared_ptr<const render::PreparedList> list; ///< null: the backend shares nothing
    };
    std::array<Prepared, 4> prepared; ///< indexed by render::BackendKind

    // Guarded by Core::mMutex.
    uint32_t inFlight = 0;          ///< claims (runs of tiles) being rendered or delivered
    uint32_t tilesDone = 0;         ///< tiles delivered
    bool queued = true;             ///< has tiles in the JobQueue
    bool completed = false;         ///< its completion was taken (exactly once)
    std::optional<Status> terminal; ///< why it stops early; the first reason wins
    JobOutcome terminalOutcome = JobOutcome::kError;
    uint32_t terminalRetryAfterMs = 0;
};

/// A completion taken under the lock, to be delivered outside it.
struct PendingCompletion {
    std::function<void(JobCompletion&&)> onComplete;
    JobCompletion completion;
};

class Scheduler::Core {
  public:
    Core(SchedulerConfig config, std::shared_ptr<RendererFactory> factory);

    Status start();
    SubmitOutcome submit(SessionId session, const wire::JobParams& params, dl::DisplayList list,
                         JobCallbacks callbacks, Clock::time_point receivedAt, ListReuse reuse);
    Status cancel(SessionId session, JobId job);
    uint32_t cancelSession(SessionId session);
    DrainReport drain(std::chrono::milliseconds grace);
    void stop();
    SchedulerMetricsSnapshot metrics() const;
    std::vector<WorkerInfo> workers() const;

  private:
    enum class State : uint8_t { kCreated, kStarting, kRunning, kDraining, kStopped };
    using Lock = std::unique_lock<std::mutex>;
    using JobPtr = std::shared_ptr<ScheduledJob>;
    struct Startup; // start()'s rendezvous with the workers

    // scheduler.cpp
    SubmitOutcome reject(wire::PriorityClass priority, RejectReason reason, Status status);
    uint32_t retryAfterMs(wire::PriorityClass priority) const; // needs the lock
    /// Why `job` cannot be accepted now (not running, duplicate key), or nullopt. Needs the lock.
    std::optional<SubmitOutcome> refusal(const ScheduledJob& job);
    /// Queues and registers a planned job, or refuses it.
    SubmitOutcome admit(JobPtr job);
    /// Marks `job` as ending with `status`; drops its queued tiles and raises its cancel flag.
    /// Returns true when nothing of it is in flight, i.e. the caller must take its completion.
    bool terminate(ScheduledJob& job, Status status, JobOutcome outcome, uint32_t retryAfterMs = 0);
    /// Terminates and, when nothing is in flight, hands the completion to the timer thread.
    void terminateFromCaller(ScheduledJob& job, Status status, JobOutcome outcome,
                             uint32_t retryAfterMs);
    /// Takes the job's completion (exactly once) and forgets the job. Needs the lock.
    PendingCompletion takeCompletion(ScheduledJob& job);
    /// Runs the callbacks outside the lock, then counts the jobs as ended.
    void deliver(std::vector<PendingCompletion>& completions);
    void joinThreads();

    // scheduler_threads.cpp
    void workerMain(uint32_t index, Startup& startup);
    void workerLoop(WorkerRenderers& renderers);
    /// Renders tiles first .. first + count - 1 of `job` and delivers them together.
    void runTiles(ScheduledJob& job, uint32_t first, uint32_t count, WorkerRenderers& renderers);
    /// Renders one tile, falling back to the CPU; fills `result` on success.
    Status renderTile(ScheduledJob& job, uint32_t tile, WorkerRenderers& renderers,
                      TileResult& result);
    void deliverTiles(ScheduledJob& job, std::vector<TileResult>& results);
    void finishTile(ScheduledJob& job);
    /// Renders with the job's preparation for `renderer` (made by its first tile there, or
    /// kept from an earlier job of the same list).
    Status renderWith(ScheduledJob& job, render::Renderer& renderer,
                      const render::RenderTarget& target, render::RenderOptions options);
    void timerLoop();
    void expireDeadlines(Clock::time_point now, std::vector<PendingCompletion>& out);
    void recordTileTime(Clock::duration elapsed);

    const SchedulerConfig mConfig;
    const std::shared_ptr<RendererFactory> mFactory;
    SchedulerMetrics mMetrics;
    const std::shared_ptr<BufferPool> mTileBuffers;      ///< tile pixels, recycled
    PreparedCache mPreparedCache;                        ///< preparations across jobs
    std::atomic<int64_t> mTileNanosAverage = 10'000'000; ///< moving average, for retry hints

    mutable std::mutex mMutex;
    std::condition_variable mWorkCv;  ///< workers: a tile is queued, or stop
    std::condition_variable mTimerCv; ///< timer: a completion to deliver, a new deadline, stop
    std::condition_variable mIdleCv;  ///< drain: mLiveJobs reached 0
    // Guarded by mMutex.
    State mState = State::kCreated;
    bool mStopThreads = false;
    JobQueue mQueue;
    JobId mNextId = 1;
    std::unordered_map<JobId, JobPtr> mJobs;      ///< accepted, completion not taken
    std::unordered_map<std::string, JobId> mKeys; ///< idempotency key → live job
    std::set<std::pair<Clock::time_point, JobId>> mDeadlines;
    std::vector<PendingCompletion> mPending; ///< for the timer thread to deliver
    uint32_t mLiveJobs = 0;                  ///< accepted, onComplete not returned
    uint32_t mBusyWorkers = 0;
    std::vector<WorkerInfo> mWorkerInfo;
    /// Per worker, its preferred renderer while the worker runs (for metrics(): Renderer::report()
    /// is thread-safe); null when it has none or has stopped. Guarded by mMutex.
    std::vector<const render::Renderer*> mPreferred;
    std::vector<std::thread> mWorkers;
    std::thread mTimer;
};

} // namespace tessera::server
