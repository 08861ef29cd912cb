// Scheduler behaviour with test renderers: warm start, fairness on real threads, BUSY, cancel,
// sessions, deadlines, idempotency, drain. Synchronization is by gates and condition variables;
// the only clocks read are the ones the behaviour under test is about (deadlines, grace, BUSY
// latency).

#include "test_renderers.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <optional>
#include <sstream>
#include <thread>

namespace tessera::server {
namespace {

using namespace testing;
using std::chrono::milliseconds;
using wire::PriorityClass;

class SchedulerTest : public ::testing::Test {
  protected:
    /// A started scheduler whose workers render through GatedRenderers on mGate.
    std::unique_ptr<Scheduler> makeScheduler(uint32_t workers = 1, SchedulerConfig config = {}) {
        config.workers = workers;
        auto scheduler = std::make_unique<Scheduler>(config, gatedCpuFactory(mGate));
        EXPECT_TRUE(scheduler->start().isOk());
        return scheduler;
    }
    /// Submits a job expected to be accepted; returns its id.
    JobId accept(Scheduler& scheduler, const wire::JobParams& params, const JobWatcher& watcher,
                 SessionId session = 1) {
        SubmitOutcome outcome = scheduler.submit(session, params, mList, watcher.callbacks());
        EXPECT_TRUE(outcome.status.isOk()) << outcome.status.toString();
        return outcome.job;
    }

    std::shared_ptr<RenderGate> mGate = std::make_shared<RenderGate>(/*open=*/false);
    dl::DisplayList mList = sampleList();
};

TEST_F(SchedulerTest, WorkersAreWarmWhenStartReturns) {
    auto factory = gatedCpuFactory(mGate);
    SchedulerConfig config;
    config.workers = 3;
    Scheduler scheduler(config, factory);
    EXPECT_TRUE(scheduler.workers().empty());
    ASSERT_TRUE(scheduler.start().isOk());
    EXPECT_EQ(factory->mCreated.load(), 3u);
    ASSERT_EQ(scheduler.workers().size(), 3u);
    EXPECT_EQ(scheduler.workers()[0].cpu, "cpu");
    EXPECT_EQ(scheduler.workers()[0].preferred, "");
    EXPECT_TRUE(scheduler.metrics().accepting);
    EXPECT_EQ(scheduler.metrics().workers, 3u);
    EXPECT_EQ(scheduler.start().code(), ErrorCode::kInvalidArgument); // once only
}

TEST_F(SchedulerTest, FailedWorkerStartFailsStartAndRefusesJobs) {
    auto factory =
        std::make_shared<LambdaRendererFactory>([](uint32_t index) -> Result<WorkerRenderers> {
            if (index == 1) return Status(ErrorCode::kInternal, "no device for worker 1");
            WorkerRenderers r;
            r.cpu = render::createNullRenderer();
            return r;
        });
    SchedulerConfig config;
    config.workers = 2;
    Scheduler scheduler(config, factory);
    const Status started = scheduler.start();
    EXPECT_EQ(started.code(), ErrorCode::kInternal);
    EXPECT_EQ(started.message(), "no device for worker 1");
    JobWatcher watcher;
    SubmitOutcome outcome =
        scheduler.submit(1, sizedParams(32, 32, 16), mList, watcher.callbacks());
    EXPECT_EQ(outcome.status.code(), ErrorCode::kUnavailable);
}

TEST_F(SchedulerTest, TilesPerClaimIsCheckedAtStart) {
    for (uint32_t claim : {0u, 1u, 64u, 65u}) {
        SchedulerConfig config;
        config.maxTilesPerClaim = claim;
        Scheduler scheduler(config, gatedCpuFactory(std::make_shared<RenderGate>()));
        const Status started = scheduler.start();
        if (claim == 1 || claim == 64) {
            EXPECT_TRUE(started.isOk()) << claim << ": " << started.toString();
        } else {
            EXPECT_EQ(started.code(), ErrorCode::kInvalidArgument) << claim;
            EXPECT_NE(started.message().find("maxTilesPerClaim must be in 1..64"),
                      std::string::npos)
                << started.message();
        }
    }
}

TEST_F(SchedulerTest, NotStartedRefusesJobs) {
    Scheduler scheduler({}, gatedCpuFactory(mGate));
    JobWatcher watcher;
    SubmitOutcome outcome =
        scheduler.submit(1, sizedParams(32, 32, 16), mList, watcher.callbacks());
    EXPECT_EQ(outcome.status.code(), ErrorCode::kUnavailable);
    EXPECT_EQ(scheduler.metrics().jobsRejected[0][size_t(RejectReason::kUnavailable)], 1u);
}

TEST_F(SchedulerTest, InvalidParamsAreRefusedWithThePlanningError) {
    auto scheduler = makeScheduler();
    JobWatcher watcher;
    SubmitOutcome outcome =
        scheduler->submit(1, sizedParams(32, 32, 7), mList, watcher.callbacks());
    EXPECT_EQ(outcome.status.code(), ErrorCode::kLimitExceeded);
    EXPECT_EQ(scheduler->metrics().jobsRejected[0][size_t(RejectReason::kInvalid)], 1u);
    EXPECT_FALSE(watcher.isDone());
}

TEST_F(SchedulerTest, CompletesWithEveryTileAndProgress) {
    mGate->open();
    auto scheduler = makeScheduler(2);
    JobWatcher watcher;
    const JobId id = accept(*scheduler, sizedParams(50, 40, 16), watcher);
    const JobCompletion done = watcher.waitDone();
    EXPECT_TRUE(done.status.isOk()) << done.status.toString();
    EXPECT_EQ(done.job, id);
    EXPECT_EQ(done.tilesDone, 12u);
    EXPECT_EQ(done.tilesTotal, 12u);
    std::vector<TileResult> tiles = watcher.tiles();
    ASSERT_EQ(tiles.size(), 12u);
    std::vector<bool> seen(12, false), progress(13, false);
    for (const TileResult& t : tiles) {
        EXPECT_EQ(t.job, id);
        EXPECT_EQ(t.tilesTotal, 12u);
        EXPECT_EQ(t.backendName, "cpu");
        EXPECT_EQ(t.pixels.size(), t.strideBytes * t.rect.height);
        EXPECT_EQ(t.strideBytes, t.rect.width * 4u);
        seen[t.tile] = true;
        progress[t.tilesDone] = true;
    }
    for (uint32_t i = 0; i < 12; ++i)
        EXPECT_TRUE(seen[i]) << "tile " << i;
    for (uint32_t i = 1; i <= 12; ++i)
        EXPECT_TRUE(progress[i]) << "progress " << i;
    const SchedulerMetricsSnapshot m = scheduler->metrics();
    EXPECT_EQ(m.jobsAccepted[0], 1u);
    EXPECT_EQ(m.jobsCompleted[0][size_t(JobOutcome::kOk)], 1u);
    EXPECT_EQ(m.tilesRendered[size_t(render::BackendKind::kCpu)], 12u);
    EXPECT_EQ(m.firstTileLatency[0].count, 1u);
    EXPECT_EQ(m.jobLatency[0].count, 1u);
    EXPECT_EQ(m.liveJobs, 0u);
}

TEST_F(SchedulerTest, InteractiveTilesInterleaveAheadOfABatchJobOnTheWorker) {
    SchedulerConfig config;
    config.queue.classes[0].weight = 4;
    config.queue.classes[1].weight = 1;
    auto scheduler = makeScheduler(1, config);
    std::mutex mutex;
    std::vector<std::string> order;
    auto record = [&](const char* tag) {
        JobCallbacks callbacks;
        callbacks.onTile = [&, tag](TileResult&& t) {
            std::lock_guard lock(mutex);
            order.push_back(tag + std::to_string(t.tile));
        };
        return callbacks;
    };
    JobWatcher batchDone, interactiveDone;
    JobCallbacks batch = record("B"), interactive = record("I");
    batch.onComplete = batchDone.callbacks().onComplete;
    interactive.onComplete = interactiveDone.callbacks().onComplete;
    ASSERT_TRUE(
        scheduler->submit(1, sizedParams(16 * 20, 16, 16, PriorityClass::kBatch), mList, batch)
            .status.isOk());
    ASSERT_TRUE(mGate->waitForCalls(1)); // B0 is on the worker
    ASSERT_TRUE(
        scheduler->submit(2, sizedParams(16 * 8, 16, 16), mList, interactive).status.isOk());
    mGate->open();
    EXPECT_TRUE(interactiveDone.waitDone().status.isOk());
    EXPECT_TRUE(batchDone.waitDone().status.isOk());
    std::vector<std::string> want = {"B0", "I0", "I1", "I2", "I3", "B1", "I4", "I5", "I6", "I7"};
    for (int i = 2; i < 20; ++i) {
        std::string name = "B"; // not "B" + …: GCC 12's -Wrestrict misfires on it here at -O3
        name += std::to_string(i);
        want.push_back(std::move(name));
    }
    EXPECT_EQ(order, want);
}

TEST_F(SchedulerTest, UnderLoadFirstTilesGoFirstAndTheRestComeInRuns) {
    auto scheduler = makeScheduler(1); // maxTilesPerClaim = 4
    std::mutex mutex;
    std::vector<std::string> order; // "A1@6": tile 1 of job A delivered after 6 render calls
    auto record = [&](const char* tag, const JobWatcher& watcher) {
        JobCallbacks callbacks = watcher.callbacks();
        callbacks.onTile = [&, tag](TileResult&& t) {
            std::lock_guard lock(mutex);
            order.push_back(tag + std::to_string(t.tile) + "@" +
                            std::to_string(mGate->calls().size()));
        };
        return callbacks;
    };
    JobWatcher a, b, c;
    // Tell the jobs apart by output width; 4 tiles each.
    ASSERT_TRUE(scheduler->submit(1, sizedParams(64, 16, 16), mList, record("A", a)).status.isOk());
    ASSERT_TRUE(mGate->waitForCalls(1)); // A0 is on the worker
    ASSERT_TRUE(scheduler->submit(1, sizedParams(80, 16, 16), mList, record("B", b))
                    .status.isOk()); // 5 tiles
    ASSERT_TRUE(scheduler->submit(1, sizedParams(48, 16, 16), mList, record("C", c))
                    .status.isOk()); // 3 tiles
    mGate->open();
    for (const JobWatcher* w : {&a, &b, &c})
        EXPECT_TRUE(w->waitDone().status.isOk());
    // Fresh jobs' first tiles go ahead of A's rest. Then, with more jobs queued than workers,
    // each claim is a run of one job's tiles, delivered when the run is done, as long as the
    // class's credit (interactive weight 4 per round) lasts: A1 takes the round's last unit,
    // B1..B4 a whole round, C1..C2 the next. A, left alone, goes tile by tile.
    const std::vector<std::string> want = {"A0@1", "B0@2", "C0@3",  "A1@4",  "B1@8",  "B2@8",
                                           "B3@8", "B4@8", "C1@10", "C2@10", "A2@11", "A3@12"};
    EXPECT_EQ(order, want);
}

TEST_F(SchedulerTest, FullQueueAnswersBusyAtOnce) {
    SchedulerConfig config;
    config.queue.classes[0].maxQueuedJobs = 2;
    auto scheduler = makeScheduler(1, config);
    JobWatcher a, b, c, d;
    accept(*scheduler, sizedParams(64, 16, 16), a); // 4 tiles; A0 goes to the worker
    ASSERT_TRUE(mGate->waitForCalls(1));
    accept(*scheduler, sizedParams(64, 16, 16), b);
    const auto before = Clock::now();
    SubmitOutcome busy = scheduler->submit(1, sizedParams(64, 16, 16), mList, c.callbacks());
    const auto took = Clock::now() - before;
    EXPECT_EQ(busy.status.code(), ErrorCode::kBusy) << busy.status.toString();
    EXPECT_LT(took, milliseconds(5));
    EXPECT_GE(busy.retryAfterMs, config.minRetryAfterMs);
    EXPECT_LE(busy.retryAfterMs, config.maxRetryAfterMs);
    EXPECT_NE(busy.status.message().find("retry after"), std::string::npos);
    // The batch class has its own bound.
    accept(*scheduler, sizedParams(64, 16, 16, PriorityClass::kBatch), d);
    const SchedulerMetricsSnapshot m = scheduler->metrics();
    EXPECT_EQ(m.jobsRejected[0][size_t(RejectReason::kBusy)], 1u);
    EXPECT_EQ(m.queuedJobs[0], 2u);
    EXPECT_EQ(m.queuedTiles[0], 3u + 4u);
    EXPECT_EQ(m.queuedJobs[1], 1u);
    EXPECT_EQ(m.busyWorkers, 1u);
    mGate->open();
    EXPECT_TRUE(a.waitDone().status.isOk());
    EXPECT_FALSE(c.isDone()); // never accepted: never completed
}

TEST_F(SchedulerTest, CancelMidJobFreesTheWorkerWithinOneTile) {
    auto scheduler = makeScheduler(1);
    JobWatcher a, b;
    const JobId idA = accept(*scheduler, sizedParams(16 * 10, 16, 16), a); // width 160
    ASSERT_TRUE(mGate->waitForCalls(1));                                   // A0 in flight
    accept(*scheduler, sizedParams(16 * 3, 16, 16), b);                    // width 48
    ASSERT_TRUE(scheduler->cancel(1, idA).isOk());
    // The gate is still closed: A's tile stopped on its cancel flag, not by finishing.
    const JobCompletion doneA = a.waitDone();
    EXPECT_EQ(doneA.status.code(), ErrorCode::kCancelled);
    EXPECT_EQ(doneA.tilesDone, 0u);
    EXPECT_EQ(doneA.tilesTotal, 10u);
    ASSERT_TRUE(mGate->waitForCalls(2)); // the worker took B's first tile
    mGate->open();
    EXPECT_TRUE(b.waitDone().status.isOk());
    const std::vector<RenderCall> calls = mGate->calls();
    ASSERT_EQ(calls.size(), 4u); // A0 (stopped), then B0..B2: A rendered no second tile
    EXPECT_EQ(calls[0].outputWidth, 160u);
    for (size_t i = 1; i < calls.size(); ++i)
        EXPECT_EQ(calls[i].outputWidth, 48u);
    EXPECT_TRUE(a.tiles().empty());
    EXPECT_EQ(a.completions(), 1u);
    EXPECT_EQ(scheduler->cancel(1, idA).code(), ErrorCode::kNotFound); // gone
    EXPECT_EQ(scheduler->metrics().jobsCompleted[0][size_t(JobOutcome::kCancelled)], 1u);
}

TEST_F(SchedulerTest, CancelOnlyReachesTheOwningSession) {
    auto scheduler = makeScheduler(1);
    JobWatcher a;
    const JobId id = accept(*scheduler, sizedParams(32, 16, 16), a, /*session=*/7);
    EXPECT_EQ(scheduler->cancel(8, id).code(), ErrorCode::kNotFound);
    EXPECT_EQ(scheduler->cancel(7, id + 100).code(), ErrorCode::kNotFound);
    mGate->open();
    EXPECT_TRUE(a.waitDone().status.isOk());
}

TEST_F(SchedulerTest, CancelSessionEndsQueuedAndInFlightJobsOfThatSessionOnly) {
    auto scheduler = makeScheduler(1);
    JobWatcher inFlight, queued, other;
    accept(*scheduler, sizedParams(64, 16, 16), inFlight, 7);
    ASSERT_TRUE(mGate->waitForCalls(1));
    accept(*scheduler, sizedParams(64, 16, 16), queued, 7);
    accept(*scheduler, sizedParams(64, 16, 16), other, 8);
    EXPECT_EQ(scheduler->cancelSession(7), 2u);
    EXPECT_EQ(queued.waitDone().status.code(), ErrorCode::kCancelled);
    EXPECT_EQ(inFlight.waitDone().status.code(), ErrorCode::kCancelled);
    EXPECT_FALSE(other.isDone());
    mGate->open();
    EXPECT_TRUE(other.waitDone().status.isOk());
    EXPECT_EQ(other.tiles().size(), 4u);
    EXPECT_EQ(scheduler->cancelSession(7), 0u);
}

TEST_F(SchedulerTest, DeadlinePassesWhileQueued) {
    auto scheduler = makeScheduler(1);
    JobWatcher blocker, late;
    accept(*scheduler, sizedParams(32, 16, 16), blocker);
    ASSERT_TRUE(mGate->waitForCalls(1));
    wire::JobParams params = sizedParams(32, 16, 16);
    params.deadlineMs = 5;
    accept(*scheduler, params, late);
    // The worker stays blocked: the timer thread ends the queued job.
    const JobCompletion done = late.waitDone();
    EXPECT_EQ(done.status.code(), ErrorCode::kDeadlineExceeded) << done.status.toString();
    EXPECT_EQ(done.tilesDone, 0u);
    EXPECT_GE(done.elapsed, milliseconds(5));
    EXPECT_EQ(mGate->calls().size(), 1u);
    mGate->open();
    EXPECT_TRUE(blocker.waitDone().status.isOk());
    EXPECT_EQ(scheduler->metrics().jobsCompleted[0][size_t(JobOutcome::kDeadlineExceeded)], 1u);
}

TEST_F(SchedulerTest, DeadlineStopsAnInFlightTile) {
    auto scheduler = makeScheduler(1);
    JobWatcher watcher;
    wire::JobParams params = sizedParams(64, 16, 16);
    params.deadlineMs = 20;
    accept(*scheduler, params, watcher);
    // Tile 0 blocks on the closed gate until the deadline raises its cancel flag.
    const JobCompletion done = watcher.waitDone();
    EXPECT_EQ(done.status.code(), ErrorCode::kDeadlineExceeded) << done.status.toString();
    EXPECT_GE(done.elapsed, milliseconds(20));
    EXPECT_EQ(mGate->calls().size(), 1u);
}

TEST_F(SchedulerTest, DeadlineAlreadyPassedRendersNothing) {
    mGate->open();
    auto scheduler = makeScheduler(1);
    JobWatcher watcher;
    wire::JobParams params = sizedParams(64, 16, 16);
    params.deadlineMs = 1000;
    SubmitOutcome outcome = scheduler->submit(1, params, mList, watcher.callbacks(),
                                              Clock::now() - std::chrono::seconds(5));
    ASSERT_TRUE(outcome.status.isOk());
    EXPECT_EQ(watcher.waitDone().status.code(), ErrorCode::kDeadlineExceeded);
    EXPECT_TRUE(mGate->calls().empty()); // checked while queued or at the first tile boundary
}

TEST_F(SchedulerTest, IdempotencyKeyRefusesADuplicateWhileTheFirstIsLive) {
    auto scheduler = makeScheduler(1);
    wire::JobParams params = sizedParams(32, 16, 16);
    params.idempotencyKey = "print-42";
    JobWatcher first, again, later;
    const JobId id = accept(*scheduler, params, first, 1);
    SubmitOutcome dup = scheduler->submit(2, params, mList, again.callbacks());
    EXPECT_EQ(dup.status.code(), ErrorCode::kAlreadyExists);
    EXPECT_EQ(dup.job, id);
    EXPECT_NE(dup.status.message().find("job " + std::to_string(id)), std::string::npos)
        << dup.status.message();
    mGate->open();
    EXPECT_TRUE(first.waitDone().status.isOk());
    EXPECT_EQ(first.tiles().size(), 2u); // rendered once
    // Finished: the key is free again.
    const JobId second = accept(*scheduler, params, later, 1);
    EXPECT_NE(second, id);
    EXPECT_TRUE(later.waitDone().status.isOk());
    EXPECT_FALSE(again.isDone());
    EXPECT_EQ(scheduler->metrics().jobsRejected[0][size_t(RejectReason::kDuplicate)], 1u);
}

TEST_F(SchedulerTest, DrainWithGraceFinishesQueuedAndInFlightJobs) {
    auto scheduler = makeScheduler(2);
    std::vector<JobWatcher> watchers(6);
    for (JobWatcher& w : watchers)
        accept(*scheduler, sizedParams(48, 32, 16), w);
    ASSERT_TRUE(mGate->waitForCalls(2));
    std::thread drainer([&] {
        const DrainReport report = scheduler->drain(std::chrono::minutes(1));
        EXPECT_EQ(report.jobsAtStart, 6u);
        EXPECT_EQ(report.jobsCancelled, 0u);
    });
    while (scheduler->metrics().accepting)
        std::this_thread::yield(); // the drain has begun
    JobWatcher refused;
    EXPECT_EQ(
        scheduler->submit(1, sizedParams(48, 32, 16), mList, refused.callbacks()).status.code(),
        ErrorCode::kUnavailable);
    mGate->open();
    drainer.join();
    for (JobWatcher& w : watchers) {
        EXPECT_TRUE(w.isDone()); // drain returned only after every completion
        EXPECT_TRUE(w.waitDone().status.isOk());
        EXPECT_EQ(w.tiles().size(), 6u);
    }
}

TEST_F(SchedulerTest, DrainWithoutGraceEndsEverythingRetryably) {
    auto scheduler = makeScheduler(1);
    JobWatcher inFlight, queued;
    accept(*scheduler, sizedParams(64, 16, 16), inFlight);
    ASSERT_TRUE(mGate->waitForCalls(1));
    accept(*scheduler, sizedParams(64, 16, 16, PriorityClass::kBatch), queued);
    const DrainReport report = scheduler->drain(milliseconds(0)); // the gate stays closed
    EXPECT_EQ(report.jobsAtStart, 2u);
    EXPECT_EQ(report.jobsCancelled, 2u);
    EXPECT_TRUE(inFlight.isDone());
    EXPECT_TRUE(queued.isDone());
    EXPECT_EQ(inFlight.waitDone().status.code(), ErrorCode::kUnavailable);
    EXPECT_EQ(queued.waitDone().status.code(), ErrorCode::kUnavailable);
    EXPECT_EQ(scheduler->metrics().jobsCompleted[1][size_t(JobOutcome::kUnavailable)], 1u);
    EXPECT_EQ(scheduler->metrics().liveJobs, 0u);
}

TEST_F(SchedulerTest, DrainGraceRunsOutThenCancels) {
    auto scheduler = makeScheduler(1);
    JobWatcher stuck;
    accept(*scheduler, sizedParams(64, 16, 16), stuck);
    ASSERT_TRUE(mGate->waitForCalls(1));
    const auto before = Clock::now();
    const DrainReport report = scheduler->drain(milliseconds(30));
    EXPECT_GE(Clock::now() - before, milliseconds(30));
    EXPECT_EQ(report.jobsCancelled, 1u);
    EXPECT_EQ(stuck.waitDone().status.code(), ErrorCode::kUnavailable);
}

TEST_F(SchedulerTest, DestructionWithoutDrainCompletesEveryJobUnavailable) {
    JobWatcher inFlight, queued;
    {
        auto scheduler = makeScheduler(1);
        accept(*scheduler, sizedParams(64, 16, 16), inFlight);
        ASSERT_TRUE(mGate->waitForCalls(1));
        accept(*scheduler, sizedParams(64, 16, 16), queued);
    }
    EXPECT_EQ(inFlight.completions(), 1u);
    EXPECT_EQ(queued.completions(), 1u);
    EXPECT_EQ(inFlight.waitDone().status.code(), ErrorCode::kUnavailable);
    EXPECT_EQ(queued.waitDone().status.code(), ErrorCode::kUnavailable);
}

TEST_F(SchedulerTest, CallbacksMaySubmitAndCancel) {
    mGate->open();
    auto scheduler = makeScheduler(2);
    JobWatcher second;
    JobWatcher firstDone;
    JobCallbacks first = firstDone.callbacks();
    std::atomic<bool> submitted = false;
    first.onTile = [&](TileResult&& tile) {
        if (tile.tile == 0 && !submitted.exchange(true)) {
            SubmitOutcome o =
                scheduler->submit(1, sizedParams(32, 16, 16), mList, second.callbacks());
            EXPECT_TRUE(o.status.isOk());
        }
    };
    ASSERT_TRUE(scheduler->submit(1, sizedParams(64, 16, 16), mList, first).status.isOk());
    EXPECT_TRUE(firstDone.waitDone().status.isOk());
    EXPECT_TRUE(second.waitDone().status.isOk());
}

/// The tiles of a job, by index (as many as `plan` has).
std::vector<TileResult> tilesByIndex(const JobWatcher& watcher, const JobPlan& plan) {
    std::vector<TileResult> tiles = watcher.tiles();
    std::sort(tiles.begin(), tiles.end(),
              [](const TileResult& a, const TileResult& b) { return a.tile < b.tile; });
    EXPECT_EQ(tiles.size(), plan.tileCount());
    return tiles;
}

/// The pixels of `tile` at output pixel (x, y) (inside the tile), as one RGBA word.
uint32_t pixelAt(const TileResult& tile, uint32_t x, uint32_t y) {
    uint32_t v;
    std::memcpy(&v,
                tile.pixels.data() + (y - uint32_t(tile.rect.y)) * tile.strideBytes +
                    (x - uint32_t(tile.rect.x)) * 4u,
                4);
    return v;
}

/// Workers with the real CPU renderer, one thread each.
std::shared_ptr<LambdaRendererFactory> cpuFactory() {
    return std::make_shared<LambdaRendererFactory>([](uint32_t) -> Result<WorkerRenderers> {
        WorkerRenderers r;
        r.cpu = cpu::createCpuRenderer(1);
        return r;
    });
}

TEST(SchedulerPreparedCache, AListForOneJobOnlyIsPreparedButNotKept) {
    Scheduler scheduler(SchedulerConfig{}, cpuFactory());
    ASSERT_TRUE(scheduler.start().isOk());
    const dl::DisplayList list = sampleList();
    for (int run = 0; run < 2; ++run) {
        JobWatcher watcher;
        SubmitOutcome outcome =
            scheduler.submit(1, sizedParams(64, 64, 32), list, watcher.callbacks(), Clock::now(),
                             ListReuse::kThisJobOnly);
        ASSERT_TRUE(outcome.status.isOk()) << outcome.status.toString();
        EXPECT_TRUE(watcher.waitDone().status.isOk());
        EXPECT_EQ(watcher.tiles().size(), 4u);
    }
    const PreparedCache::Stats s = scheduler.metrics().preparedCache;
    EXPECT_EQ(s.hits, 0u);
    EXPECT_EQ(s.misses, 0u); // never looked up
    EXPECT_EQ(s.entries, 0u);
    EXPECT_EQ(s.bytes, 0u);
}

TEST(SchedulerPreparedCache, JobsOfOneListAndTransformShareOnePreparation) {
    auto factory = cpuFactory();
    SchedulerConfig config;
    config.workers = 2;
    Scheduler scheduler(config, factory);
    ASSERT_TRUE(scheduler.start().isOk());
    const dl::DisplayList list = sampleList();

    const auto run = [&](const wire::JobParams& params, JobPlan& plan) {
        JobWatcher watcher;
        SubmitOutcome outcome = scheduler.submit(1, params, list, watcher.callbacks());
        EXPECT_TRUE(outcome.status.isOk()) << outcome.status.toString();
        const JobCompletion done = watcher.waitDone();
        EXPECT_TRUE(done.status.isOk()) << done.status.toString();
        plan = outcome.plan;
        return tilesByIndex(watcher, plan);
    };
    JobPlan plan1, plan2, plan3, plan4;
    const std::vector<TileResult> first = run(sizedParams(96, 80, 32), plan1);
    ASSERT_EQ(first.size(), 9u);
    PreparedCache::Stats s = scheduler.metrics().preparedCache;
    EXPECT_EQ(s.hits, 0u);
    EXPECT_EQ(s.misses, 1u);
    EXPECT_EQ(s.entries, 1u);
    EXPECT_GT(s.bytes, list.memoryBytes()); // the CPU backend's geometry and the list

    const std::vector<TileResult> second = run(sizedParams(96, 80, 32), plan2);
    ASSERT_EQ(second.size(), first.size());
    for (size_t i = 0; i < first.size(); ++i) {
        EXPECT_EQ(second[i].rect.x, first[i].rect.x);
        EXPECT_EQ(second[i].rect.y, first[i].rect.y);
        ASSERT_EQ(second[i].pixels.size(), first[i].pixels.size()) << "tile " << i;
        EXPECT_EQ(
            std::memcmp(second[i].pixels.data(), first[i].pixels.data(), first[i].pixels.size()), 0)
            << "tile " << i;
    }
    // Not blank: the shapes were drawn.
    EXPECT_NE(pixelAt(first[0], 10, 10), 0u);
    s = scheduler.metrics().preparedCache;
    EXPECT_GE(s.hits, 1u);
    EXPECT_EQ(s.misses, 1u);
    EXPECT_EQ(s.entries, 1u);

    // Another output size is another transform.
    const std::vector<TileResult> third = run(sizedParams(48, 40, 32), plan3);
    ASSERT_EQ(third.size(), 4u);
    s = scheduler.metrics().preparedCache;
    EXPECT_EQ(s.misses, 2u);
    EXPECT_EQ(s.entries, 2u);
    const uint64_t hitsBefore = s.hits;

    // A region of the first output: the same transform, so the same preparation, and the
    // same pixels where they overlap.
    wire::JobParams region = sizedParams(96, 80, 32);
    region.region = {20, 10, 50, 40};
    const std::vector<TileResult> fourth = run(region, plan4);
    ASSERT_FALSE(fourth.empty());
    s = scheduler.metrics().preparedCache;
    EXPECT_EQ(s.hits, hitsBefore + 1);
    EXPECT_EQ(s.misses, 2u);
    uint32_t compared = 0;
    for (const TileResult& t : fourth)
        for (uint32_t y = uint32_t(t.rect.y); y < uint32_t(t.rect.y) + t.rect.height; ++y)
            for (uint32_t x = uint32_t(t.rect.x); x < uint32_t(t.rect.x) + t.rect.width; ++x) {
                const TileResult& whole = first[(y / 32) * 3 + x / 32];
                ASSERT_EQ(pixelAt(t, x, y), pixelAt(whole, x, y)) << x << ", " << y;
                ++compared;
            }
    EXPECT_EQ(compared, 50u * 40u);
}

/// The nice value of this process's thread named `name`, or nullopt when there is none.
std::optional<int> niceOfThread(const std::string& name) {
    for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
        std::ifstream comm(task.path() / "comm");
        std::string threadName;
        std::getline(comm, threadName);
        if (threadName != name) continue;
        // /proc/…/stat: "pid (comm) state …", nice is field 19; comm holds no ')' here.
        std::ifstream statFile(task.path() / "stat");
        std::string stat((std::istreambuf_iterator<char>(statFile)), {});
        std::istringstream fields(stat.substr(stat.rfind(')') + 2));
        std::string field;
        for (int i = 3; i <= 19 && fields >> field; ++i) {
        }
        return std::stoi(field);
    }
    return std::nullopt;
}

TEST(SchedulerThreads, WorkersRunNamedAtTheirNiceValue) {
    auto factory = cpuFactory();
    SchedulerConfig config;
    config.workers = 2;
    config.workerNice = 7;
    Scheduler scheduler(config, factory);
    ASSERT_TRUE(scheduler.start().isOk());
    EXPECT_EQ(niceOfThread("render-0"), std::optional<int>(7));
    EXPECT_EQ(niceOfThread("render-1"), std::optional<int>(7));
    EXPECT_TRUE(niceOfThread("sched-timer").has_value());
    EXPECT_EQ(niceOfThread("no-such-thread"), std::nullopt);
    scheduler.stop();
}

TEST(SchedulerThreads, ANiceValueOutOfRangeIsRefused) {
    auto factory = cpuFactory();
    for (int nice : {-1, 20}) {
        SchedulerConfig config;
        config.workerNice = nice;
        Scheduler scheduler(config, factory);
        const Status started = scheduler.start();
        EXPECT_EQ(started.code(), ErrorCode::kInvalidArgument) << nice;
        EXPECT_NE(started.message().find("workerNice must be in 0..19"), std::string::npos);
    }
}

} // namespace
} // namespace tessera::server
