#pragma once
/// \file
/// The ops HTTP port of tesserad: `/healthz`, `/readyz`, Prometheus `/metrics`, and
/// `POST /v1/render` (a display list or a document in, a PNG out) for web backends that want a
/// preview with one HTTP call. HTTP/1.1 (Boost.Beast) on the daemon's io_context; rendering goes
/// through the same Scheduler as socket jobs, never on the I/O threads.

#include "tessera/dl/status.h"
#include "tessera/server/scheduler.h"

#include <boost/asio/io_context.hpp>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace tessera::server {

/// Daemon-wide counters beyond the scheduler's, for /metrics.
struct DaemonCounters {
    uint64_t connectionsOpen = 0, connectionsTotal = 0, handshakeFailures = 0;
    uint64_t framesIn = 0, framesOut = 0, bytesIn = 0, bytesOut = 0, protocolErrors = 0;
    uint64_t resourceBytes = 0, resourceCount = 0;
    /// wire::DisplayListCache: decoded lists kept by their bytes.
    uint64_t listCacheHits = 0, listCacheMisses = 0, listCacheEvictions = 0;
    uint64_t listCacheBytes = 0, listCacheEntries = 0;
    /// The ops port's cache of decoded POST /v1/render bodies (filled in by the ops port).
    uint64_t bodyCacheHits = 0, bodyCacheMisses = 0, bodyCacheEvictions = 0;
    uint64_t bodyCacheBytes = 0, bodyCacheEntries = 0;
};

/// What the ops port asks the daemon. Each function is called on an I/O thread and must be
/// cheap and thread-safe.
struct OpsHooks {
    std::function<bool()> healthy;            ///< process alive and able to render
    std::function<bool()> ready;              ///< warm and accepting (not draining)
    std::function<DaemonCounters()> counters; ///< may be empty: zeros
};

/// Limits of the HTTP port.
struct OpsLimits {
    uint64_t maxBodyBytes = 256ull << 20; ///< POST /v1/render request body
    uint32_t maxConnections = 256;
    uint32_t requestTimeoutMs = 120'000; ///< whole request, render included
    /// Decoded bodies of POST /v1/render kept by their bytes, media type and page, so that the
    /// same document asked for again (another size, say) is neither imported nor prepared
    /// again; 0 = none.
    uint64_t bodyCacheBytes = 256ull << 20;
};

/// The running HTTP port. Thread-safety: stop() may be called from any thread.
class OpsServer {
  public:
    virtual ~OpsServer() = default;
    /// The bound port (useful when started on port 0).
    virtual uint16_t port() const = 0;
    /// Closes the listener and open connections; in-flight renders are cancelled.
    virtual void stop() = 0;
};

/// Binds `hostPort` ("127.0.0.1:7879", "[::1]:0") on `io` and serves until stop(). `scheduler`
/// outlives the server. Errors: kInvalidArgument (address), kIo (bind/listen failed).
Result<std::unique_ptr<OpsServer>> startOpsServer(boost::asio::io_context& io,
                                                  const std::string& hostPort, Scheduler& scheduler,
                                                  OpsHooks hooks, OpsLimits limits = {});

/// Prometheus text exposition (version 0.0.4) of the scheduler snapshot and the daemon
/// counters: jobs, tiles per backend, queue depth per class, latency histograms, fallbacks,
/// rejections, bytes. Metric names start with `tessera_`.
std::string formatMetrics(const SchedulerMetricsSnapshot& scheduler, const DaemonCounters& daemon);

} // namespace tessera::server
