// The scheduler's threads: workers that render tiles, and the timer thread that expires
// deadlines and delivers completions of jobs ended from a caller's thread.

#include "scheduler_core.h"
#include "tessera/dl/assert.h"

#include <new>

namespace tessera::server {
namespace {

Status deadlineStatus(const ScheduledJob& job, uint32_t tilesDone) {
    const auto ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(*job.deadline - job.receivedAt);
    return {ErrorCode::kDeadlineExceeded, "the job's deadline of " + std::to_string(ms.count()) +
                                              " ms passed after " + std::to_string(tilesDone) +
                                              " of " + std::to_string(job.plan.tileCount()) +
                                              " tiles"};
}

/// The renderer a tile of `job` starts on: the worker's preferred one, unless the job asked for
/// the CPU, asked for a kind the preferred renderer is not, or already fell back.
render::Renderer* pickRenderer(const ScheduledJob& job, const WorkerRenderers& renderers) {
    render::Renderer* preferred = renderers.preferred.get();
    if (preferred == nullptr || job.requested == render::BackendKind::kCpu ||
        job.useCpu.load(std::memory_order_relaxed))
        return renderers.cpu.get();
    if (job.requested != render::BackendKind::kAuto && job.requested != preferred->kind())
        return renderers.cpu.get();
    return preferred;
}

} // namespace

/// Renders `options`' region of `job` with `renderer`, from the job's prepared list for that
/// backend; the first tile to get here gets it (kept from an earlier job of a shared list, or
/// prepared now) while later ones wait, so a job's geometry is built at most once however its tiles
/// are spread over the workers.
Status Scheduler::Core::renderWith(ScheduledJob& job, render::Renderer& renderer,
                                   const render::RenderTarget& target,
                                   render::RenderOptions options) {
    {
        std::lock_guard<std::mutex> lock(job.prepareMutex);
        ScheduledJob::Prepared& slot = job.prepared[size_t(renderer.kind())];
        if (!slot.done) {
            const render::PixelLayout layout = render::PixelLayout::of(target);
            const auto prepare = [&] { return renderer.prepare(job.list, options, layout); };
            auto prepared =
                job.reuse == ListReuse::kShared
                    ? mPreparedCache.get(job.list, renderer.kind(), options, layout, prepare)
                    : prepare();
            if (!prepared) return prepared.status();
            slot.list = std::move(prepared).value();
            slot.done = true;
        }
        options.prepared = slot.list.get();
    }
    return renderer.render(job.list, target, options);
}

// ---- Workers -------------------------------------------------------------------------------

void Scheduler::Core::workerLoop(WorkerRenderers& renderers) {
    for (;;) {
        JobPtr job;
        uint32_t tile = 0, count = 1;
        {
            Lock lock(mMutex);
            mWorkCv.wait(lock, [this] { return mStopThreads || !mQueue.isEmpty(); });
            // Threads stop only after a drain, when the queue is empty.
            if (mStopThreads) return;
            // More queued jobs than workers: every other worker has a job of its own, so this
            // one takes a run of tiles. Otherwise tiles go one by one, spread over the workers.
            const uint32_t queuedJobs = mQueue.queuedJobs(wire::PriorityClass::kInteractive) +
                                        mQueue.queuedJobs(wire::PriorityClass::kBatch);
            const uint32_t claim = queuedJobs > mConfig.workers ? mConfig.maxTilesPerClaim : 1u;
            const std::optional<TileTicket> ticket = mQueue.next(claim);
            auto it = mJobs.find(ticket->job);
            TESSERA_CHECK(it != mJobs.end()); // a queued job is live
            job = it->second;
            if (ticket->lastOfJob) job->queued = false;
            ++job->inFlight;
            ++mBusyWorkers;
            tile = ticket->tile;
            count = ticket->count;
        }
        runTiles(*job, tile, count, renderers);
        finishTile(*job);
    }
}

void Scheduler::Core::runTiles(ScheduledJob& job, uint32_t first, uint32_t count,
                               WorkerRenderers& renderers) {
    std::vector<TileResult> results;
    results.reserve(count);
    Status failure;
    for (uint32_t tile = first; tile < first + count; ++tile) {
        // Tile boundary: a job that ended while this tile waited is not rendered further.
        if (job.cancel.load(std::memory_order_relaxed)) return;
        if (job.deadline && Clock::now() >= *job.deadline) {
            deliverTiles(job, results);
            Lock lock(mMutex);
            (void)terminate(job, deadlineStatus(job, job.tilesDone), JobOutcome::kDeadlineExceeded);
            return; // finishTile() completes it: this claim is still counted in flight
        }
        TileResult& result = results.emplace_back();
        const Clock::time_point started = Clock::now();
        failure = renderTile(job, tile, renderers, result);
        recordTileTime(Clock::now() - started);
        if (!failure.isOk()) {
            results.pop_back();
            break;
        }
    }
    // The tiles of one claim go to the client together: one write, one wakeup.
    deliverTiles(job, results);
    if (failure.isOk()) return;
    // A kCancelled caused by our own cancel flag finds the job already terminal: no-op.
    Lock lock(mMutex);
    (void)terminate(job, std::move(failure), JobOutcome::kError);
}

Status Scheduler::Core::renderTile(ScheduledJob& job, uint32_t tile, WorkerRenderers& renderers,
                                   TileResult& result) {
    const render::PixelRect rect = job.plan.tileRect(tile);
    result.strideBytes = size_t(rect.width) * job.plan.bytesPerPixel();
    try {
        result.pixels = mTileBuffers->acquire(result.strideBytes * rect.height);
    } catch (const std::bad_alloc&) {
        return {ErrorCode::kOutOfMemory, "no memory for a " + std::to_string(rect.width) + "x" +
                                             std::to_string(rect.height) + " tile"};
    }
    const render::RenderTarget target{job.plan.format,    rect.width,           rect.height,
                                      result.strideBytes, result.pixels.data(), job.plan.spots};
    render::RenderOptions options = job.plan.tileOptions(tile);
    options.cancel = &job.cancel;
    render::Renderer* renderer = pickRenderer(job, renderers);
    Status status = renderWith(job, *renderer, target, options);
    if (!status.isOk() && renderer != renderers.cpu.get() &&
        status.code() != ErrorCode::kCancelled) {
        // The preferred (GPU) renderer failed: lost context, an error, or a construct it does
        // not draw. This tile and the rest of the job go to the CPU (DESIGN: Server, fallback).
        if (!job.useCpu.exchange(true)) mMetrics.fallbackJob();
        mMetrics.fallbackTile();
        renderer = renderers.cpu.get();
        status = renderWith(job, *renderer, target, options);
    }
    if (!status.isOk()) return status;
    result.job = job.id;
    result.session = job.session;
    result.tile = tile;
    result.rect = rect;
    result.format = job.plan.format;
    result.backend = renderer->kind();
    result.backendName = renderer->name();
    result.fellBack = renderer == renderers.cpu.get() && job.useCpu.load(std::memory_order_relaxed);
    return Status::ok();
}

void Scheduler::Core::deliverTiles(ScheduledJob& job, std::vector<TileResult>& results) {
    if (results.empty()) return;
    {
        Lock lock(mMutex);
        if (job.terminal) return; // ended while these tiles rendered: its client has gone
        for (TileResult& result : results)
            result.tilesDone = ++job.tilesDone;
    }
    if (!job.firstTileSeen.exchange(true))
        mMetrics.firstTile(job.priority, Clock::now() - job.receivedAt);
    for (TileResult& result : results) {
        result.tilesTotal = job.plan.tileCount();
        mMetrics.tileRendered(result.backend);
        if (job.callbacks.onTile) job.callbacks.onTile(std::move(result));
    }
    results.clear();
}

void Scheduler::Core::finishTile(ScheduledJob& job) {
    std::vector<PendingCompletion> done;
    {
        Lock lock(mMutex);
        --job.inFlight;
        --mBusyWorkers;
        const bool finished =
            job.terminal || (!job.queued && job.tilesDone == job.plan.tileCount());
        if (finished && job.inFlight == 0 && !job.completed) done.push_back(takeCompletion(job));
    }
    if (!done.empty()) deliver(done);
}

void Scheduler::Core::recordTileTime(Clock::duration elapsed) {
    // An exponential moving average (1/8 weight); racing updates may lose one sample, which a
    // retry hint can afford.
    const int64_t sample = std::chrono::duration_cast<std::chrono::nanoseconds>(elapsed).count();
    const int64_t average = mTileNanosAverage.load(std::memory_order_relaxed);
    mTileNanosAverage.store(average + (sample - average) / 8, std::memory_order_relaxed);
}

// ---- Timer thread --------------------------------------------------------------------------

void Scheduler::Core::timerLoop() {
    std::vector<PendingCompletion> batch;
    Lock lock(mMutex);
    for (;;) {
        expireDeadlines(Clock::now(), batch);
        for (PendingCompletion& pending : mPending)
            batch.push_back(std::move(pending));
        mPending.clear();
        if (!batch.empty()) {
            lock.unlock();
            deliver(batch);
            lock.lock();
            continue;
        }
        // Threads stop only after a drain: nothing is left to deliver.
        if (mStopThreads) return;
        if (mDeadlines.empty())
            mTimerCv.wait(lock);
        else
            mTimerCv.wait_until(lock, mDeadlines.begin()->first);
    }
}

void Scheduler::Core::expireDeadlines(Clock::time_point now, std::vector<PendingCompletion>& out) {
    std::vector<JobId> expired;
    while (!mDeadlines.empty() && mDeadlines.begin()->first <= now) {
        expired.push_back(mDeadlines.begin()->second);
        mDeadlines.erase(mDeadlines.begin());
    }
    for (JobId id : expired) {
        auto it = mJobs.find(id);
        if (it == mJobs.end()) continue;
        ScheduledJob& job = *it->second;
        // Queued: it ends here. In flight: its cancel flag stops the tile at the renderer's next
        // tile boundary and the worker completes it.
        if (terminate(job, deadlineStatus(job, job.tilesDone), JobOutcome::kDeadlineExceeded))
            out.push_back(takeCompletion(job));
    }
}

} // namespace tessera::server
