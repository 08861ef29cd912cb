#include "scheduler_core.h"
#include "tessera/dl/assert.h"
#include "tessera/server/thread_name.h"

#include <algorithm>
#include <latch>
#include <sys/resource.h>
#include <system_error>
#include <unistd.h>

namespace tessera::server {

// ---- Scheduler: a thin handle on Core ------------------------------------------------------

Scheduler::Scheduler(SchedulerConfig config, std::shared_ptr<RendererFactory> factory)
    : mCore(std::make_unique<Core>(std::move(config), std::move(factory))) {}
Scheduler::~Scheduler() { mCore->stop(); }
Status Scheduler::start() { return mCore->start(); }
SubmitOutcome Scheduler::submit(SessionId session, const wire::JobParams& params,
                                dl::DisplayList list, JobCallbacks callbacks,
                                Clock::time_point receivedAt, ListReuse reuse) {
    return mCore->submit(session, params, std::move(list), std::move(callbacks), receivedAt, reuse);
}
Status Scheduler::cancel(SessionId session, JobId job) { return mCore->cancel(session, job); }
uint32_t Scheduler::cancelSession(SessionId session) { return mCore->cancelSession(session); }
DrainReport Scheduler::drain(std::chrono::milliseconds grace) { return mCore->drain(grace); }
void Scheduler::stop() { mCore->stop(); }
SchedulerMetricsSnapshot Scheduler::metrics() const { return mCore->metrics(); }
std::vector<WorkerInfo> Scheduler::workers() const { return mCore->workers(); }

// ---- Core: start ---------------------------------------------------------------------------

namespace {

Status validateConfig(const SchedulerConfig& config, const RendererFactory* factory) {
    if (factory == nullptr)
        return {ErrorCode::kInvalidArgument, "scheduler has no renderer factory"};
    if (config.workers < 1 || config.workers > 256)
        return {ErrorCode::kInvalidArgument, "workers must be in 1..256"};
    if (config.maxTilesPerClaim < 1 || config.maxTilesPerClaim > 64)
        return {ErrorCode::kInvalidArgument, "maxTilesPerClaim must be in 1..64"};
    if (config.workerNice < 0 || config.workerNice > 19)
        return {ErrorCode::kInvalidArgument, "workerNice must be in 0..19"};
    if (config.minRetryAfterMs > config.maxRetryAfterMs)
        return {ErrorCode::kInvalidArgument, "minRetryAfterMs exceeds maxRetryAfterMs"};
    return validateQueueConfig(config.queue);
}

JobQueueConfig usableQueueConfig(const JobQueueConfig& config) {
    // JobQueue's constructor insists on a valid config; start() reports a bad one.
    return validateQueueConfig(config).isOk() ? config : JobQueueConfig{};
}

} // namespace

/// Each worker reports here once its renderers are made (or failed), so that start() returns
/// only when all of them are warm.
struct Scheduler::Core::Startup {
    explicit Startup(uint32_t workers) : arrived(workers), statuses(workers), infos(workers) {}
    std::latch arrived;
    std::vector<Status> statuses; ///< by worker; each written by its worker before arriving
    std::vector<WorkerInfo> infos;
};

Scheduler::Core::Core(SchedulerConfig config, std::shared_ptr<RendererFactory> factory)
    : mConfig(std::move(config)), mFactory(std::move(factory)),
      mTileBuffers(std::make_shared<BufferPool>(mConfig.recycledTileBuffers,
                                                size_t(mConfig.recycledTileBytes))),
      mPreparedCache(mConfig.preparedCache), mQueue(usableQueueConfig(mConfig.queue)) {}

Status Scheduler::Core::start() {
    {
        Lock lock(mMutex);
        if (mState != State::kCreated)
            return {ErrorCode::kInvalidArgument, "Scheduler::start() may be called only once"};
        mState = State::kStarting;
    }
    if (Status valid = validateConfig(mConfig, mFactory.get()); !valid.isOk()) {
        Lock lock(mMutex);
        mState = State::kStopped;
        return valid;
    }
    Startup startup(mConfig.workers);
    {
        Lock lock(mMutex);
        mPreferred.assign(mConfig.workers, nullptr);
    }
    Status status;
    try {
        mTimer = std::thread([this] { timerLoop(); });
        nameThread(mTimer, "sched-timer");
        for (uint32_t i = 0; i < mConfig.workers; ++i)
            mWorkers.emplace_back([this, i, &startup] { workerMain(i, startup); });
    } catch (const std::system_error& e) {
        status = Status(ErrorCode::kInternal,
                        std::string("cannot start a scheduler thread: ") + e.what());
        // Workers that did start still arrive; count the ones that never will.
        for (size_t i = mWorkers.size(); i < mConfig.workers; ++i)
            startup.arrived.count_down();
    }
    startup.arrived.wait();
    for (const Status& s : startup.statuses)
        if (status.isOk() && !s.isOk()) status = s;
    if (!status.isOk()) {
        joinThreads();
        Lock lock(mMutex);
        mState = State::kStopped;
        return status;
    }
    Lock lock(mMutex);
    mWorkerInfo = std::move(startup.infos);
    mState = State::kRunning;
    return Status::ok();
}

void Scheduler::Core::workerMain(uint32_t index, Startup& startup) {
    nameThisThread("render-" + std::to_string(index));
    // Per thread on Linux, and inherited by the threads the renderers start below. Raising a
    // nice value needs no privilege; a failure leaves the worker at the default priority.
    if (mConfig.workerNice != 0) (void)setpriority(PRIO_PROCESS, gettid(), mConfig.workerNice);
    Result<WorkerRenderers> made = mFactory->createWorkerRenderers(index);
    if (made && made->cpu == nullptr)
        made = Status(ErrorCode::kInternal,
                      "worker " + std::to_string(index) + " has no CPU renderer");
    if (!made) {
        startup.statuses[index] = made.status();
        startup.arrived.count_down();
        return;
    }
    WorkerRenderers renderers = std::move(made).value();
    startup.infos[index] = {renderers.preferred ? renderers.preferred->name() : "",
                            renderers.cpu->name()};
    {
        Lock lock(mMutex);
        mPreferred[index] = renderers.preferred.get();
    }
    startup.arrived.count_down(); // `startup` may be gone after this
    workerLoop(renderers);
    {
        Lock lock(mMutex);
        mPreferred[index] = nullptr;
    }
    // The renderers die here, on the thread that made them (GL contexts are per thread).
}

void Scheduler::Core::joinThreads() {
    {
        Lock lock(mMutex);
        mStopThreads = true;
    }
    mWorkCv.notify_all();
    mTimerCv.notify_all();
    for (std::thread& worker : mWorkers)
        if (worker.joinable()) worker.join();
    if (mTimer.joinable()) mTimer.join();
    mWorkers.clear();
}

// ---- Core: submit --------------------------------------------------------------------------

SubmitOutcome Scheduler::Core::reject(wire::PriorityClass priority, RejectReason reason,
                                      Status status) {
    mMetrics.jobRejected(priority, reason);
    SubmitOutcome outcome;
    outcome.status = std::move(status);
    return outcome;
}

uint32_t Scheduler::Core::retryAfterMs(wire::PriorityClass priority) const {
    // Time for the workers to get through the class's queued tiles at the recent tile rate:
    // by then the queue has room again. Fairness slows a class down; the bound keeps it sane.
    const double tileMs = double(mTileNanosAverage.load(std::memory_order_relaxed)) * 1e-6;
    const double ms = double(mQueue.queuedTiles(priority)) * tileMs / mConfig.workers;
    return uint32_t(
        std::clamp(ms, double(mConfig.minRetryAfterMs), double(mConfig.maxRetryAfterMs)));
}

SubmitOutcome Scheduler::Core::submit(SessionId session, const wire::JobParams& params,
                                      dl::DisplayList list, JobCallbacks callbacks,
                                      Clock::time_point receivedAt, ListReuse reuse) {
    Result<JobPlan> plan = planJob(params, list, mConfig.jobLimits);
    if (!plan) return reject(params.priority, RejectReason::kInvalid, plan.status());
    // Build the job before taking the lock: the lock guards only bookkeeping.
    auto job = std::make_shared<ScheduledJob>(std::move(list), std::move(plan).value());
    job->session = session;
    job->priority = params.priority;
    job->requested = params.backend;
    job->callbacks = std::move(callbacks);
    job->receivedAt = receivedAt;
    job->reuse = reuse;
    if (params.deadlineMs > 0)
        job->deadline = receivedAt + std::chrono::milliseconds(params.deadlineMs);
    job->idempotencyKey = params.idempotencyKey;
    return admit(std::move(job));
}

std::optional<SubmitOutcome> Scheduler::Core::refusal(const ScheduledJob& job) {
    if (mState != State::kRunning)
        return reject(job.priority, RejectReason::kUnavailable,
                      {ErrorCode::kUnavailable,
                       mState == State::kCreated || mState == State::kStarting
                           ? "the scheduler has not started"
                           : "the scheduler is draining or stopped; retry elsewhere"});
    if (job.idempotencyKey.empty()) return std::nullopt;
    auto it = mKeys.find(job.idempotencyKey);
    if (it == mKeys.end()) return std::nullopt;
    SubmitOutcome outcome = reject(job.priority, RejectReason::kDuplicate,
                                   {ErrorCode::kAlreadyExists, "idempotency key matches job " +
                                                                   std::to_string(it->second) +
                                                                   ", still queued or running"});
    outcome.job = it->second;
    return outcome;
}

SubmitOutcome Scheduler::Core::admit(JobPtr job) {
    Lock lock(mMutex);
    if (std::optional<SubmitOutcome> refused = refusal(*job)) return std::move(*refused);
    const JobId id = mNextId;
    if (Status queued = mQueue.push(id, job->priority, job->plan.tileCount()); !queued.isOk()) {
        const uint32_t retryMs = retryAfterMs(job->priority);
        SubmitOutcome outcome = reject(job->priority, RejectReason::kBusy,
                                       {ErrorCode::kBusy, queued.message() + "; retry after " +
                                                              std::to_string(retryMs) + " ms"});
        outcome.retryAfterMs = retryMs;
        return outcome;
    }
    ++mNextId;
    job->id = id;
    mJobs.emplace(id, job);
    if (!job->idempotencyKey.empty()) mKeys.emplace(job->idempotencyKey, id);
    const bool earliestDeadline =
        job->deadline && (mDeadlines.empty() || *job->deadline < mDeadlines.begin()->first);
    if (job->deadline) mDeadlines.emplace(*job->deadline, id);
    ++mLiveJobs;
    mMetrics.jobAccepted(job->priority);
    SubmitOutcome outcome;
    outcome.job = id;
    outcome.plan = job->plan;
    lock.unlock();
    // Several idle workers can share a job of several tiles.
    if (job->plan.tileCount() > 1)
        mWorkCv.notify_all();
    else
        mWorkCv.notify_one();
    if (earliestDeadline) mTimerCv.notify_one();
    return outcome;
}

// ---- Core: ending jobs ---------------------------------------------------------------------

bool Scheduler::Core::terminate(ScheduledJob& job, Status status, JobOutcome outcome,
                                uint32_t retryAfterMs) {
    if (job.completed || job.terminal) return false;
    job.terminal = std::move(status);
    job.terminalOutcome = outcome;
    job.terminalRetryAfterMs = retryAfterMs;
    job.cancel.store(true, std::memory_order_relaxed);
    if (job.queued) {
        mQueue.remove(job.id);
        job.queued = false;
    }
    return job.inFlight == 0;
}

void Scheduler::Core::terminateFromCaller(ScheduledJob& job, Status status, JobOutcome outcome,
                                          uint32_t retryAfterMs) {
    // Callbacks never run on the caller's thread (it may be an I/O thread holding its own
    // locks): the timer thread delivers.
    if (terminate(job, std::move(status), outcome, retryAfterMs)) {
        mPending.push_back(takeCompletion(job));
        mTimerCv.notify_one();
    }
}

PendingCompletion Scheduler::Core::takeCompletion(ScheduledJob& job) {
    TESSERA_CHECK(!job.completed && job.inFlight == 0);
    job.completed = true;
    JobCompletion completion;
    completion.job = job.id;
    completion.session = job.session;
    completion.tilesDone = job.tilesDone;
    completion.tilesTotal = job.plan.tileCount();
    completion.elapsed = Clock::now() - job.receivedAt;
    JobOutcome outcome = JobOutcome::kOk;
    if (job.terminal) {
        completion.status = *job.terminal;
        completion.retryAfterMs = job.terminalRetryAfterMs;
        outcome = job.terminalOutcome;
    }
    mMetrics.jobCompleted(job.priority, outcome, completion.elapsed);
    if (!job.idempotencyKey.empty()) mKeys.erase(job.idempotencyKey);
    if (job.deadline) mDeadlines.erase({*job.deadline, job.id});
    // The job ends here: nothing calls its callbacks again, so hand them over.
    PendingCompletion pending{std::move(job.callbacks.onComplete), std::move(completion)};
    job.callbacks.onTile = nullptr;
    mJobs.erase(job.id); // may drop the last reference to `job` held by the map only
    return pending;
}

void Scheduler::Core::deliver(std::vector<PendingCompletion>& completions) {
    for (PendingCompletion& pending : completions)
        if (pending.onComplete) pending.onComplete(std::move(pending.completion));
    Lock lock(mMutex);
    TESSERA_CHECK(mLiveJobs >= completions.size());
    mLiveJobs -= uint32_t(completions.size());
    const bool idle = mLiveJobs == 0;
    lock.unlock();
    completions.clear();
    if (idle) mIdleCv.notify_all();
}

Status Scheduler::Core::cancel(SessionId session, JobId id) {
    Lock lock(mMutex);
    auto it = mJobs.find(id);
    if (it == mJobs.end() || it->second->session != session)
        return {ErrorCode::kNotFound, "no live job " + std::to_string(id) + " in this session"};
    terminateFromCaller(*it->second, {ErrorCode::kCancelled, "job cancelled by request"},
                        JobOutcome::kCancelled, 0);
    return Status::ok();
}

uint32_t Scheduler::Core::cancelSession(SessionId session) {
    Lock lock(mMutex);
    std::vector<JobPtr> mine;
    for (const auto& [id, job] : mJobs)
        if (job->session == session && !job->terminal) mine.push_back(job);
    for (const JobPtr& job : mine)
        terminateFromCaller(*job, {ErrorCode::kCancelled, "the session closed"},
                            JobOutcome::kCancelled, 0);
    return uint32_t(mine.size());
}

DrainReport Scheduler::Core::drain(std::chrono::milliseconds grace) {
    Lock lock(mMutex);
    if (mState == State::kRunning) mState = State::kDraining;
    if (mState == State::kCreated) mState = State::kStopped;
    DrainReport report;
    report.jobsAtStart = mLiveJobs;
    mIdleCv.wait_for(lock, grace, [this] { return mLiveJobs == 0; });
    std::vector<JobPtr> rest;
    for (const auto& [id, job] : mJobs)
        if (!job->terminal) rest.push_back(job);
    for (const JobPtr& job : rest)
        terminateFromCaller(*job,
                            {ErrorCode::kUnavailable,
                             "the daemon is shutting down and the job did not finish in the drain "
                             "grace period; resubmit it (elsewhere)"},
                            JobOutcome::kUnavailable, 0);
    report.jobsCancelled = uint32_t(rest.size());
    // In-flight tiles stop at their next tile boundary; their workers deliver the rest.
    mIdleCv.wait(lock, [this] { return mLiveJobs == 0; });
    return report;
}

void Scheduler::Core::stop() {
    (void)drain(std::chrono::milliseconds(0));
    joinThreads();
    Lock lock(mMutex);
    mState = State::kStopped;
}

// ---- Core: observation ---------------------------------------------------------------------

SchedulerMetricsSnapshot Scheduler::Core::metrics() const {
    SchedulerMetricsSnapshot out;
    mMetrics.fillCounters(out);
    out.preparedCache = mPreparedCache.stats();
    Lock lock(mMutex);
    for (uint32_t c = 0; c < wire::kPriorityClassCount; ++c) {
        out.queuedJobs[c] = mQueue.queuedJobs(wire::PriorityClass(c));
        out.queuedTiles[c] = mQueue.queuedTiles(wire::PriorityClass(c));
    }
    out.liveJobs = uint32_t(mJobs.size());
    out.workers = uint32_t(mWorkerInfo.size());
    out.busyWorkers = mBusyWorkers;
    out.accepting = mState == State::kRunning;
    for (uint32_t w = 0; w < mPreferred.size(); ++w)
        if (const render::Renderer* r = mPreferred[w])
            out.backends.push_back({w, r->name(), r->report()});
    return out;
}

std::vector<WorkerInfo> Scheduler::Core::workers() const {
    Lock lock(mMutex);
    return mWorkerInfo;
}

} // namespace tessera::server
