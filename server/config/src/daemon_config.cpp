// The setting table, and loading it from TOML and flags. Each setting is one row: its TOML key,
// the flag made from the key, its range and where it lives in DaemonConfig.
#include "tessera/server/daemon_config.h"

#include "default_config.h" // generated: kDefaultConfigToml

#include <CLI/CLI.hpp>
#include <charconv>
#include <fstream>
#include <map>
#include <sstream>
#include <toml++/toml.h>
#include <variant>

namespace tessera::server {
namespace {

using FieldRef = std::variant<uint32_t*, uint64_t*, std::string*, bool*, render::BackendKind*,
                              std::vector<ListenAddress>*>;

struct Setting {
    const char* key;
    FieldRef (*field)(DaemonConfig&);
    uint64_t min = 0, max = UINT32_MAX;
    const char* choices = nullptr; ///< strings: allowed values, space separated
    const char* alias = nullptr;   ///< a short flag besides the one made from the key
};

#define TESSERA_FIELD(member) [](DaemonConfig& c) -> FieldRef { return &c.member; }

const Setting kSettings[] = {
    {"listen", TESSERA_FIELD(listen)},
    {"http", TESSERA_FIELD(http)},
    {"token", TESSERA_FIELD(token)},
    {"render.workers", TESSERA_FIELD(workers), 0, 256, nullptr, "--workers"},
    {"render.threads_per_worker", TESSERA_FIELD(threadsPerWorker), 1, 64},
    {"render.worker_nice", TESSERA_FIELD(workerNice), 0, 19},
    {"render.backend", TESSERA_FIELD(backend), 0, 0, nullptr, "--backend"},
    {"render.gpu_on_software_gl", TESSERA_FIELD(gpuOnSoftwareGl)},
    {"gpu.device", TESSERA_FIELD(gpuDevice), 0, 0, "auto hardware software"},
    {"gpu.samples", TESSERA_FIELD(gpuSamples), 1, 32},
    {"gpu.pool_mib", TESSERA_FIELD(gpuPoolMiB), 16, 1u << 20},
    {"gpu.warm_tile_size", TESSERA_FIELD(gpuWarmTileSize), 0, 4096},
    {"gpu.warm_instances", TESSERA_FIELD(gpuWarmInstances), 1, 64},
    {"gpu.program_cache", TESSERA_FIELD(gpuProgramCache)},
    {"gpu.debug", TESSERA_FIELD(gpuDebug)},
    {"queue.interactive_jobs", TESSERA_FIELD(interactiveQueueJobs), 1, 1u << 20},
    {"queue.batch_jobs", TESSERA_FIELD(batchQueueJobs), 1, 1u << 20},
    {"queue.interactive_weight", TESSERA_FIELD(interactiveWeight), 1, 1000},
    {"queue.batch_weight", TESSERA_FIELD(batchWeight), 1, 1000},
    {"queue.tiles_per_claim", TESSERA_FIELD(tilesPerClaim), 1, 64},
    {"server.max_frame_bytes", TESSERA_FIELD(maxFrameBytes), 4096, 1u << 31},
    {"server.max_connections", TESSERA_FIELD(maxConnections), 1, 1u << 20},
    {"server.io_threads", TESSERA_FIELD(ioThreads), 0, 64},
    {"server.resource_cache_mib", TESSERA_FIELD(resourceCacheMiB), 0, 1u << 20},
    {"server.list_cache_mib", TESSERA_FIELD(listCacheMiB), 0, 1u << 20},
    {"server.prepared_cache_mib", TESSERA_FIELD(preparedCacheMiB), 0, 1u << 20},
    {"server.drain_grace_seconds", TESSERA_FIELD(drainGraceSeconds), 0, 3600},
    {"server.watchdog_seconds", TESSERA_FIELD(watchdogSeconds), 0, 3600},
    {"log.level", TESSERA_FIELD(logLevel), 0, 0, "trace debug info warn error"},
    {"log.format", TESSERA_FIELD(logFormat), 0, 0, "json text"},
    {"limits.max_commands", TESSERA_FIELD(limits.maxCommands), 1},
    {"limits.max_verbs", TESSERA_FIELD(limits.maxVerbs), 1},
    {"limits.max_points", TESSERA_FIELD(limits.maxPoints), 1},
    {"limits.max_nesting_depth", TESSERA_FIELD(limits.maxNestingDepth), 1, 1024},
    {"limits.max_sub_list_depth", TESSERA_FIELD(limits.maxSubListDepth), 1, 64},
    {"limits.max_dashes", TESSERA_FIELD(limits.maxDashes), 1, 1024},
    {"limits.max_image_dimension", TESSERA_FIELD(limits.maxImageDimension), 1, 1u << 20},
    {"limits.max_image_pixels", TESSERA_FIELD(limits.maxImagePixels), 1, 1ull << 40},
    {"limits.max_image_bytes", TESSERA_FIELD(limits.maxImageBytes), 1, 1ull << 40},
    {"limits.max_colorants", TESSERA_FIELD(limits.maxColorants), 1, 32},
    {"limits.max_function_samples", TESSERA_FIELD(limits.maxFunctionSamples), 1},
    {"limits.max_mesh_vertices", TESSERA_FIELD(limits.maxMeshVertices), 1},
    {"limits.max_resources", TESSERA_FIELD(limits.maxResources), 1},
    {"limits.max_output_pixels", TESSERA_FIELD(limits.maxOutputPixels), 1, 1ull << 40},
};

#undef TESSERA_FIELD

/// `queue.batch_weight` → `--queue-batch-weight`; top-level keys keep their name.
std::string flagName(std::string_view key) {
    std::string flag = "--";
    for (char c : key)
        flag += (c == '.' || c == '_') ? '-' : c;
    return flag;
}

const Setting* findSetting(std::string_view key) {
    for (const Setting& s : kSettings)
        if (key == s.key) return &s;
    return nullptr;
}

Status invalid(std::string_view where, std::string_view what) {
    return {ErrorCode::kInvalidArgument, std::string(where) + ": " + std::string(what)};
}

Status setUnsigned(const Setting& s, std::string_view where, uint64_t value, FieldRef field) {
    if (value < s.min || value > s.max)
        return invalid(where, std::to_string(value) + " is out of range " + std::to_string(s.min) +
                                  ".." + std::to_string(s.max));
    if (auto* p = std::get_if<uint32_t*>(&field)) **p = static_cast<uint32_t>(value);
    if (auto* p = std::get_if<uint64_t*>(&field)) **p = value;
    return Status::ok();
}

bool hasChoice(const char* choices, std::string_view value) {
    std::istringstream words(choices);
    for (std::string w; words >> w;)
        if (w == value) return true;
    return false;
}

/// Sets one value given as text (a flag, or a TOML string).
Status setFromText(const Setting& s, std::string_view where, std::string_view text,
                   DaemonConfig& c) {
    FieldRef field = s.field(c);
    if (std::holds_alternative<uint32_t*>(field) || std::holds_alternative<uint64_t*>(field)) {
        uint64_t v = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (ec != std::errc() || end != text.data() + text.size())
            return invalid(where,
                           "expected a non-negative integer, got '" + std::string(text) + "'");
        return setUnsigned(s, where, v, field);
    }
    if (auto* p = std::get_if<std::string*>(&field)) {
        if (s.choices && !hasChoice(s.choices, text))
            return invalid(where, "'" + std::string(text) + "' is not one of: " + s.choices);
        **p = std::string(text);
        return Status::ok();
    }
    if (auto* p = std::get_if<bool*>(&field)) {
        if (text == "true" || text == "1" || text == "yes")
            **p = true;
        else if (text == "false" || text == "0" || text == "no")
            **p = false;
        else
            return invalid(where, "expected true or false, got '" + std::string(text) + "'");
        return Status::ok();
    }
    if (auto* p = std::get_if<render::BackendKind*>(&field)) {
        auto kind = render::parseBackendKind(text);
        if (!kind) return invalid(where, kind.status().message());
        **p = kind.value();
        return Status::ok();
    }
    auto address = parseListenAddress(text);
    if (!address) return invalid(where, address.status().message());
    std::get<std::vector<ListenAddress>*>(field)->push_back(address.value());
    return Status::ok();
}

/// Sets one value from a TOML node of the matching type.
Status setFromToml(const Setting& s, std::string_view where, const toml::node& node,
                   DaemonConfig& c) {
    FieldRef field = s.field(c);
    if (auto* list = std::get_if<std::vector<ListenAddress>*>(&field)) {
        const toml::array* array = node.as_array();
        if (!array) return invalid(where, "expected an array of strings");
        (*list)->clear();
        for (const toml::node& item : *array) {
            const auto text = item.value<std::string>();
            if (!text) return invalid(where, "expected an array of strings");
            TESSERA_RETURN_IF_ERROR(setFromText(s, where, *text, c));
        }
        return Status::ok();
    }
    if (std::holds_alternative<uint32_t*>(field) || std::holds_alternative<uint64_t*>(field)) {
        const auto v = node.value<int64_t>();
        if (!v || !node.is_integer()) return invalid(where, "expected an integer");
        if (*v < 0) return invalid(where, "expected a non-negative integer");
        return setUnsigned(s, where, static_cast<uint64_t>(*v), field);
    }
    if (std::holds_alternative<bool*>(field)) {
        if (!node.is_boolean()) return invalid(where, "expected true or false");
        return setFromText(s, where, *node.value<bool>() ? "true" : "false", c);
    }
    const auto text = node.value<std::string>();
    if (!text || !node.is_string()) return invalid(where, "expected a string");
    return setFromText(s, where, *text, c);
}

Status applyTable(const toml::table& table, const std::string& prefix, std::string_view origin,
                  DaemonConfig& config) {
    for (const auto& [name, node] : table) {
        const std::string key = prefix + std::string(name.str());
        const std::string where =
            std::string(origin) + ":" + std::to_string(node.source().begin.line) + ": " + key;
        if (const toml::table* sub = node.as_table()) {
            TESSERA_RETURN_IF_ERROR(applyTable(*sub, key + ".", origin, config));
            continue;
        }
        const Setting* s = findSetting(key);
        if (!s) return invalid(where, "unknown setting");
        TESSERA_RETURN_IF_ERROR(setFromToml(*s, where, node, config));
    }
    return Status::ok();
}

Result<std::string> readFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return Status(ErrorCode::kIo, "cannot read config file " + path);
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) return Status(ErrorCode::kIo, "cannot read config file " + path);
    return text.str();
}

} // namespace

std::string_view defaultConfigText() { return kDefaultConfigToml; }

Status applyToml(std::string_view text, std::string_view origin, DaemonConfig& config) {
    try {
        const toml::table table = toml::parse(text, origin);
        return applyTable(table, "", origin, config);
    } catch (const toml::parse_error& e) {
        return {ErrorCode::kParse, std::string(origin) + ":" +
                                       std::to_string(e.source().begin.line) + ": " +
                                       std::string(e.description())};
    } catch (const std::exception& e) {
        return {ErrorCode::kInternal, std::string(origin) + ": " + e.what()};
    }
}

Result<CommandLine> loadConfig(std::span<const std::string> args, std::string& out,
                               DaemonConfig& config) {
    CommandLine cl;
    CLI::App app("tesserad: the Tessera rendering daemon", "tesserad");
    app.set_version_flag("--version", std::string("tesserad ") + TESSERA_VERSION);
    app.add_option("--config", cl.configFile,
                   "TOML configuration file (over the embedded defaults)");
    app.add_flag("--check-config", cl.checkConfig, "print the effective configuration and exit");
    std::map<std::string, std::vector<std::string>> flagValues;
    for (const Setting& s : kSettings) {
        const std::string names = flagName(s.key) + (s.alias ? std::string(",") + s.alias : "");
        auto* option = app.add_option(names, flagValues[s.key], std::string("config key ") + s.key);
        if (std::string_view(s.key) != "listen") option->expected(1);
    }
    try {
        std::vector<std::string> reversed(args.rbegin(), args.rend() - (args.empty() ? 0 : 1));
        app.parse(reversed);
    } catch (const CLI::ParseError& e) {
        std::ostringstream text, ignored;
        const int code = app.exit(e, text, ignored);
        out = text.str();
        if (code != 0) return Status(ErrorCode::kInvalidArgument, e.what());
        cl.exitNow = true;
        return cl;
    }
    config = DaemonConfig{};
    TESSERA_RETURN_IF_ERROR(applyToml(defaultConfigText(), "<embedded default>", config));
    if (!cl.configFile.empty()) {
        auto text = readFile(cl.configFile);
        if (!text) return text.status();
        TESSERA_RETURN_IF_ERROR(applyToml(text.value(), cl.configFile, config));
    }
    for (const Setting& s : kSettings) {
        const auto& values = flagValues[s.key];
        if (values.empty()) continue;
        if (std::string_view(s.key) == "listen") config.listen.clear();
        for (const std::string& v : values)
            TESSERA_RETURN_IF_ERROR(setFromText(s, flagName(s.key), v, config));
    }
    TESSERA_RETURN_IF_ERROR(validateConfig(config));
    return cl;
}

} // namespace tessera::server
