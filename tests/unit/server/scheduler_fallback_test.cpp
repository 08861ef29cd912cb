// Backend selection and GPU → CPU fallback, with a GPU stand-in that fails on purpose.

#include "tessera/gpu/gpu_renderer.h"
#include "test_renderers.h"

#include <algorithm>
#include <gtest/gtest.h>

namespace tessera::server {
namespace {

using namespace testing;

/// The whole output rendered directly on the CPU backend, as the reference.
render::RgbaImage directRender(const dl::DisplayList& list, const JobPlan& plan) {
    auto renderer = cpu::createCpuRenderer(1);
    render::RgbaImage image(plan.width, plan.height);
    render::RenderOptions options;
    options.width = plan.width;
    options.height = plan.height;
    options.pageToDevice = plan.pageToDevice;
    const Status status = renderer->render(list, image.target(), options);
    EXPECT_TRUE(status.isOk()) << status.toString();
    return image;
}

/// Counts tiles whose pixels differ from the reference at their place in the output.
uint32_t mismatchedTiles(const std::vector<TileResult>& tiles, const render::RgbaImage& reference) {
    uint32_t bad = 0;
    for (const TileResult& t : tiles) {
        bool same = true;
        for (uint32_t y = 0; y < t.rect.height && same; ++y)
            same = std::memcmp(t.pixels.data() + y * t.strideBytes,
                               reference.pixel(uint32_t(t.rect.x), uint32_t(t.rect.y) + y),
                               t.rect.width * 4u) == 0;
        bad += same ? 0 : 1;
    }
    return bad;
}

/// One worker: a FlakyGpuRenderer preferred, the real CPU renderer as fallback.
std::unique_ptr<Scheduler> flakyGpuScheduler(uint32_t goodCalls, ErrorCode failCode) {
    auto factory =
        std::make_shared<LambdaRendererFactory>([=](uint32_t) -> Result<WorkerRenderers> {
            WorkerRenderers r;
            r.preferred = std::make_unique<FlakyGpuRenderer>(goodCalls, failCode);
            r.cpu = cpu::createCpuRenderer(1);
            return r;
        });
    auto scheduler = std::make_unique<Scheduler>(SchedulerConfig{}, factory);
    EXPECT_TRUE(scheduler->start().isOk());
    return scheduler;
}

std::vector<TileResult> byIndex(std::vector<TileResult> tiles) {
    std::sort(tiles.begin(), tiles.end(),
              [](const TileResult& a, const TileResult& b) { return a.tile < b.tile; });
    return tiles;
}

TEST(SchedulerFallback, LostGpuContextMovesTheRestOfTheJobToTheCpu) {
    auto scheduler = flakyGpuScheduler(/*goodCalls=*/2, ErrorCode::kInternal);
    const dl::DisplayList list = sampleList();
    JobWatcher watcher;
    SubmitOutcome outcome =
        scheduler->submit(1, sizedParams(96, 80, 32), list, watcher.callbacks());
    ASSERT_TRUE(outcome.status.isOk()) << outcome.status.toString();
    const JobCompletion done = watcher.waitDone();
    ASSERT_TRUE(done.status.isOk()) << done.status.toString();
    const std::vector<TileResult> tiles = byIndex(watcher.tiles());
    ASSERT_EQ(tiles.size(), 9u);
    for (uint32_t i = 0; i < 9; ++i) {
        const bool onGpu = i < 2;
        EXPECT_EQ(tiles[i].backendName, onGpu ? "gpu" : "cpu") << "tile " << i;
        EXPECT_EQ(tiles[i].backend, onGpu ? render::BackendKind::kGpu : render::BackendKind::kCpu);
        EXPECT_EQ(tiles[i].fellBack, !onGpu);
    }
    EXPECT_EQ(mismatchedTiles(tiles, directRender(list, outcome.plan)), 0u);
    const SchedulerMetricsSnapshot m = scheduler->metrics();
    EXPECT_EQ(m.fallbackJobs, 1u);
    EXPECT_EQ(m.fallbackTiles, 1u); // tile 2 failed on the GPU; later ones went straight to the CPU
    EXPECT_EQ(m.tilesRendered[size_t(render::BackendKind::kGpu)], 2u);
    EXPECT_EQ(m.tilesRendered[size_t(render::BackendKind::kCpu)], 7u);
}

TEST(SchedulerFallback, UnsupportedOnTheGpuRendersOnTheCpu) {
    auto scheduler = flakyGpuScheduler(0, ErrorCode::kUnsupported);
    JobWatcher watcher;
    ASSERT_TRUE(scheduler->submit(1, sizedParams(64, 64, 32), sampleList(), watcher.callbacks())
                    .status.isOk());
    EXPECT_TRUE(watcher.waitDone().status.isOk());
    for (const TileResult& t : watcher.tiles()) {
        EXPECT_EQ(t.backendName, "cpu");
        EXPECT_TRUE(t.fellBack);
    }
    EXPECT_EQ(scheduler->metrics().fallbackJobs, 1u);
}

TEST(SchedulerFallback, HealthyGpuRendersEveryTile) {
    auto scheduler = flakyGpuScheduler(1000, ErrorCode::kInternal);
    const dl::DisplayList list = sampleList();
    JobWatcher watcher;
    SubmitOutcome outcome =
        scheduler->submit(1, sizedParams(64, 64, 32), list, watcher.callbacks());
    ASSERT_TRUE(outcome.status.isOk());
    EXPECT_TRUE(watcher.waitDone().status.isOk());
    const std::vector<TileResult> tiles = watcher.tiles();
    ASSERT_EQ(tiles.size(), 4u);
    for (const TileResult& t : tiles) {
        EXPECT_EQ(t.backendName, "gpu");
        EXPECT_FALSE(t.fellBack);
    }
    EXPECT_EQ(mismatchedTiles(tiles, directRender(list, outcome.plan)), 0u);
    EXPECT_EQ(scheduler->metrics().fallbackJobs, 0u);
}

TEST(SchedulerFallback, CpuJobsNeverTouchThePreferredRenderer) {
    auto scheduler = flakyGpuScheduler(0, ErrorCode::kInternal);
    JobWatcher watcher;
    wire::JobParams params = sizedParams(64, 64, 32);
    params.backend = render::BackendKind::kCpu;
    ASSERT_TRUE(scheduler->submit(1, params, sampleList(), watcher.callbacks()).status.isOk());
    EXPECT_TRUE(watcher.waitDone().status.isOk());
    for (const TileResult& t : watcher.tiles()) {
        EXPECT_EQ(t.backendName, "cpu");
        EXPECT_FALSE(t.fellBack);
    }
    EXPECT_EQ(scheduler->metrics().fallbackJobs, 0u);
}

TEST(SchedulerFallback, CancelOnTheGpuDoesNotFallBack) {
    auto gpuGate = std::make_shared<RenderGate>(/*open=*/false);
    auto cpuGate = std::make_shared<RenderGate>(/*open=*/true);
    auto factory =
        std::make_shared<LambdaRendererFactory>([=](uint32_t) -> Result<WorkerRenderers> {
            WorkerRenderers r;
            r.preferred =
                std::make_unique<GatedRenderer>(gpuGate, render::BackendKind::kGpu, "gpu");
            r.cpu = std::make_unique<GatedRenderer>(cpuGate, render::BackendKind::kCpu, "cpu");
            return r;
        });
    Scheduler scheduler({}, factory);
    ASSERT_TRUE(scheduler.start().isOk());
    EXPECT_EQ(scheduler.workers()[0].preferred, "gpu");
    JobWatcher watcher;
    SubmitOutcome outcome =
        scheduler.submit(3, sizedParams(64, 64, 32), sampleList(), watcher.callbacks());
    ASSERT_TRUE(outcome.status.isOk());
    ASSERT_TRUE(gpuGate->waitForCalls(1));
    ASSERT_TRUE(scheduler.cancel(3, outcome.job).isOk());
    EXPECT_EQ(watcher.waitDone().status.code(), ErrorCode::kCancelled);
    EXPECT_TRUE(cpuGate->calls().empty());
    EXPECT_EQ(scheduler.metrics().fallbackJobs, 0u);
}

TEST(SchedulerFallback, CpuFailureAfterFallbackEndsTheJobWithItsError) {
    auto cpuGate = std::make_shared<RenderGate>(/*open=*/true);
    auto factory =
        std::make_shared<LambdaRendererFactory>([=](uint32_t) -> Result<WorkerRenderers> {
            WorkerRenderers r;
            r.preferred = std::make_unique<FlakyGpuRenderer>(0, ErrorCode::kInternal);
            auto cpu = std::make_unique<GatedRenderer>(cpuGate, render::BackendKind::kCpu, "cpu");
            cpu->failFrom = 1;
            cpu->failCode = ErrorCode::kOutOfMemory;
            r.cpu = std::move(cpu);
            return r;
        });
    Scheduler scheduler({}, factory);
    ASSERT_TRUE(scheduler.start().isOk());
    JobWatcher watcher;
    ASSERT_TRUE(scheduler.submit(1, sizedParams(64, 64, 32), sampleList(), watcher.callbacks())
                    .status.isOk());
    const JobCompletion done = watcher.waitDone();
    EXPECT_EQ(done.status.code(), ErrorCode::kOutOfMemory);
    EXPECT_EQ(done.tilesDone, 1u);
    EXPECT_EQ(scheduler.metrics().jobsCompleted[0][size_t(JobOutcome::kError)], 1u);
}

TEST(SchedulerFallback, BackendFactoryPicksWhatThisMachineHas) {
    const auto workersOf = [](render::BackendKind preferred) {
        SchedulerConfig config;
        config.workers = 2;
        Scheduler scheduler(config, createBackendRendererFactory(preferred, {1}));
        EXPECT_TRUE(scheduler.start().isOk());
        return scheduler.workers();
    };
    // No hardware GL device here: auto keeps CPU-only workers (llvmpipe is slower than the
    // CPU backend); gpu asks for the GPU backend whatever the device, so it gets llvmpipe.
    for (render::BackendKind kind : {render::BackendKind::kAuto, render::BackendKind::kCpu}) {
        const std::vector<WorkerInfo> workers = workersOf(kind);
        ASSERT_EQ(workers.size(), 2u);
        EXPECT_EQ(workers[0].preferred, "") << render::backendKindName(kind);
        EXPECT_EQ(workers[1].cpu, "cpu");
    }
    const std::vector<WorkerInfo> gpu = workersOf(render::BackendKind::kGpu);
    ASSERT_EQ(gpu.size(), 2u);
    EXPECT_EQ(gpu[0].preferred, "gpu");
    EXPECT_EQ(gpu[1].preferred, "gpu");
    // render.gpu_on_software_gl: auto takes the GPU backend on llvmpipe too.
    SchedulerConfig config;
    config.workers = 1;
    Scheduler onSoftware(config,
                         createBackendRendererFactory(render::BackendKind::kAuto, {1}, true));
    ASSERT_TRUE(onSoftware.start().isOk());
    EXPECT_EQ(onSoftware.workers()[0].preferred, "gpu");
    EXPECT_EQ(workersOf(render::BackendKind::kNull)[0].preferred, "null");
}

TEST(SchedulerFallback, RealGpuBackendLosesItsContextAndComesBack) {
    // The GPU backend on llvmpipe: a job on it, then a (simulated) GPU reset — the next job
    // falls back to the CPU with the CPU's pixels — then the context is back for the third.
    gpu::GpuRenderer* gpuRenderer = nullptr;
    auto factory =
        std::make_shared<LambdaRendererFactory>([&](uint32_t) -> Result<WorkerRenderers> {
            gpu::GpuConfig config;
            config.device = gpu::DevicePreference::kSoftware;
            auto made = gpu::createGpuRenderer(config);
            if (!made) return made.status();
            WorkerRenderers r;
            gpuRenderer = made->get();
            r.preferred = std::move(made).value();
            r.cpu = cpu::createCpuRenderer(1);
            return r;
        });
    SchedulerConfig config;
    config.workers = 1;
    Scheduler scheduler(config, factory);
    ASSERT_TRUE(scheduler.start().isOk());
    ASSERT_NE(gpuRenderer, nullptr);
    const dl::DisplayList list = sampleList();
    auto runJob = [&](JobWatcher& watcher) {
        SubmitOutcome outcome =
            scheduler.submit(1, sizedParams(64, 64, 32), list, watcher.callbacks());
        EXPECT_TRUE(outcome.status.isOk()) << outcome.status.toString();
        EXPECT_TRUE(watcher.waitDone().status.isOk());
        return outcome.plan;
    };
    JobWatcher first, lost, after;
    runJob(first);
    for (const TileResult& t : first.tiles())
        EXPECT_EQ(t.backendName, "gpu");
    gpuRenderer->simulateContextLoss();
    const JobPlan plan = runJob(lost);
    for (const TileResult& t : lost.tiles()) {
        EXPECT_EQ(t.backendName, "cpu");
        EXPECT_TRUE(t.fellBack);
    }
    EXPECT_EQ(mismatchedTiles(lost.tiles(), directRender(list, plan)), 0u);
    runJob(after);
    for (const TileResult& t : after.tiles()) {
        EXPECT_EQ(t.backendName, "gpu");
        EXPECT_FALSE(t.fellBack);
    }
    EXPECT_EQ(scheduler.metrics().fallbackJobs, 1u);
}

TEST(SchedulerFallback, JobAskingForAKindTheWorkerLacksGetsTheCpu) {
    SchedulerConfig config;
    Scheduler scheduler(config, createBackendRendererFactory(render::BackendKind::kNull, {1}));
    ASSERT_TRUE(scheduler.start().isOk());
    JobWatcher gpuJob, autoJob;
    wire::JobParams params = sizedParams(32, 32, 32);
    params.backend = render::BackendKind::kGpu;
    ASSERT_TRUE(scheduler.submit(1, params, sampleList(), gpuJob.callbacks()).status.isOk());
    params.backend = render::BackendKind::kAuto;
    ASSERT_TRUE(scheduler.submit(1, params, sampleList(), autoJob.callbacks()).status.isOk());
    EXPECT_TRUE(gpuJob.waitDone().status.isOk());
    EXPECT_TRUE(autoJob.waitDone().status.isOk());
    EXPECT_EQ(gpuJob.tiles().at(0).backendName, "cpu");
    EXPECT_FALSE(gpuJob.tiles().at(0).fellBack);
    EXPECT_EQ(autoJob.tiles().at(0).backendName, "null");
}

} // namespace
} // namespace tessera::server
