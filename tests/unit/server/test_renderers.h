#pragma once
// Test doubles for the scheduler: a renderer that blocks on a gate (and notices cancellation as a
// real backend does), a GPU stand-in that fails on purpose, a factory made of a lambda, and a
// watcher that records what a job's callbacks report.

#include "tessera/cpu/cpu_renderer.h"
#include "tessera/dl/builder.h"
#include "tessera/server/scheduler.h"

#include <chrono>
#include <condition_variable>
#include <cstring>
#include <functional>
#include <gtest/gtest.h>
#include <memory>
#include <mutex>
#include <vector>

namespace tessera::server::testing {

/// A generous bound on waits that should end at once; reaching it fails the test instead of
/// hanging it. Not a synchronization device.
inline constexpr std::chrono::seconds kHangGuard{60};

/// One render call seen by a GatedRenderer.
struct RenderCall {
    uint32_t outputWidth = 0; ///< tests tell jobs apart by their output width
    render::PixelRect region;
};

/// Shared by every GatedRenderer of a test. While closed, render calls block; a blocked call
/// returns kCancelled as soon as its RenderOptions::cancel becomes true (it polls the flag each
/// millisecond, as a backend checks it between its internal tiles).
class RenderGate {
  public:
    explicit RenderGate(bool open = true) : mOpen(open) {}

    void open() {
        {
            std::lock_guard lock(mMutex);
            mOpen = true;
        }
        mCv.notify_all();
    }
    void close() {
        std::lock_guard lock(mMutex);
        mOpen = false;
    }
    /// Waits until `count` calls have entered render(). False on the hang guard.
    bool waitForCalls(size_t count) {
        std::unique_lock lock(mMutex);
        return mCv.wait_for(lock, kHangGuard, [&] { return mCalls.size() >= count; });
    }
    std::vector<RenderCall> calls() const {
        std::lock_guard lock(mMutex);
        return mCalls;
    }

    /// Called by the renderer: records the call and blocks while the gate is closed.
    Status enter(const render::RenderOptions& options) {
        std::unique_lock lock(mMutex);
        mCalls.push_back({options.width, options.region});
        mCv.notify_all();
        while (!mOpen) {
            if (options.cancel != nullptr && options.cancel->load()) break;
            mCv.wait_for(lock, std::chrono::milliseconds(1));
        }
        if (options.cancel != nullptr && options.cancel->load())
            return {ErrorCode::kCancelled, "render cancelled"};
        return Status::ok();
    }

  private:
    mutable std::mutex mMutex;
    std::condition_variable mCv;
    bool mOpen;
    std::vector<RenderCall> mCalls;
};

/// Draws nothing (fills the target with `fill`) after passing the gate; fails every call from
/// the `failFrom`-th on (0-based, counted per instance) with `failCode`.
class GatedRenderer final : public render::Renderer {
  public:
    GatedRenderer(std::shared_ptr<RenderGate> gate, render::BackendKind kind, const char* name)
        : mGate(std::move(gate)), mKind(kind), mName(name) {}

    uint32_t failFrom = UINT32_MAX;
    ErrorCode failCode = ErrorCode::kInternal;
    uint8_t fill = 0;

    const char* name() const override { return mName; }
    render::BackendKind kind() const override { return mKind; }
    render::Capabilities capabilities() const override {
        render::Capabilities caps;
        caps.commands.set();
        caps.hardware = mKind == render::BackendKind::kGpu;
        return caps;
    }
    Status supports(const dl::DisplayList&, const render::RenderOptions&) const override {
        return Status::ok();
    }
    Status render(const dl::DisplayList&, const render::RenderTarget& target,
                  const render::RenderOptions& options) override {
        TESSERA_RETURN_IF_ERROR(mGate->enter(options));
        if (mCallCount++ >= failFrom) return {failCode, std::string(mName) + " failed on purpose"};
        for (uint32_t y = 0; y < target.height; ++y)
            std::memset(target.row(y), fill, target.width * target.bytesPerPixel());
        return Status::ok();
    }

  private:
    std::shared_ptr<RenderGate> mGate;
    render::BackendKind mKind;
    const char* mName;
    uint32_t mCallCount = 0;
};

/// A GPU stand-in: renders correct pixels (through a CPU renderer) for its first `goodCalls`
/// calls, then fails every call with `failCode` ("lost context").
class FlakyGpuRenderer final : public render::Renderer {
  public:
    FlakyGpuRenderer(uint32_t goodCalls, ErrorCode failCode)
        : mInner(cpu::createCpuRenderer(1)), mGoodCalls(goodCalls), mFailCode(failCode) {}

    const char* name() const override { return "gpu"; }
    render::BackendKind kind() const override { return render::BackendKind::kGpu; }
    render::Capabilities capabilities() const override {
        render::Capabilities caps = mInner->capabilities();
        caps.hardware = true;
        return caps;
    }
    Status supports(const dl::DisplayList& list,
                    const render::RenderOptions& options) const override {
        return mInner->supports(list, options);
    }
    Status render(const dl::DisplayList& list, const render::RenderTarget& target,
                  const render::RenderOptions& options) override {
        if (mCalls++ >= mGoodCalls) return {mFailCode, "GL context lost (on purpose)"};
        return mInner->render(list, target, options);
    }

  private:
    std::unique_ptr<render::Renderer> mInner;
    uint32_t mGoodCalls;
    ErrorCode mFailCode;
    uint32_t mCalls = 0;
};

/// A factory made of a lambda; counts the workers it equipped.
class LambdaRendererFactory final : public RendererFactory {
  public:
    using Make = std::function<Result<WorkerRenderers>(uint32_t)>;
    explicit LambdaRendererFactory(Make make) : mMake(std::move(make)) {}
    Result<WorkerRenderers> createWorkerRenderers(uint32_t index) override {
        Result<WorkerRenderers> made = mMake(index);
        ++mCreated;
        return made;
    }
    std::atomic<uint32_t> mCreated = 0;

  private:
    Make mMake;
};

/// Workers with a GatedRenderer as their only (CPU) renderer.
inline std::shared_ptr<LambdaRendererFactory> gatedCpuFactory(std::shared_ptr<RenderGate> gate) {
    return std::make_shared<LambdaRendererFactory>([gate](uint32_t) -> Result<WorkerRenderers> {
        WorkerRenderers r;
        r.cpu = std::make_unique<GatedRenderer>(gate, render::BackendKind::kCpu, "cpu");
        return r;
    });
}

/// Records a job's tiles and completion; hands out the callbacks. Outlives the scheduler's use
/// of the callbacks through shared ownership.
class JobWatcher {
  public:
    JobWatcher() : mState(std::make_shared<State>()) {}

    JobCallbacks callbacks() const {
        JobCallbacks callbacks;
        callbacks.onTile = [state = mState](TileResult&& tile) {
            std::lock_guard lock(state->mutex);
            state->tiles.push_back(std::move(tile));
        };
        callbacks.onComplete = [state = mState](JobCompletion&& completion) {
            {
                std::lock_guard lock(state->mutex);
                ++state->completions;
                state->completion = std::move(completion);
            }
            state->cv.notify_all();
        };
        return callbacks;
    }
    /// Waits for the completion (failing the test on the hang guard) and returns it.
    JobCompletion waitDone() const {
        std::unique_lock lock(mState->mutex);
        EXPECT_TRUE(mState->cv.wait_for(lock, kHangGuard, [&] { return mState->completions > 0; }))
            << "job did not complete";
        return mState->completion;
    }
    bool isDone() const {
        std::lock_guard lock(mState->mutex);
        return mState->completions > 0;
    }
    uint32_t completions() const {
        std::lock_guard lock(mState->mutex);
        return mState->completions;
    }
    std::vector<TileResult> tiles() const {
        std::lock_guard lock(mState->mutex);
        return mState->tiles;
    }

  private:
    struct State {
        std::mutex mutex;
        std::condition_variable cv;
        std::vector<TileResult> tiles;
        JobCompletion completion;
        uint32_t completions = 0;
    };
    std::shared_ptr<State> mState;
};

/// A small page with a few colored shapes (the CPU backend draws all of them).
inline dl::DisplayList sampleList(float width = 100, float height = 80) {
    dl::DisplayListBuilder builder({0, 0, width, height});
    const float red[3] = {0.9f, 0.1f, 0.1f}, blue[3] = {0.1f, 0.2f, 0.8f},
                green[3] = {0.2f, 0.7f, 0.3f};
    dl::PathBuilder rect, disc, tri;
    rect.rect(5, 5, width * 0.6f, height * 0.5f);
    disc.ellipse(width * 0.6f, height * 0.55f, width * 0.3f, height * 0.35f);
    tri.moveTo(0, height).lineTo(width * 0.5f, height * 0.2f).lineTo(width, height).close();
    builder.fillPath(builder.addPath(rect), 0, dl::FillRule::kNonZero,
                     builder.addSolidPaint(dl::kDeviceRGB, red));
    builder.fillPath(builder.addPath(disc), 0, dl::FillRule::kEvenOdd,
                     builder.addSolidPaint(dl::kDeviceRGB, blue, 0.7f));
    builder.fillPath(builder.addPath(tri), 0, dl::FillRule::kNonZero,
                     builder.addSolidPaint(dl::kDeviceRGB, green, 0.5f));
    Result<dl::DisplayList> list = builder.build();
    EXPECT_TRUE(list.isOk()) << list.status().toString();
    return std::move(list).value();
}

/// Params for a width × height output in tiles of `tileSize`.
inline wire::JobParams
sizedParams(uint32_t width, uint32_t height, uint32_t tileSize,
            wire::PriorityClass priority = wire::PriorityClass::kInteractive) {
    wire::JobParams params;
    params.width = width;
    params.height = height;
    params.tileSize = tileSize;
    params.priority = priority;
    return params;
}

} // namespace tessera::server::testing
