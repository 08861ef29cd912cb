// Jobs through a real daemon (PROTOCOL.md §2–4, 6, 7): tiles equal a direct CPU render, cancel,
// disconnect, BUSY, limits, uploads and drain.

#include "daemon_test_client.h"
#include "tessera/render/backends.h"
#include "tessera/render/render_target.h"
#include "tessera/server/job_plan.h"
#include "tessera/wire/sha256.h"
#include "tessera/wire/tile.h"

#include <cstring>
#include <future>
#include <thread>

namespace tessera::server::test {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;
using wire::MessageType;

/// What a client saw of one job.
struct JobReplies {
    std::vector<wire::Frame> tiles;
    std::optional<wire::Progress> firstProgress;
    std::optional<wire::JobDone> done;
    std::optional<wire::Error> error;
    bool busy = false;
};

/// Reads the replies to job `r` until its JobDone, Error or Busy (other frames are skipped).
JobReplies collect(TestClient& client, uint64_t r, milliseconds timeout = seconds(60)) {
    JobReplies replies;
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < until) {
        std::optional<wire::Frame> frame = client.receive(timeout);
        if (!frame) break;
        if (frame->header.requestId != r) continue;
        switch (frame->header.messageType()) {
        case MessageType::kTile: replies.tiles.push_back(std::move(*frame)); break;
        case MessageType::kProgress:
            if (!replies.firstProgress)
                replies.firstProgress = *wire::decodeProgress(frame->payload);
            break;
        case MessageType::kJobDone:
            replies.done = *wire::decodeJobDone(frame->payload);
            return replies;
        case MessageType::kError:
            replies.error = *wire::decodeError(frame->payload);
            return replies;
        case MessageType::kBusy: replies.busy = true; return replies;
        default: break;
        }
    }
    return replies;
}

/// Waits for the first Tile of job `r`.
bool waitFirstTile(TestClient& client, uint64_t r) {
    for (;;) {
        std::optional<wire::Frame> frame = client.receive(seconds(20));
        if (!frame) return false;
        if (frame->header.requestId == r && frame->header.messageType() == MessageType::kTile) {
            return true;
        }
    }
}

bool waitUntil(const std::function<bool()>& condition, milliseconds timeout = seconds(10)) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (!condition()) {
        if (std::chrono::steady_clock::now() > until) return false;
        std::this_thread::sleep_for(milliseconds(5));
    }
    return true;
}

/// A job with many small tiles, long enough to be interrupted.
/// With slowCpuFactory(2 ms) and 2 workers, about 2 s.
wire::JobParams longParams() { return sizedParams(1024, 1024, 16); } // 4096 tiles

TEST_F(DaemonTest, TilesAssembleToTheDirectCpuRender) {
    startDaemon();
    auto client = welcomed();
    const wire::SubmitJob job = sampleJob(sizedParams(100, 80, 32));
    ASSERT_TRUE(client->send(job, 100));
    JobReplies replies = collect(*client, 100);
    ASSERT_TRUE(replies.done.has_value());
    EXPECT_EQ(replies.done->code, ErrorCode::kOk) << replies.done->message;
    ASSERT_TRUE(replies.firstProgress.has_value());
    EXPECT_EQ(replies.firstProgress->done, 0u);
    EXPECT_EQ(replies.firstProgress->total, 12u); // 4 × 3 tiles of 32
    EXPECT_EQ(replies.done->tiles, 12u);
    ASSERT_EQ(replies.tiles.size(), 12u);

    render::RgbaImage assembled(100, 80);
    for (const wire::Frame& frame : replies.tiles) {
        Result<wire::TileView> tile = wire::decodeTile(frame.payload);
        ASSERT_TRUE(tile.isOk()) << tile.status().toString();
        EXPECT_EQ(tile->header.backend, "cpu");
        const render::PixelRect& rect = tile->header.rect;
        for (uint32_t y = 0; y < rect.height; ++y) {
            std::memcpy(assembled.data() + (size_t(rect.y + y) * 100 + rect.x) * 4,
                        tile->pixels.data() + y * tile->header.strideBytes, rect.width * 4);
        }
    }
    Result<JobPlan> plan = planJob(job.params, job.displayList);
    ASSERT_TRUE(plan.isOk());
    auto cpu = render::createRenderer(render::BackendKind::kCpu, {1});
    ASSERT_TRUE(cpu.isOk());
    render::RgbaImage expected(100, 80);
    render::RenderOptions options;
    options.width = 100, options.height = 80, options.pageToDevice = plan->pageToDevice;
    options.tileSize = 32, options.threads = 1;
    ASSERT_TRUE((*cpu)->render(job.displayList, expected.target(), options).isOk());
    EXPECT_EQ(0, std::memcmp(assembled.data(), expected.data(), expected.sizeBytes()));
}

TEST_F(DaemonTest, NChannelTilesAssembleToTheDirectCpuRender) {
    // CMYK + one spot at 16 bits: the tiles carry the NChannel layout (channels, 2-byte samples)
    // and assemble to the bytes of a direct render.
    startDaemon();
    auto client = welcomed();
    wire::JobParams params = sizedParams(70, 50, 32);
    params.colorMode = wire::ColorMode::kNChannel16;
    params.spots = {"Gold"};
    const wire::SubmitJob job = sampleJob(params);
    ASSERT_TRUE(client->send(job, 101));
    JobReplies replies = collect(*client, 101);
    ASSERT_TRUE(replies.done.has_value());
    ASSERT_EQ(replies.done->code, ErrorCode::kOk) << replies.done->message;
    render::NChannelImage assembled(70, 50, {"Gold"}, 16);
    for (const wire::Frame& frame : replies.tiles) {
        Result<wire::TileView> tile = wire::decodeTile(frame.payload);
        ASSERT_TRUE(tile.isOk()) << tile.status().toString();
        EXPECT_EQ(tile->header.format, render::PixelFormat::kNChannel16);
        EXPECT_EQ(tile->header.channels, 6u);
        const render::PixelRect& rect = tile->header.rect;
        for (uint32_t y = 0; y < rect.height; ++y)
            std::memcpy(assembled.data() + (size_t(rect.y + y) * 70 + rect.x) * 12,
                        tile->pixels.data() + y * tile->header.strideBytes, rect.width * 12);
    }
    Result<JobPlan> plan = planJob(job.params, job.displayList);
    ASSERT_TRUE(plan.isOk());
    auto cpu = render::createRenderer(render::BackendKind::kCpu, {1});
    ASSERT_TRUE(cpu.isOk());
    render::NChannelImage expected(70, 50, {"Gold"}, 16);
    render::RenderOptions options;
    options.width = 70, options.height = 50, options.pageToDevice = plan->pageToDevice;
    options.tileSize = 32, options.threads = 1;
    ASSERT_TRUE((*cpu)->render(job.displayList, expected.target(), options).isOk());
    EXPECT_EQ(0, std::memcmp(assembled.data(), expected.data(), expected.sizeBytes()));
    uint32_t inked = 0;
    for (uint32_t y = 0; y < 50; ++y)
        for (uint32_t x = 0; x < 70; ++x)
            inked += expected.sample(x, y, 5) > 0;
    EXPECT_GT(inked, 0u); // the sample job paints something
}

TEST_F(DaemonTest, CancelStopsAJobMidway) {
    mTuning.rendererFactory = slowCpuFactory(std::chrono::milliseconds(2));
    startDaemon();
    auto client = welcomed();
    ASSERT_TRUE(client->send(sampleJob(longParams()), 5));
    ASSERT_TRUE(waitFirstTile(*client, 5));
    ASSERT_TRUE(client->send(wire::Cancel{5}, 6));
    ASSERT_TRUE(client->send(wire::Cancel{12345}, 7)); // unknown: ignored
    JobReplies replies = collect(*client, 5);
    ASSERT_TRUE(replies.done.has_value());
    EXPECT_EQ(replies.done->code, ErrorCode::kCancelled);
    EXPECT_LT(replies.done->tiles, 64u * 64u);
    expectStillServing();
}

TEST_F(DaemonTest, DisconnectMidJobFreesTheWorkers) {
    mTuning.rendererFactory = slowCpuFactory(std::chrono::milliseconds(2));
    startDaemon();
    auto client = welcomed();
    ASSERT_TRUE(client->send(sampleJob(longParams()), 5));
    ASSERT_TRUE(waitFirstTile(*client, 5));
    EXPECT_EQ(mDaemon->scheduler().metrics().liveJobs, 1u);
    client.reset();
    EXPECT_TRUE(waitUntil([&] {
        const SchedulerMetricsSnapshot m = mDaemon->scheduler().metrics();
        return m.liveJobs == 0 && m.busyWorkers == 0;
    }));
    const auto cancelled = size_t(JobOutcome::kCancelled);
    EXPECT_EQ(mDaemon->scheduler().metrics().jobsCompleted[0][cancelled], 1u);
}

TEST_F(DaemonTest, AFullQueueAnswersBusy) {
    mConfig.workers = 1;
    mConfig.interactiveQueueJobs = 1;
    mTuning.rendererFactory = slowCpuFactory(std::chrono::milliseconds(2));
    startDaemon();
    auto client = welcomed();
    ASSERT_TRUE(client->send(sampleJob(longParams()), 1));
    ASSERT_TRUE(waitFirstTile(*client, 1));
    ASSERT_TRUE(client->send(sampleJob(longParams()), 2));
    ASSERT_TRUE(client->send(sampleJob(sizedParams(64, 64, 64)), 1)); // r 1 is live
    JobReplies second = collect(*client, 2);
    EXPECT_TRUE(second.busy);
    JobReplies reused = collect(*client, 1);
    ASSERT_TRUE(reused.error.has_value());
    EXPECT_EQ(reused.error->code, ErrorCode::kInvalidArgument);
    ASSERT_TRUE(client->send(wire::Cancel{1}, 3));
    EXPECT_EQ(collect(*client, 1).done->code, ErrorCode::kCancelled);
}

TEST_F(DaemonTest, ListOverALimitIsLimitExceededAndTheConnectionStaysUsable) {
    mConfig.limits.maxCommands = 4;
    startDaemon();
    auto client = welcomed();
    wire::SubmitJob over = sampleJob(sizedParams(64, 64, 64));
    over.displayList = sampleList(/*extraCommands=*/2); // 5 commands: limit + 1
    ASSERT_TRUE(client->send(over, 1));
    JobReplies refused = collect(*client, 1);
    ASSERT_TRUE(refused.error.has_value());
    EXPECT_EQ(refused.error->code, ErrorCode::kLimitExceeded) << refused.error->message;

    wire::SubmitJob at = sampleJob(sizedParams(64, 64, 64));
    at.displayList = sampleList(/*extraCommands=*/1); // exactly the limit
    ASSERT_TRUE(client->send(at, 2));
    JobReplies accepted = collect(*client, 2);
    ASSERT_TRUE(accepted.done.has_value());
    EXPECT_EQ(accepted.done->code, ErrorCode::kOk);
}

TEST_F(DaemonTest, UploadThenJobByHash) {
    startDaemon();
    auto client = welcomed();
    dl::Image image;
    image.width = 4, image.height = 4;
    image.pixels.assign(4 * 4 * 3, 0);
    for (size_t i = 0; i < image.pixels.size(); i += 3)
        image.pixels[i] = 200;
    const std::vector<uint8_t> pixels = image.pixels;
    dl::DisplayListBuilder builder({0, 0, 100, 80});
    builder.drawImage(builder.addImage(std::move(image)),
                      builder.addTransform(dl::Affine::scale(50, 50)));
    wire::SubmitJob job{sizedParams(100, 80, 64),
                        *builder.build(),
                        {{wire::ResourceKind::kImage, 0, wire::sha256(pixels)}}};

    ASSERT_TRUE(client->send(job, 1)); // not uploaded yet
    JobReplies missing = collect(*client, 1);
    ASSERT_TRUE(missing.error.has_value());
    EXPECT_EQ(missing.error->code, ErrorCode::kNotFound);

    ASSERT_TRUE(client->send(wire::UploadResource{wire::ResourceKind::kImage, pixels}, 2));
    std::optional<wire::Frame> ack = client->receiveType(MessageType::kUploadAck);
    ASSERT_TRUE(ack.has_value());
    EXPECT_EQ(ack->header.requestId, 2u);
    EXPECT_EQ(wire::decodeUploadAck(ack->payload)->hash, wire::sha256(pixels));
    EXPECT_EQ(mDaemon->stats().resourceCount, 1u);

    ASSERT_TRUE(client->send(job, 3));
    JobReplies done = collect(*client, 3);
    // Accepted: the reference resolved. (The CPU backend does not draw images yet,
    // so the job itself may end Unsupported; either way it was planned and run.)
    EXPECT_FALSE(done.error.has_value());
    ASSERT_TRUE(done.done.has_value());
    ASSERT_TRUE(done.firstProgress.has_value());
    EXPECT_EQ(done.firstProgress->total, 4u); // 2 × 2 tiles of 64
    EXPECT_TRUE(done.done->code == ErrorCode::kOk || done.done->code == ErrorCode::kUnsupported)
        << done.done->message;
}

TEST_F(DaemonTest, SlowReaderOverTheReplyBoundEndsTheJobInsteadOfGrowing) {
    mTuning.maxQueuedReplyBytes = 256u << 10;
    startDaemon();
    auto client = welcomed();
    ASSERT_TRUE(client->send(sampleJob(sizedParams(4096, 4096, 512)), 1)); // 64 tiles of 1 MiB
    // Do not read until the job is over, so the socket and then the queue fill.
    EXPECT_TRUE(
        waitUntil([&] { return mDaemon->scheduler().metrics().liveJobs == 0; }, seconds(60)));
    JobReplies replies = collect(*client, 1);
    ASSERT_TRUE(replies.done.has_value());
    EXPECT_EQ(replies.done->code, ErrorCode::kLimitExceeded) << replies.done->message;
    EXPECT_LT(replies.done->tiles, 64u);
    EXPECT_EQ(replies.tiles.size(), replies.done->tiles);
}

TEST_F(DaemonTest, DrainLetsAnInFlightJobFinishAndRefusesNewOnes) {
    startDaemon();
    auto client = welcomed();
    ASSERT_TRUE(client->send(sampleJob(sizedParams(2048, 2048, 16)), 1));
    ASSERT_TRUE(waitFirstTile(*client, 1));
    std::thread stopper([&] { mDaemon->shutdown(); });
    bool sawDrain = false, doneAfterDrain = false;
    std::optional<wire::JobDone> done;
    std::optional<wire::Error> refused;
    // Read everything until the daemon closes the connection.
    while (std::optional<wire::Frame> frame = client->receive(seconds(60))) {
        const uint64_t r = frame->header.requestId;
        switch (frame->header.messageType()) {
        case MessageType::kDrain:
            sawDrain = true;
            EXPECT_EQ(wire::decodeDrain(frame->payload)->deadlineMs, 30'000u);
            EXPECT_TRUE(client->send(sampleJob(sizedParams(64, 64, 64)), 2));
            break;
        case MessageType::kJobDone:
            EXPECT_EQ(r, 1u);
            done = *wire::decodeJobDone(frame->payload);
            doneAfterDrain = sawDrain;
            break;
        case MessageType::kError:
            EXPECT_EQ(r, 2u);
            refused = *wire::decodeError(frame->payload);
            break;
        default: break;
        }
    }
    stopper.join();
    EXPECT_TRUE(sawDrain);
    ASSERT_TRUE(done.has_value());
    EXPECT_EQ(done->code, ErrorCode::kOk) << done->message;
    EXPECT_EQ(done->tiles, 128u * 128u);
    if (refused) { // when it reached the daemon before the close
        EXPECT_EQ(refused->code, ErrorCode::kUnavailable);
    }
    (void)doneAfterDrain;
    EXPECT_FALSE(mDaemon->ready());
    EXPECT_EQ(TestClient::connectUnix(mSocketPath), nullptr); // the socket file is gone
}

TEST_F(DaemonTest, DrainRefusesNewJobsAndEndsUnfinishedOnesUnavailable) {
    mConfig.drainGraceSeconds = 1;
    mTuning.rendererFactory = slowCpuFactory(std::chrono::milliseconds(2));
    startDaemon();
    auto client = welcomed();
    ASSERT_TRUE(client->send(sampleJob(longParams()), 1));
    ASSERT_TRUE(waitFirstTile(*client, 1));
    std::thread stopper([&] { mDaemon->shutdown(); });
    ASSERT_TRUE(client->receiveType(MessageType::kDrain).has_value());
    ASSERT_TRUE(client->send(sampleJob(sizedParams(64, 64, 64)), 2));
    JobReplies second = collect(*client, 2);
    ASSERT_TRUE(second.error.has_value());
    EXPECT_EQ(second.error->code, ErrorCode::kUnavailable);
    EXPECT_TRUE(second.error->retryable);
    JobReplies first = collect(*client, 1);
    ASSERT_TRUE(first.done.has_value());
    EXPECT_EQ(first.done->code, ErrorCode::kUnavailable);
    stopper.join();
}

} // namespace
} // namespace tessera::server::test

namespace tessera::server::test {
namespace {

TEST_F(DaemonTest, GpuBackendOnLlvmpipeRendersTilesAndReportsItsDevice) {
    // backend = gpu takes the GPU backend whatever the device (here llvmpipe); the tiles say
    // "gpu", and the metrics carry the device and the framebuffer pool.
    mConfig.backend = render::BackendKind::kGpu;
    mConfig.gpuDevice = "software";
    mConfig.workers = 1;
    startDaemon();
    auto client = welcomed();
    wire::JobParams params = sizedParams(100, 80, 32);
    params.backend = render::BackendKind::kAuto; // the worker's preferred backend
    ASSERT_TRUE(client->send(sampleJob(params), 7));
    JobReplies replies = collect(*client, 7);
    ASSERT_TRUE(replies.done.has_value());
    EXPECT_EQ(replies.done->code, ErrorCode::kOk) << replies.done->message;
    ASSERT_EQ(replies.tiles.size(), 12u);
    for (const wire::Frame& frame : replies.tiles) {
        Result<wire::TileView> tile = wire::decodeTile(frame.payload);
        ASSERT_TRUE(tile.isOk());
        EXPECT_EQ(tile->header.backend, "gpu");
    }
    const SchedulerMetricsSnapshot m = mDaemon->scheduler().metrics();
    ASSERT_EQ(m.backends.size(), 1u);
    EXPECT_EQ(m.backends[0].backend, "gpu");
    const std::string text = formatMetrics(m, mDaemon->stats());
    EXPECT_NE(text.find("tessera_backend_info{"), std::string::npos) << text;
    EXPECT_NE(text.find("llvmpipe"), std::string::npos);
    EXPECT_NE(text.find("tessera_gpu_pool_instances{"), std::string::npos);
    EXPECT_NE(text.find("tessera_gpu_pool_hits_total{"), std::string::npos);
}

} // namespace
} // namespace tessera::server::test
