// CLI11 throws for parse results; everything is caught here so runBenchCli() never throws.

#include "tessera/bench/scene_bench.h"

#include <CLI/CLI.hpp>
#include <ostream>
#include <sstream>
#include <vector>

namespace tessera::bench {
namespace {

struct RawBenchArgs {
    uint32_t width = 0, height = 0;
    std::string engine = "tessera", backend = "cpu", color = "rgb", spots;
    std::vector<std::string> scenes;
    CLI::Option *widthOption = nullptr, *heightOption = nullptr;
};

void addOptions(CLI::App& app, SceneBenchConfig& config, RawBenchArgs& raw) {
    app.add_option("--scene", raw.scenes,
                   "document or .json display list; again: scenes rendered in turn, a frame "
                   "of each per iteration")
        ->required()
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    raw.widthOption = app.add_option("--width", raw.width, "output width (default 1920, fit)")
                          ->check(CLI::Range(1u, 1u << 16));
    raw.heightOption = app.add_option("--height", raw.height, "output height (default 1080, fit)")
                           ->check(CLI::Range(1u, 1u << 16));
    app.add_option("--threads", config.threads, "worker threads, 0 = one per hardware thread")
        ->capture_default_str();
    app.add_option("--iterations", config.iterations, "timed renders after one warm-up")
        ->check(CLI::Range(1u, 100000u))
        ->capture_default_str();
    app.add_option("--engine", raw.engine, "tessera or cairo; librsvg with --import-only")
        ->capture_default_str();
    app.add_flag("--import-only", config.importOnly,
                 "time the import (document to display list) instead of renders");
    app.add_option("--backend", raw.backend, "Tessera backend: cpu, gpu or auto")
        ->capture_default_str();
    app.add_flag("--json", config.json, "print one JSON object per run");
    app.add_flag("--prepare-each", config.prepareEach,
                 "prepare the list in every timed render, as the daemon does per job");
    app.add_option("--color", raw.color, "rgb, or cmyk (NChannel: CMYK + spots + alpha)")
        ->capture_default_str();
    app.add_option("--spots", raw.spots, "with --color cmyk: spot channels NAME,NAME,…");
    app.add_option("--depth", config.depth, "with --color cmyk: 8 or 16 bits per channel")
        ->capture_default_str();
    app.add_option("--samples", config.samples, "GPU backend: MSAA samples (1..32)")
        ->check(CLI::Range(1u, 32u))
        ->capture_default_str();
    app.add_option("--gpu-device", config.gpuDevice, "GPU backend: auto, hardware or software")
        ->capture_default_str();
    app.add_option("--tile", config.tileSize, "tile side in pixels (16..4096)")
        ->check(CLI::Range(16u, 4096u))
        ->capture_default_str();
}

Result<SceneBenchConfig> finish(SceneBenchConfig config, const RawBenchArgs& raw) {
    config.scene = raw.scenes.front();
    config.alongside.assign(raw.scenes.begin() + 1, raw.scenes.end());
    if (raw.widthOption->count() > 0) config.width = raw.width;
    if (raw.heightOption->count() > 0) config.height = raw.height;
    if (raw.engine == "cairo") {
        config.engine = Engine::kCairo;
    } else if (raw.engine == "librsvg") {
        config.engine = Engine::kLibrsvg;
        if (!config.importOnly)
            return Status(ErrorCode::kInvalidArgument, "--engine librsvg times parsing only: "
                                                       "it needs --import-only");
    } else if (raw.engine != "tessera") {
        return Status(ErrorCode::kInvalidArgument,
                      "unknown engine '" + raw.engine + "' (expected tessera, cairo or librsvg)");
    }
    if (!config.alongside.empty() && (config.importOnly || config.engine != Engine::kTessera))
        return Status(ErrorCode::kInvalidArgument,
                      "several --scene values are rendered in turn by Tessera: not with "
                      "--import-only or another --engine");
    if (config.importOnly && config.engine == Engine::kCairo)
        return Status(ErrorCode::kInvalidArgument,
                      "--import-only times Tessera's import or librsvg's parse, not Cairo");
    auto backend = render::parseBackendKind(raw.backend);
    if (!backend) return backend.status();
    config.backend = *backend;
    if (raw.color != "rgb" && raw.color != "cmyk")
        return Status(ErrorCode::kInvalidArgument,
                      "--color must be rgb or cmyk, not '" + raw.color + "'");
    config.cmyk = raw.color == "cmyk";
    if (config.depth != 8 && config.depth != 16)
        return Status(ErrorCode::kInvalidArgument, "--depth must be 8 or 16");
    if (!config.cmyk && (!raw.spots.empty() || config.depth != 8))
        return Status(ErrorCode::kInvalidArgument, "--spots and --depth need --color cmyk");
    if (config.cmyk && config.engine == Engine::kCairo)
        return Status(ErrorCode::kInvalidArgument, "Cairo renders RGB only: --color cmyk needs "
                                                   "--engine tessera");
    for (size_t start = 0; !raw.spots.empty() && start <= raw.spots.size();) {
        const size_t comma = raw.spots.find(',', start);
        const size_t end = comma == std::string::npos ? raw.spots.size() : comma;
        config.spots.push_back(raw.spots.substr(start, end - start));
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return config;
}

} // namespace

Result<std::optional<SceneBenchConfig>> parseBenchArgs(std::span<const std::string> args,
                                                       std::ostream& out) {
    try {
        CLI::App app{"tessera-bench: whole-scene render timings, Tessera or Cairo",
                     "tessera-bench"};
        SceneBenchConfig config;
        RawBenchArgs raw;
        addOptions(app, config, raw);
        std::vector<std::string> reversed(args.rbegin(), args.rend()); // CLI11 pops from the back
        if (!reversed.empty()) reversed.pop_back();
        try {
            app.parse(reversed);
        } catch (const CLI::ParseError& e) {
            if (e.get_exit_code() != 0) return Status(ErrorCode::kInvalidArgument, e.what());
            std::ostringstream ignored;
            (void)app.exit(e, out, ignored);
            return std::optional<SceneBenchConfig>{};
        }
        auto finished = finish(std::move(config), raw);
        if (!finished) return finished.status();
        return std::optional<SceneBenchConfig>{std::move(finished).value()};
    } catch (const std::exception& e) {
        return Status(ErrorCode::kInternal, std::string("command line: ") + e.what());
    }
}

int runBenchCli(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
    auto fail = [&err](const Status& status, int exitStatus) {
        err << "tessera-bench: error: " << status.toString() << '\n';
        return exitStatus;
    };
    try {
        auto parsed = parseBenchArgs(args, out);
        if (!parsed)
            return fail(parsed.status(),
                        parsed.status().code() == ErrorCode::kInvalidArgument ? 2 : 1);
        if (!parsed->has_value()) return 0;
        const SceneBenchConfig& config = **parsed;
        std::vector<SceneBenchResult> results;
        if (config.alongside.empty()) {
            auto result = runSceneBench(config);
            if (!result) return fail(result.status(), 1);
            results.push_back(std::move(result).value());
        } else {
            auto interleaved = runInterleavedBench(config);
            if (!interleaved) return fail(interleaved.status(), 1);
            results = std::move(interleaved).value();
        }
        for (const SceneBenchResult& r : results)
            out << (config.json ? formatJson(r) : formatHuman(r)) << '\n';
        return 0;
    } catch (const std::exception& e) {
        return fail(Status(ErrorCode::kInternal, e.what()), 1);
    }
}

} // namespace tessera::bench
