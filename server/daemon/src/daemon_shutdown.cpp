// Daemon::Impl: the drain (PROTOCOL.md §6) and the orderly close.

#include "daemon_impl.h"
#include "daemon_log.h"
#include "systemd_notify.h"

namespace tessera::server {

void Daemon::Impl::requestStop() {
    {
        std::lock_guard lock(mStopMutex);
        mStopRequested = true;
    }
    mStopCondition.notify_all();
}

Status Daemon::Impl::run() {
    if (!mStarted.load()) return {ErrorCode::kInvalidArgument, "Daemon::run before start"};
    {
        std::unique_lock lock(mStopMutex);
        mStopCondition.wait(lock, [this] { return mStopRequested; });
    }
    shutdown();
    return Status::ok();
}

void Daemon::Impl::waitForFlush() {
    const auto until = Clock::now() + mTuning.flushTimeout;
    while (Clock::now() < until) {
        bool pending = false;
        for (const auto& session : mContext->liveSessions()) {
            pending = pending || session->queuedBytes() != 0;
        }
        if (!pending) return;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
}

void Daemon::Impl::shutdown() {
    if (mShutDown || !mStarted.load()) return;
    mShutDown = true;
    mReady = false;
    if (mTuning.notifySystemd) notifySystemd("STOPPING=1");
    const auto grace = std::chrono::milliseconds(uint64_t(mConfig.drainGraceSeconds) * 1000);
    LogEvent(spdlog::level::info, "draining").field("grace_ms", uint64_t(grace.count())).emit();

    runOnIo([this] {
        for (auto& listener : mListeners)
            listener->stop();
    });
    mContext->draining = true;
    for (const auto& session : mContext->liveSessions()) {
        session->sendDrain(uint32_t(grace.count()));
    }
    // Blocks this (controlling) thread only; the I/O threads keep delivering tiles meanwhile.
    const DrainReport report = mScheduler->drain(grace);
    waitForFlush();
    for (const auto& session : mContext->liveSessions())
        session->close();

    runOnIo([this] {
        if (mSignals) mSignals->cancel();
        if (mWatchdog) mWatchdog->cancel();
        if (mOps) mOps->stop();
    });
    mWork.reset();
    // Let the closes run, then stop whatever is left (idle keep-alive timers and the like).
    const auto until = Clock::now() + std::chrono::seconds(1);
    while (!mContext->liveSessions().empty() && Clock::now() < until) {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    mIo.stop();
    for (std::thread& thread : mIoThreads)
        thread.join();
    mIoThreads.clear();
    mScheduler->stop();
    LogEvent(spdlog::level::info, "stopped")
        .field("jobs_at_drain", report.jobsAtStart)
        .field("jobs_cancelled", report.jobsCancelled)
        .emit();
}

} // namespace tessera::server
