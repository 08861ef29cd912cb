#pragma once
/// \file
/// tesserad's configuration: every setting has a TOML key and a command-line flag made from it
/// (`queue.batch_weight` ↔ `--queue-batch-weight`), a default in the embedded default config
/// (server/config/default.toml), and a range the loader checks. Load order: embedded defaults,
/// then `--config FILE`, then flags.

#include "tessera/dl/limits.h"
#include "tessera/dl/status.h"
#include "tessera/render/renderer.h"

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace tessera::server {

/// Where the daemon listens. `unix:PATH` or `tcp:HOST:PORT` (HOST may be `[v6]`).
struct ListenAddress {
    enum class Kind : uint8_t { kUnix, kTcp };
    Kind kind = Kind::kUnix;
    std::string path; ///< kUnix: socket path
    std::string host; ///< kTcp: host name or address, without brackets
    uint16_t port = 0;
    /// kTcp: host is 127.0.0.0/8, ::1 or "localhost".
    bool isLoopback() const;
    std::string toString() const;
};

/// Parses `unix:PATH` / `tcp:HOST:PORT`; kInvalidArgument naming what is wrong.
Result<ListenAddress> parseListenAddress(std::string_view text);

struct DaemonConfig {
    std::vector<ListenAddress> listen;
    std::string http;     ///< ops HTTP port, `HOST:PORT`; empty = none
    std::string token;    ///< hello token; required when any TCP listener is not loopback
    uint32_t workers = 0; ///< render workers; 0 = one per hardware thread
    uint32_t threadsPerWorker = 1;
    uint32_t workerNice = 5; ///< SchedulerConfig::workerNice: socket threads preempt renders
    render::BackendKind backend = render::BackendKind::kAuto;
    bool gpuOnSoftwareGl = false;   ///< let `auto` pick the GPU backend on llvmpipe too
    std::string gpuDevice = "auto"; ///< auto, hardware, software (gpu::DevicePreference)
    uint32_t gpuSamples = 4;        ///< MSAA samples, clamped to the device's maximum
    uint32_t gpuPoolMiB = 1024;     ///< framebuffer-pool budget per worker
    uint32_t gpuWarmTileSize = 256; ///< framebuffer instances made at start (0 = none)
    uint32_t gpuWarmInstances = 2;
    std::string gpuProgramCache; ///< program-binary cache directory; "" = none
    bool gpuDebug = false;       ///< KHR_debug messages into the log
    uint32_t interactiveQueueJobs = 256, batchQueueJobs = 64;
    uint32_t interactiveWeight = 4, batchWeight = 1;
    uint32_t tilesPerClaim = 4; ///< SchedulerConfig::maxTilesPerClaim
    uint32_t maxFrameBytes = 256u << 20;
    uint32_t maxConnections = 1024;
    /// Threads running the sockets (reads, Hello, decoding jobs, writes); 0 = one per 8
    /// hardware threads, at least 1. Rendering never runs on them.
    uint32_t ioThreads = 0;
    uint32_t resourceCacheMiB = 512;
    /// Decoded display lists kept by their bytes (wire::DisplayListCache), for protocol 2 jobs
    /// and, as much again, for POST /v1/render bodies (OpsLimits::bodyCacheBytes); 0 = none.
    uint32_t listCacheMiB = 256;
    /// Preparations kept across jobs of one list and transform (PreparedCache); 0 = none.
    uint32_t preparedCacheMiB = 256;
    uint32_t drainGraceSeconds = 30;
    uint32_t watchdogSeconds = 0;   ///< 0 = take WATCHDOG_USEC from systemd, if any
    std::string logLevel = "info";  ///< trace, debug, info, warn, error
    std::string logFormat = "json"; ///< json or text
    dl::Limits limits;
};

/// The embedded default configuration text (TOML).
std::string_view defaultConfigText();

/// Applies TOML `text` over `config`. Unknown keys and values out of range are kInvalidArgument
/// naming the key (and `origin`, e.g. the file name, with the line).
Status applyToml(std::string_view text, std::string_view origin, DaemonConfig& config);

/// What the command line asked for besides settings.
struct CommandLine {
    bool exitNow = false;     ///< --help / --version was printed
    std::string configFile;   ///< --config FILE ("" = none)
    bool checkConfig = false; ///< --check-config: load, validate, print, exit
};

/// Builds the configuration from the embedded defaults, `--config FILE` and flags (args[0] is
/// the program name). Help and version text go to `out`. Errors: kInvalidArgument (usage or a
/// bad value), kIo (config file unreadable).
Result<CommandLine> loadConfig(std::span<const std::string> args, std::string& out,
                               DaemonConfig& config);

/// Cross-setting checks: at least one listener, a token when a TCP listener is not loopback
/// (at least 16 bytes), HTTP address parseable.
Status validateConfig(const DaemonConfig& config);

/// The configuration as TOML (token redacted), for --check-config and the startup log.
std::string toToml(const DaemonConfig& config);

} // namespace tessera::server
