// Many submitters at once: pixels equal to a direct render, and exactly one completion per
// accepted job while jobs are cancelled, time out, collide on keys, hit BUSY and the scheduler
// stops under them.

#include "test_renderers.h"

#include <gtest/gtest.h>
#include <iostream>
#include <latch>
#include <map>
#include <random>
#include <thread>

namespace tessera::server {
namespace {

using namespace testing;

/// Assembles a job's tiles into its region.
class TileAssembly {
  public:
    explicit TileAssembly(const JobPlan& plan)
        : mPlan(plan), mImage(plan.region.width, plan.region.height) {}
    void add(const TileResult& t) {
        for (uint32_t y = 0; y < t.rect.height; ++y)
            std::memcpy(mImage.data() +
                            (size_t(t.rect.y - mPlan.region.y + int32_t(y)) * mImage.width() +
                             uint32_t(t.rect.x - mPlan.region.x)) *
                                4,
                        t.pixels.data() + y * t.strideBytes, t.rect.width * 4u);
    }
    const render::RgbaImage& image() const { return mImage; }

  private:
    JobPlan mPlan;
    render::RgbaImage mImage;
};

/// The plan's region rendered directly by one CPU render call of the whole output, cropped.
render::RgbaImage directRegion(const dl::DisplayList& list, const JobPlan& plan) {
    auto renderer = cpu::createCpuRenderer(1);
    render::RgbaImage whole(plan.width, plan.height);
    render::RenderOptions options;
    options.width = plan.width;
    options.height = plan.height;
    options.pageToDevice = plan.pageToDevice;
    EXPECT_TRUE(renderer->render(list, whole.target(), options).isOk());
    render::RgbaImage region(plan.region.width, plan.region.height);
    for (uint32_t y = 0; y < region.height(); ++y)
        std::memcpy(region.data() + size_t(y) * region.width() * 4,
                    whole.pixel(uint32_t(plan.region.x), uint32_t(plan.region.y) + y),
                    region.width() * 4u);
    return region;
}

TEST(SchedulerStress, SixteenSubmittersGetPixelsEqualToADirectRender) {
    SchedulerConfig config;
    config.workers = 2;
    config.queue.classes[0].maxQueuedJobs = 1024;
    config.queue.classes[1].maxQueuedJobs = 1024;
    Scheduler scheduler(config, createBackendRendererFactory(render::BackendKind::kCpu, {1}));
    ASSERT_TRUE(scheduler.start().isOk());
    const dl::DisplayList list = sampleList(100, 80);

    wire::JobParams fit = sizedParams(96, 80, 32);
    wire::JobParams dpi = sizedParams(0, 0, 24, wire::PriorityClass::kBatch);
    dpi.dpi = 100;
    dpi.region = {10, 7, 70, 50};
    const wire::JobParams variants[2] = {fit, dpi};
    render::RgbaImage expected[2] = {directRegion(list, *planJob(fit, list)),
                                     directRegion(list, *planJob(dpi, list))};
    ASSERT_GT(planJob(dpi, list)->tileCount(), 4u);
    for (const render::RgbaImage& image : expected) {
        uint32_t covered = 0;
        for (size_t i = 3; i < image.sizeBytes(); i += 4)
            covered += image.data()[i] != 0;
        ASSERT_GT(covered, image.width() * image.height() / 2); // the shapes cover most of it
    }

    constexpr int kSubmitters = 16, kJobsEach = 3;
    std::atomic<int> mismatches = 0, failures = 0;
    std::vector<std::thread> submitters;
    for (int s = 0; s < kSubmitters; ++s) {
        submitters.emplace_back([&, s] {
            for (int j = 0; j < kJobsEach; ++j) {
                const int variant = (s + j) % 2;
                JobWatcher watcher;
                SubmitOutcome outcome =
                    scheduler.submit(SessionId(s), variants[variant], list, watcher.callbacks());
                if (!outcome.status.isOk()) {
                    ++failures;
                    continue;
                }
                const JobCompletion done = watcher.waitDone();
                if (!done.status.isOk() || watcher.tiles().size() != outcome.plan.tileCount()) {
                    ++failures;
                    continue;
                }
                TileAssembly assembly(outcome.plan);
                for (const TileResult& t : watcher.tiles())
                    assembly.add(t);
                if (std::memcmp(assembly.image().data(), expected[variant].data(),
                                expected[variant].sizeBytes()) != 0)
                    ++mismatches;
            }
        });
    }
    for (std::thread& t : submitters)
        t.join();
    EXPECT_EQ(failures.load(), 0);
    EXPECT_EQ(mismatches.load(), 0);
    const SchedulerMetricsSnapshot m = scheduler.metrics();
    EXPECT_EQ(m.jobsAccepted[0] + m.jobsAccepted[1], uint64_t(kSubmitters * kJobsEach));
}

/// Stands in for real rendering work: each tile takes about `work`, and stops early when its
/// cancel flag rises, as a backend does between its internal tiles.
class SlowRenderer final : public render::Renderer {
  public:
    explicit SlowRenderer(std::chrono::microseconds work) : mWork(work) {}
    const char* name() const override { return "slow"; }
    render::BackendKind kind() const override { return render::BackendKind::kNull; }
    render::Capabilities capabilities() const override { return {}; }
    Status supports(const dl::DisplayList&, const render::RenderOptions&) const override {
        return Status::ok();
    }
    Status render(const dl::DisplayList&, const render::RenderTarget&,
                  const render::RenderOptions& options) override {
        const auto end = Clock::now() + mWork;
        while (Clock::now() < end) {
            if (options.cancel != nullptr && options.cancel->load())
                return {ErrorCode::kCancelled, "cancelled"};
            std::this_thread::sleep_for(mWork / 4);
        }
        return Status::ok();
    }

  private:
    std::chrono::microseconds mWork;
};

/// Per accepted job: completions seen, and whether any tile came after the completion.
struct Ledger {
    std::mutex mutex;
    std::map<JobId, uint32_t> completions;
    std::map<JobId, uint32_t> tiles;
    uint32_t tilesAfterCompletion = 0;
    uint32_t okWithMissingTiles = 0;
};

JobCallbacks ledgerCallbacks(const std::shared_ptr<Ledger>& ledger) {
    JobCallbacks callbacks;
    callbacks.onTile = [ledger](TileResult&& t) {
        std::lock_guard lock(ledger->mutex);
        ++ledger->tiles[t.job];
        if (ledger->completions.count(t.job) != 0) ++ledger->tilesAfterCompletion;
    };
    callbacks.onComplete = [ledger](JobCompletion&& c) {
        std::lock_guard lock(ledger->mutex);
        ++ledger->completions[c.job];
        if (c.status.isOk() && ledger->tiles[c.job] != c.tilesTotal) ++ledger->okWithMissingTiles;
    };
    return callbacks;
}

/// One submitter's random mix of jobs, cancels and session closes. Returns the ids accepted.
std::vector<JobId> submitMix(Scheduler& scheduler, const dl::DisplayList& list,
                             const std::shared_ptr<Ledger>& ledger, uint32_t seed, int count,
                             std::latch& halfway) {
    std::mt19937 random(seed);
    std::vector<JobId> accepted;
    for (int i = 0; i < count; ++i) {
        const SessionId session = seed * 4 + random() % 4;
        wire::JobParams params = sizedParams(16 + random() % 32, 16 + random() % 32, 16,
                                             wire::PriorityClass(random() % 2));
        if (random() % 4 == 0) params.deadlineMs = 1 + random() % 2;
        if (random() % 3 == 0) params.idempotencyKey = "key-" + std::to_string(random() % 8);
        SubmitOutcome outcome = scheduler.submit(session, params, list, ledgerCallbacks(ledger));
        if (outcome.status.isOk()) {
            accepted.push_back(outcome.job);
        } else {
            EXPECT_TRUE(outcome.status.code() == ErrorCode::kBusy ||
                        outcome.status.code() == ErrorCode::kAlreadyExists ||
                        outcome.status.code() == ErrorCode::kUnavailable) // drained
                << outcome.status.toString();
        }
        if (i == count * 3 / 4) halfway.count_down();
        if (!accepted.empty() && random() % 8 == 0)
            (void)scheduler.cancel(session, accepted[random() % accepted.size()]);
        if (random() % 29 == 0) (void)scheduler.cancelSession(session);
    }
    return accepted;
}

TEST(SchedulerStress, ExactlyOneCompletionPerAcceptedJob) {
    auto ledger = std::make_shared<Ledger>();
    std::vector<JobId> accepted;
    {
        SchedulerConfig config;
        config.workers = 4;
        config.queue.classes[0].maxQueuedJobs = 48;
        config.queue.classes[1].maxQueuedJobs = 16;
        auto factory =
            std::make_shared<LambdaRendererFactory>([](uint32_t) -> Result<WorkerRenderers> {
                WorkerRenderers r;
                r.cpu = std::make_unique<SlowRenderer>(std::chrono::microseconds(20));
                return r;
            });
        Scheduler scheduler(config, factory);
        ASSERT_TRUE(scheduler.start().isOk());
        const dl::DisplayList list = sampleList();
        constexpr uint32_t kSubmitters = 16;
        std::latch halfway(kSubmitters);
        std::mutex mutex;
        std::vector<std::thread> submitters;
        for (uint32_t s = 0; s < kSubmitters; ++s) {
            submitters.emplace_back([&, s] {
                std::vector<JobId> mine = submitMix(scheduler, list, ledger, s + 1, 150, halfway);
                std::lock_guard lock(mutex);
                accepted.insert(accepted.end(), mine.begin(), mine.end());
            });
        }
        // Drain under the submitters' feet: what is left after the grace ends kUnavailable, and
        // later submissions are refused.
        halfway.wait();
        (void)scheduler.drain(std::chrono::milliseconds(2));
        for (std::thread& t : submitters)
            t.join();
        scheduler.stop();
        const SchedulerMetricsSnapshot m = scheduler.metrics();
        uint64_t acceptedCount = 0, completed = 0, rejected = 0;
        for (uint32_t c = 0; c < wire::kPriorityClassCount; ++c) {
            acceptedCount += m.jobsAccepted[c];
            for (uint64_t n : m.jobsCompleted[c])
                completed += n;
            for (uint64_t n : m.jobsRejected[c])
                rejected += n;
        }
        EXPECT_EQ(acceptedCount, accepted.size());
        EXPECT_EQ(completed, accepted.size());
        EXPECT_EQ(m.liveJobs, 0u);
        EXPECT_EQ(m.queuedJobs[0] + m.queuedJobs[1], 0u);
        const auto outcomes = [&](JobOutcome o) {
            return std::to_string(m.jobsCompleted[0][size_t(o)] + m.jobsCompleted[1][size_t(o)]);
        };
        std::cout << "accepted " << acceptedCount << ", rejected " << rejected << "; ok "
                  << outcomes(JobOutcome::kOk) << ", cancelled " << outcomes(JobOutcome::kCancelled)
                  << ", deadline " << outcomes(JobOutcome::kDeadlineExceeded) << ", unavailable "
                  << outcomes(JobOutcome::kUnavailable) << "\n";
    }
    std::lock_guard lock(ledger->mutex);
    EXPECT_GT(accepted.size(), 0u);
    EXPECT_EQ(ledger->completions.size(), accepted.size());
    for (JobId id : accepted)
        EXPECT_EQ(ledger->completions[id], 1u) << "job " << id;
    EXPECT_EQ(ledger->tilesAfterCompletion, 0u);
    EXPECT_EQ(ledger->okWithMissingTiles, 0u);
}

} // namespace
} // namespace tessera::server
