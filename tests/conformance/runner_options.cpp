#include "runner_options.h"

#include <charconv>

namespace tessera::conformance {
namespace {

Status usageError(const std::string& what) { return {ErrorCode::kInvalidArgument, what}; }

Status parseJobs(const std::string& text, uint32_t& jobs) {
    auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), jobs);
    if (ec != std::errc() || ptr != text.data() + text.size() || jobs == 0 || jobs > 64)
        return usageError("--jobs wants 1..64, got '" + text + "'");
    return Status::ok();
}

/// Applies one flag that takes a value.
Status applyValue(const std::string& flag, const std::string& value, RunConfig& config) {
    if (flag == "--corpus") {
        config.corpusDir = value;
    } else if (flag == "--suite") {
        auto suite = parseSuite(value);
        if (!suite) return suite.status();
        config.suite = *suite;
    } else if (flag == "--tolerances") {
        config.tolerancesPath = value;
    } else if (flag == "--known-failures") {
        config.knownFailuresPath = value;
    } else if (flag == "--out") {
        config.outDir = value;
    } else if (flag == "--reference-cache") {
        config.referenceCacheDir = value;
    } else if (flag == "--json") {
        config.jsonPath = value;
    } else if (flag == "--backend") {
        auto kind = render::parseBackendKind(value);
        if (!kind) return kind.status();
        config.backend = *kind;
    } else if (flag == "--against") {
        if (value != "cpu" && value != "expected")
            return usageError("--against wants cpu or expected, got '" + value + "'");
        config.against = value == "cpu" ? render::BackendKind::kCpu : render::BackendKind::kNull;
    } else if (flag == "--jobs") {
        return parseJobs(value, config.jobs);
    } else if (flag == "--include-from") {
        auto patterns = readIncludeFile(value);
        if (!patterns) return patterns.status();
        config.includes.insert(config.includes.end(), patterns->begin(), patterns->end());
    } else {
        return usageError("unknown option '" + flag + "'");
    }
    return Status::ok();
}

} // namespace

const char* runnerUsage() {
    return "usage: tessera-conformance [--corpus DIR] --suite resvg|pdfium|pdfjs|pdf-differences\n"
           "         [--include GLOB...] [--include-from FILE] [--tolerances FILE]\n"
           "         [--known-failures FILE] [--out DIR] [--reference-cache DIR]\n"
           "         [--backend cpu|gpu] [--against expected|cpu [--nchannel]] [--json FILE]\n"
           "         [--jobs N] [--strict] [--verbose]\n";
}

Result<RunConfig> parseRunnerOptions(const std::vector<std::string>& args) {
    RunConfig config;
    // Defaults baked in at build time: the corpus cache variable and this folder's table.
    config.corpusDir = TESSERA_CONFORMANCE_DEFAULT_CORPUS;
    config.tolerancesPath = TESSERA_CONFORMANCE_DEFAULT_TOLERANCES;
    bool haveSuite = false;
    for (size_t i = 0; i < args.size(); ++i) {
        const std::string& flag = args[i];
        if (flag == "--strict") {
            config.strict = true;
        } else if (flag == "--verbose") {
            config.verbose = true;
        } else if (flag == "--nchannel") {
            config.nchannel = true;
        } else if (flag == "--include") {
            size_t first = i + 1;
            while (i + 1 < args.size() && !args[i + 1].starts_with("--"))
                config.includes.push_back(args[++i]);
            if (i + 1 == first) return usageError("--include wants at least one glob");
        } else if (i + 1 < args.size()) {
            haveSuite = haveSuite || flag == "--suite";
            TESSERA_RETURN_IF_ERROR(applyValue(flag, args[++i], config));
        } else {
            return usageError("option '" + flag + "' is unknown or lacks its value");
        }
    }
    if (!haveSuite) return usageError("--suite is required");
    if (judgedByReferences(config.suite) && config.against != render::BackendKind::kNull)
        return usageError("--against cpu takes its size from an expected image: " +
                          std::string(suiteName(config.suite)) + " has none");
    if (config.nchannel && config.against == render::BackendKind::kNull)
        return usageError("--nchannel compares with --against cpu: the corpus images are RGB");
    return config;
}

} // namespace tessera::conformance
