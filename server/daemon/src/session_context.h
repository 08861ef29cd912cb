#pragma once
/// \file
/// SessionContext: what every session shares — configuration, the scheduler, the resource
/// store, the handshake reply, the drain flag, counters and the registry of live sessions.
/// Owned by the daemon; outlives every session (the io_context holding them is destroyed first).

#include "tessera/server/daemon.h"
#include "tessera/wire/list_cache.h"
#include "tessera/wire/messages.h"
#include "tessera/wire/resource_store.h"
#include "tessera/wire/submit_job.h"

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <vector>

namespace tessera::server {

class Session;

/// Daemon-wide counters, updated with relaxed atomics from the I/O threads.
struct AtomicDaemonCounters {
    std::atomic<uint64_t> connectionsOpen{0}, connectionsTotal{0}, handshakeFailures{0};
    std::atomic<uint64_t> framesIn{0}, framesOut{0}, bytesIn{0}, bytesOut{0}, protocolErrors{0};
};

/// Thread-safety: the const members are fixed before the first session; the atomics and the
/// registry (guarded by mSessionsMutex) may be used from any thread.
struct SessionContext {
    SessionContext(const DaemonConfig& config, const DaemonTuning& tuning, Scheduler& scheduler);

    const DaemonConfig& config;
    const DaemonTuning& tuning;
    Scheduler& scheduler;
    wire::LruResourceStore resources;
    wire::DisplayListCache lists; ///< decoded lists of protocol 2 jobs, by their bytes
    wire::FrameLimits frameLimits;
    wire::DecodeLimits decodeLimits;
    wire::Welcome welcome; ///< version is set per session
    std::vector<uint16_t> versions = wire::supportedVersions();

    std::atomic<bool> draining{false};
    std::atomic<uint32_t> drainDeadlineMs{0};
    std::atomic<uint64_t> nextSessionId{1};
    AtomicDaemonCounters counters;

    /// Live sessions, for Drain and the final close.
    void addSession(uint64_t id, const std::shared_ptr<Session>& session);
    void removeSession(uint64_t id);
    std::vector<std::shared_ptr<Session>> liveSessions();

  private:
    std::mutex mSessionsMutex;
    std::map<uint64_t, std::weak_ptr<Session>> mSessions;
};

/// The JobLimits the scheduler and the decoder enforce for `config`.
wire::JobLimits jobLimitsFor(const DaemonConfig& config);

} // namespace tessera::server
