#include "daemon_impl.h"
#include "daemon_log.h"
#include "systemd_notify.h"
#include "tessera/codec/load.h"
#include "tessera/server/thread_name.h"

#include <boost/asio/post.hpp>
#include <csignal>
#include <future>

namespace tessera::server {
namespace asio = boost::asio;

// ---- SessionContext -------------------------------------------------------------------------

wire::JobLimits jobLimitsFor(const DaemonConfig& config) {
    wire::JobLimits limits;
    limits.maxOutputPixels = config.limits.maxOutputPixels;
    return limits;
}

SessionContext::SessionContext(const DaemonConfig& daemonConfig, const DaemonTuning& daemonTuning,
                               Scheduler& daemonScheduler)
    : config(daemonConfig), tuning(daemonTuning), scheduler(daemonScheduler),
      resources(uint64_t(daemonConfig.resourceCacheMiB) << 20),
      lists({uint64_t(daemonConfig.listCacheMiB) << 20}) {
    frameLimits.maxFrameBytes = config.maxFrameBytes;
    decodeLimits.displayList = config.limits;
    decodeLimits.job = jobLimitsFor(config);
    welcome.serverName = "tesserad";
    welcome.maxFrameBytes = config.maxFrameBytes;
    welcome.displayListLimits = config.limits;
    welcome.jobLimits = decodeLimits.job;
}

void SessionContext::addSession(uint64_t id, const std::shared_ptr<Session>& session) {
    std::lock_guard lock(mSessionsMutex);
    mSessions[id] = session;
}

void SessionContext::removeSession(uint64_t id) {
    std::lock_guard lock(mSessionsMutex);
    mSessions.erase(id);
}

std::vector<std::shared_ptr<Session>> SessionContext::liveSessions() {
    std::lock_guard lock(mSessionsMutex);
    std::vector<std::shared_ptr<Session>> live;
    for (auto& [id, weak] : mSessions) {
        if (auto session = weak.lock()) live.push_back(std::move(session));
    }
    return live;
}

// ---- Daemon::Impl: start-up -----------------------------------------------------------------

Daemon::Impl::Impl(DaemonConfig config, DaemonTuning tuning)
    : mConfig(std::move(config)), mTuning(std::move(tuning)) {}

Daemon::Impl::~Impl() { shutdown(); }

Status Daemon::Impl::buildScheduler() {
    SchedulerConfig config;
    const uint32_t hardware = std::max(1u, std::thread::hardware_concurrency());
    config.workers = mConfig.workers != 0 ? mConfig.workers : hardware;
    const auto interactive = size_t(wire::PriorityClass::kInteractive);
    const auto batch = size_t(wire::PriorityClass::kBatch);
    config.queue.classes[interactive] = {mConfig.interactiveWeight, mConfig.interactiveQueueJobs};
    config.queue.classes[batch] = {mConfig.batchWeight, mConfig.batchQueueJobs};
    config.jobLimits = jobLimitsFor(mConfig);
    config.maxTilesPerClaim = mConfig.tilesPerClaim;
    config.preparedCache.byteBudget = uint64_t(mConfig.preparedCacheMiB) << 20;
    config.workerNice = int(mConfig.workerNice);
    std::shared_ptr<RendererFactory> factory = mTuning.rendererFactory;
    if (!factory) {
        render::RendererConfig renderers;
        renderers.threads = mConfig.threadsPerWorker;
        gpu::GpuConfig& g = renderers.gpu;
        // The loader allows only the names parseDevicePreference() takes.
        if (auto device = gpu::parseDevicePreference(mConfig.gpuDevice)) g.device = *device;
        g.samples = mConfig.gpuSamples;
        g.poolBudgetBytes = uint64_t(mConfig.gpuPoolMiB) << 20;
        g.warmTileSize = mConfig.gpuWarmTileSize;
        g.warmInstances = mConfig.gpuWarmInstances;
        g.programCacheDir = mConfig.gpuProgramCache;
        g.debug = mConfig.gpuDebug;
        factory = createBackendRendererFactory(mConfig.backend, renderers, mConfig.gpuOnSoftwareGl);
    }
    mScheduler = std::make_unique<Scheduler>(config, std::move(factory));
    TESSERA_RETURN_IF_ERROR(mScheduler->start());
    for (const WorkerInfo& worker : mScheduler->workers()) {
        LogEvent(spdlog::level::debug, "worker warm")
            .field("preferred", worker.preferred)
            .field("cpu", worker.cpu)
            .emit();
    }
    // The GPU device each worker renders on, once (every worker has the same).
    for (const auto& backend : mScheduler->metrics().backends) {
        LogEvent event(spdlog::level::info, "gpu backend warm");
        event.field("worker", backend.worker);
        for (const auto& [key, value] : backend.report.info)
            event.field(key, value);
        event.emit();
        break;
    }
    // The image codecs (OpenImageIO: 0.3 s to load its libraries) are loaded now, as the
    // renderers are warmed, so that the first job with an image does not wait for them.
    if (auto codecs = codec::codecs(); codecs.isOk())
        LogEvent(spdlog::level::debug, "image codecs loaded").emit();
    else
        LogEvent(spdlog::level::warn, "image codecs unavailable: encoded images fail")
            .field("reason", codecs.status().toString())
            .emit();
    mContext = std::make_unique<SessionContext>(mConfig, mTuning, *mScheduler);
    return Status::ok();
}

Status Daemon::Impl::openListeners() {
    for (const ListenAddress& address : mConfig.listen) {
        auto listener =
            Listener::open(mIo, address, [this](Listener::Socket socket, const std::string& peer) {
                onAccept(std::move(socket), peer);
            });
        if (!listener.isOk()) return listener.status();
        mEndpoints.push_back({(*listener)->bound()});
        mListeners.push_back(std::move(listener).value());
    }
    return Status::ok();
}

Status Daemon::Impl::openOps() {
    if (mConfig.http.empty()) return Status::ok();
    OpsHooks hooks;
    hooks.healthy = [this] { return mStarted.load(); };
    hooks.ready = [this] { return mReady.load(); };
    hooks.counters = [this] { return stats(); };
    OpsLimits limits;
    limits.bodyCacheBytes = uint64_t(mConfig.listCacheMiB) << 20;
    auto ops = startOpsServer(mIo, mConfig.http, *mScheduler, std::move(hooks), limits);
    if (!ops.isOk()) return ops.status();
    mOpsPort = (*ops)->port();
    mOps = std::shared_ptr<OpsServer>(std::move(ops).value());
    return Status::ok();
}

void Daemon::Impl::onAccept(Listener::Socket socket, const std::string& peer) {
    if (mContext->counters.connectionsOpen.load() >= mConfig.maxConnections) {
        // Over the limit: accept and close at once, so the client sees EOF, not a hang.
        boost::system::error_code ignored;
        socket.close(ignored);
        LogEvent(spdlog::level::warn, "connection refused: max_connections")
            .field("listen", peer)
            .emit();
        return;
    }
    std::make_shared<Session>(*mContext, std::move(socket), peer)->start();
}

void Daemon::Impl::armWatchdog(std::chrono::milliseconds interval) {
    mWatchdog->expires_after(interval);
    mWatchdog->async_wait([this, interval](const boost::system::error_code& error) {
        if (error) return;
        notifySystemd("WATCHDOG=1");
        armWatchdog(interval);
    });
}

void Daemon::Impl::startSignalsAndWatchdog() {
    if (mTuning.handleSignals) {
        mSignals = std::make_unique<asio::signal_set>(mIo, SIGTERM, SIGINT);
        mSignals->async_wait([this](const boost::system::error_code& error, int signal) {
            if (error) return;
            LogEvent(spdlog::level::info, "signal: draining").field("signal", signal).emit();
            requestStop();
        });
    }
    const std::chrono::milliseconds interval = watchdogInterval(mConfig.watchdogSeconds);
    if (mTuning.notifySystemd && interval.count() > 0) {
        mWatchdog = std::make_unique<asio::steady_timer>(mIo);
        armWatchdog(interval);
    }
}

Status Daemon::Impl::start() {
    if (mStarted.exchange(true)) return {ErrorCode::kInvalidArgument, "Daemon started twice"};
    Status status = buildScheduler();
    if (status.isOk()) status = openListeners();
    if (status.isOk()) status = openOps();
    if (!status.isOk()) {
        mListeners.clear();
        if (mScheduler) mScheduler->stop();
        mStarted = false;
        mShutDown = true;
        return status;
    }
    startSignalsAndWatchdog();
    mWork.emplace(mIo.get_executor());
    // One socket thread serves many connections: it only moves bytes and decodes, and every
    // extra one costs a cross-thread wakeup per tile (measured: 1 thread gave 12% more jobs/s
    // than 2 on 2 cores with 16 clients).
    const uint32_t threads = mConfig.ioThreads != 0
                                 ? mConfig.ioThreads
                                 : std::max(1u, std::thread::hardware_concurrency() / 8);
    for (uint32_t i = 0; i < threads; ++i)
        mIoThreads.emplace_back([this, i] {
            nameThisThread("io-" + std::to_string(i));
            mIo.run();
        });
    runOnIo([this] {
        for (auto& listener : mListeners)
            listener->start();
    });
    mReady = true;
    if (mTuning.notifySystemd) notifySystemd("READY=1");
    LogEvent event(spdlog::level::info, "ready");
    for (const BoundEndpoint& endpoint : mEndpoints) {
        event.field("listen", endpoint.address.toString());
    }
    event.field("workers", uint32_t(mScheduler->workers().size())).emit();
    return Status::ok();
}

void Daemon::Impl::runOnIo(std::function<void()> work) {
    std::promise<void> done;
    asio::post(mIo, [&] {
        work();
        done.set_value();
    });
    done.get_future().wait();
}

DaemonCounters Daemon::Impl::stats() const {
    DaemonCounters s;
    if (!mContext) return s;
    const AtomicDaemonCounters& c = mContext->counters;
    s.connectionsOpen = c.connectionsOpen, s.connectionsTotal = c.connectionsTotal;
    s.handshakeFailures = c.handshakeFailures, s.framesIn = c.framesIn;
    s.framesOut = c.framesOut, s.bytesIn = c.bytesIn, s.bytesOut = c.bytesOut;
    s.protocolErrors = c.protocolErrors;
    s.resourceBytes = mContext->resources.bytesUsed();
    s.resourceCount = mContext->resources.size();
    const wire::DisplayListCache::Stats lists = mContext->lists.stats();
    s.listCacheHits = lists.hits, s.listCacheMisses = lists.misses;
    s.listCacheEvictions = lists.evictions, s.listCacheBytes = lists.bytes;
    s.listCacheEntries = lists.entries;
    return s;
}

// ---- Daemon ---------------------------------------------------------------------------------

Daemon::Daemon(DaemonConfig config, DaemonTuning tuning)
    : mImpl(std::make_unique<Impl>(std::move(config), std::move(tuning))) {}
Daemon::~Daemon() = default;
Status Daemon::start() { return mImpl->start(); }
Status Daemon::run() { return mImpl->run(); }
void Daemon::requestStop() { mImpl->requestStop(); }
void Daemon::shutdown() { mImpl->shutdown(); }
bool Daemon::ready() const { return mImpl->mReady.load(); }
std::vector<BoundEndpoint> Daemon::endpoints() const { return mImpl->mEndpoints; }
uint16_t Daemon::opsPort() const { return mImpl->mOpsPort; }
DaemonCounters Daemon::stats() const { return mImpl->stats(); }
Scheduler& Daemon::scheduler() { return *mImpl->mScheduler; }

} // namespace tessera::server
