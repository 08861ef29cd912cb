// Listener addresses, the cross-setting checks, and printing the configuration back as TOML.
#include "tessera/server/daemon_config.h"

#include <charconv>
#include <sstream>
#include <sys/un.h>

namespace tessera::server {
namespace {

Status badAddress(std::string_view text, std::string_view why) {
    return {ErrorCode::kInvalidArgument, "listen address '" + std::string(text) +
                                             "': " + std::string(why) +
                                             " (expected unix:PATH or tcp:HOST:PORT)"};
}

/// Splits `HOST:PORT` / `[V6]:PORT`.
Status splitHostPort(std::string_view text, std::string_view rest, std::string& host,
                     uint16_t& port) {
    size_t colon;
    if (!rest.empty() && rest.front() == '[') {
        const size_t close = rest.find(']');
        if (close == std::string_view::npos || close + 1 >= rest.size() || rest[close + 1] != ':')
            return badAddress(text, "unterminated [IPv6] host");
        host = std::string(rest.substr(1, close - 1));
        colon = close + 1;
    } else {
        colon = rest.rfind(':');
        if (colon == std::string_view::npos) return badAddress(text, "no port");
        host = std::string(rest.substr(0, colon));
        if (host.find(':') != std::string::npos)
            return badAddress(text, "write an IPv6 host as [addr]");
    }
    if (host.empty()) return badAddress(text, "empty host");
    const std::string_view digits = rest.substr(colon + 1);
    unsigned value = 0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size() || value == 0 ||
        value > 65535)
        return badAddress(text, "port must be 1..65535");
    port = static_cast<uint16_t>(value);
    return Status::ok();
}

} // namespace

bool ListenAddress::isLoopback() const {
    if (kind != Kind::kTcp) return false;
    return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

std::string ListenAddress::toString() const {
    if (kind == Kind::kUnix) return "unix:" + path;
    const bool v6 = host.find(':') != std::string::npos;
    return "tcp:" + (v6 ? "[" + host + "]" : host) + ":" + std::to_string(port);
}

Result<ListenAddress> parseListenAddress(std::string_view text) {
    ListenAddress a;
    if (text.starts_with("unix:")) {
        a.path = std::string(text.substr(5));
        if (a.path.empty()) return badAddress(text, "empty socket path");
        if (a.path.size() >= sizeof(sockaddr_un{}.sun_path))
            return badAddress(text, "socket path longer than " +
                                        std::to_string(sizeof(sockaddr_un{}.sun_path) - 1) +
                                        " bytes");
        return a;
    }
    if (!text.starts_with("tcp:")) return badAddress(text, "unknown scheme");
    a.kind = ListenAddress::Kind::kTcp;
    TESSERA_RETURN_IF_ERROR(splitHostPort(text, text.substr(4), a.host, a.port));
    return a;
}

Status validateConfig(const DaemonConfig& config) {
    if (config.listen.empty())
        return {ErrorCode::kInvalidArgument, "listen: no listener configured"};
    constexpr size_t kMinTokenBytes = 16;
    for (const ListenAddress& a : config.listen) {
        if (a.kind == ListenAddress::Kind::kTcp && !a.isLoopback() &&
            config.token.size() < kMinTokenBytes)
            return {ErrorCode::kInvalidArgument,
                    "listen: " + a.toString() + " is not loopback: set a token of at least " +
                        std::to_string(kMinTokenBytes) + " bytes (token / --token)"};
    }
    if (!config.http.empty()) {
        auto http = parseListenAddress("tcp:" + config.http);
        if (!http) return {ErrorCode::kInvalidArgument, "http: " + http.status().message()};
    }
    if (!config.token.empty() && config.token.size() < kMinTokenBytes)
        return {ErrorCode::kInvalidArgument,
                "token: at least " + std::to_string(kMinTokenBytes) + " bytes"};
    return Status::ok();
}

std::string toToml(const DaemonConfig& c) {
    std::ostringstream o;
    o << "listen = [";
    for (size_t i = 0; i < c.listen.size(); ++i)
        o << (i ? ", " : "") << '"' << c.listen[i].toString() << '"';
    o << "]\nhttp = \"" << c.http << "\"\ntoken = \"" << (c.token.empty() ? "" : "<redacted>")
      << "\"\n";
    o << "\n[render]\nworkers = " << c.workers << "\nthreads_per_worker = " << c.threadsPerWorker
      << "\nworker_nice = " << c.workerNice << "\nbackend = \""
      << render::backendKindName(c.backend)
      << "\"\ngpu_on_software_gl = " << (c.gpuOnSoftwareGl ? "true" : "false") << "\n";
    std::string cache;
    for (char ch : c.gpuProgramCache) {
        if (ch == '"' || ch == '\\') cache += '\\';
        cache += ch;
    }
    o << "\n[gpu]\ndevice = \"" << c.gpuDevice << "\"\nsamples = " << c.gpuSamples
      << "\npool_mib = " << c.gpuPoolMiB << "\nwarm_tile_size = " << c.gpuWarmTileSize
      << "\nwarm_instances = " << c.gpuWarmInstances << "\nprogram_cache = \"" << cache
      << "\"\ndebug = " << (c.gpuDebug ? "true" : "false") << "\n";
    o << "\n[queue]\ninteractive_jobs = " << c.interactiveQueueJobs
      << "\nbatch_jobs = " << c.batchQueueJobs << "\ninteractive_weight = " << c.interactiveWeight
      << "\nbatch_weight = " << c.batchWeight << "\ntiles_per_claim = " << c.tilesPerClaim << "\n";
    o << "\n[server]\nmax_frame_bytes = " << c.maxFrameBytes
      << "\nmax_connections = " << c.maxConnections << "\nio_threads = " << c.ioThreads
      << "\nresource_cache_mib = " << c.resourceCacheMiB << "\nlist_cache_mib = " << c.listCacheMiB
      << "\nprepared_cache_mib = " << c.preparedCacheMiB
      << "\ndrain_grace_seconds = " << c.drainGraceSeconds
      << "\nwatchdog_seconds = " << c.watchdogSeconds << "\n";
    o << "\n[log]\nlevel = \"" << c.logLevel << "\"\nformat = \"" << c.logFormat << "\"\n";
    const dl::Limits& l = c.limits;
    o << "\n[limits]\nmax_commands = " << l.maxCommands << "\nmax_verbs = " << l.maxVerbs
      << "\nmax_points = " << l.maxPoints << "\nmax_nesting_depth = " << l.maxNestingDepth
      << "\nmax_sub_list_depth = " << l.maxSubListDepth << "\nmax_dashes = " << l.maxDashes
      << "\nmax_image_dimension = " << l.maxImageDimension
      << "\nmax_image_pixels = " << l.maxImagePixels << "\nmax_image_bytes = " << l.maxImageBytes
      << "\nmax_colorants = " << l.maxColorants
      << "\nmax_function_samples = " << l.maxFunctionSamples
      << "\nmax_mesh_vertices = " << l.maxMeshVertices << "\nmax_resources = " << l.maxResources
      << "\nmax_output_pixels = " << l.maxOutputPixels << "\n";
    return o.str();
}

} // namespace tessera::server
