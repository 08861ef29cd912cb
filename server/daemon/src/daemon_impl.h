#pragma once
/// \file
/// Daemon::Impl, shared by daemon.cpp (start-up) and daemon_shutdown.cpp (drain and close).

#include "listener.h"
#include "session.h"
#include "session_context.h"
#include "tessera/server/daemon.h"

#include <atomic>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace tessera::server {

class OpsServer;

/// Member order is destruction order in reverse: the io_context (which owns the sessions)
/// goes before the context and the scheduler they refer to.
class Daemon::Impl {
  public:
    Impl(DaemonConfig config, DaemonTuning tuning);
    ~Impl();

    Status start();
    void shutdown();
    void requestStop();
    Status run();
    DaemonCounters stats() const;

    DaemonConfig mConfig;
    DaemonTuning mTuning;
    std::unique_ptr<Scheduler> mScheduler;
    std::unique_ptr<SessionContext> mContext;
    boost::asio::io_context mIo;
    std::optional<boost::asio::executor_work_guard<boost::asio::io_context::executor_type>> mWork;
    std::vector<std::thread> mIoThreads;
    std::vector<std::unique_ptr<Listener>> mListeners;
    std::vector<BoundEndpoint> mEndpoints;
    std::unique_ptr<boost::asio::signal_set> mSignals;
    std::unique_ptr<boost::asio::steady_timer> mWatchdog;
    std::shared_ptr<OpsServer> mOps;
    uint16_t mOpsPort = 0;

    std::atomic<bool> mStarted{false};
    std::atomic<bool> mReady{false};
    bool mShutDown = false;
    std::mutex mStopMutex;
    std::condition_variable mStopCondition;
    bool mStopRequested = false;

  private:
    Status buildScheduler();
    Status openListeners();
    Status openOps();
    void startSignalsAndWatchdog();
    void armWatchdog(std::chrono::milliseconds interval);
    void onAccept(Listener::Socket socket, const std::string& peer);
    /// Runs `work` on an I/O thread and waits for it.
    void runOnIo(std::function<void()> work);
    void waitForFlush();
};

} // namespace tessera::server
