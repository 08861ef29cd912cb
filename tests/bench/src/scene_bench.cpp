#include "tessera/bench/scene_bench.h"

#include "tessera/bench/cairo_replay.h"
#include "tessera/bench/librsvg_parse.h"
#include "tessera/bench/timing_stats.h"
#include "tessera/cli/document_loader.h"
#include "tessera/cli/render_request.h"
#include "tessera/render/backends.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <thread>
#include <vector>

namespace tessera::bench {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

/// Times one warm-up call (not kept) and `iterations` more of `frame`, which returns a Status.
template <typename Frame>
Result<std::vector<double>> timeFrames(uint32_t iterations, Frame&& frame) {
    std::vector<double> times;
    times.reserve(iterations);
    for (uint32_t i = 0; i <= iterations; ++i) {
        const auto start = Clock::now();
        TESSERA_RETURN_IF_ERROR(frame());
        if (i > 0) times.push_back(msSince(start));
    }
    return times;
}

/// A renderer made as `config` asks; `result` takes its name and device.
Result<std::unique_ptr<render::Renderer>> makeRenderer(const SceneBenchConfig& config,
                                                       SceneBenchResult& result) {
    render::RendererConfig rendererConfig;
    rendererConfig.threads = result.threads;
    rendererConfig.gpu.samples = config.samples;
    auto device = gpu::parseDevicePreference(config.gpuDevice);
    if (!device) return device.status();
    rendererConfig.gpu.device = *device;
    auto renderer = render::createRenderer(config.backend, rendererConfig);
    if (!renderer) return renderer.status();
    result.backend = (*renderer)->name();
    for (const auto& [key, value] : (*renderer)->report().info) {
        if (key == "renderer") result.device = value + result.device;
        if (key == "samples") result.device += " (" + value + "x MSAA)";
    }
    return std::move(renderer).value();
}

/// One scene's frame: its list into its own target, as `config` asks.
class TesseraFrame {
  public:
    TesseraFrame(const dl::DisplayList& list, const cli::OutputGeometry& geometry,
                 const SceneBenchConfig& config, uint32_t threads)
        : mList(list), mConfig(config) {
        mOptions.width = geometry.width;
        mOptions.height = geometry.height;
        mOptions.pageToDevice = geometry.pageToDevice;
        mOptions.threads = threads;
        mOptions.tileSize = config.tileSize;
        if (config.cmyk)
            mNChannel =
                render::NChannelImage(geometry.width, geometry.height, config.spots, config.depth);
        else
            mImage = render::RgbaImage(geometry.width, geometry.height);
    }

    /// Without --prepare-each the list is prepared in the first (warm-up) render and kept, as
    /// the daemon's prepared cache keeps it: scenes rendered in turn do not prepare each frame.
    Status render(render::Renderer& renderer) {
        const render::RenderTarget target = mConfig.cmyk ? mNChannel.target() : mImage.target();
        if (mConfig.prepareEach || !mPreparedOnce) {
            auto prepared = renderer.prepare(mList, mOptions, render::PixelLayout::of(target));
            if (!prepared) return prepared.status();
            mPrepared = std::move(prepared).value(); // null where the backend shares nothing
            mPreparedOnce = true;
        }
        render::RenderOptions withPrepared = mOptions;
        withPrepared.prepared = mPrepared.get();
        return renderer.render(mList, target, withPrepared);
    }

  private:
    const dl::DisplayList& mList;
    const SceneBenchConfig& mConfig;
    render::RenderOptions mOptions;
    render::RgbaImage mImage;
    render::NChannelImage mNChannel;
    std::shared_ptr<const render::PreparedList> mPrepared;
    bool mPreparedOnce = false;
};

Status runCairo(const dl::DisplayList& list, const cli::OutputGeometry& geometry,
                const SceneBenchConfig& config, SceneBenchResult& result,
                std::vector<double>& times) {
    auto canvas = CairoCanvas::create(geometry.width, geometry.height);
    if (!canvas) return canvas.status();
    result.backend = "cpu";
    result.threads = 1; // Cairo's image backend renders on the calling thread
    CairoReplayStats stats;
    auto timed = timeFrames(config.iterations, [&] {
        stats = canvas->replay(list, geometry.pageToDevice);
        return Status::ok();
    });
    if (!timed) return timed.status();
    times = std::move(timed).value();
    result.cairoSkipped = stats.skippedCommands;
    return Status::ok();
}

std::string jsonEscape(const std::string& text) {
    std::string out;
    for (char c : text) {
        if (c == '"' || c == '\\') out += '\\';
        if (static_cast<unsigned char>(c) < 0x20) continue; // file names: drop control characters
        out += c;
    }
    return out;
}

/// --import-only: `iterations` timed imports (Tessera) or parses (librsvg) after a warm-up.
Status runImports(const SceneBenchConfig& config, std::vector<double>& times) {
    auto timed = timeFrames(config.iterations, [&]() -> Status {
        if (config.engine == Engine::kLibrsvg) return parseWithLibrsvg(config.scene);
        auto document = cli::loadDocument(config.scene, 1);
        return document ? Status::ok() : document.status();
    });
    if (!timed) return timed.status();
    times = std::move(timed).value();
    return Status::ok();
}

} // namespace

namespace {

/// What every result of `config` shares: its engine, color, iterations and threads.
SceneBenchResult resultFor(const SceneBenchConfig& config, const std::string& scene) {
    SceneBenchResult result;
    result.scene = std::filesystem::path(scene).filename().string();
    result.engine = config.engine == Engine::kCairo     ? "cairo"
                    : config.engine == Engine::kLibrsvg ? "librsvg"
                                                        : "tessera";
    if (config.cmyk)
        result.color =
            "cmyk+" + std::to_string(config.spots.size()) + (config.depth == 16 ? "/16" : "");
    result.iterations = config.iterations;
    result.prepareEach = config.prepareEach && config.engine == Engine::kTessera;
    result.threads =
        config.threads > 0 ? config.threads : std::max(1u, std::thread::hardware_concurrency());
    return result;
}

/// A loaded scene and the output size its page takes.
struct LoadedScene {
    cli::LoadedDocument document;
    cli::OutputGeometry geometry;
};

/// Loads `scene` (timed into result.importMs) and sizes it as `config` asks.
Result<LoadedScene> loadScene(const SceneBenchConfig& config, const std::string& scene,
                              SceneBenchResult& result) {
    const auto importStart = Clock::now();
    auto document = cli::loadDocument(scene, 1);
    if (!document) return document.status();
    result.importMs = msSince(importStart);
    const bool defaultSize = !config.width && !config.height;
    auto geometry =
        cli::computeOutputGeometry(document->list.page(), defaultSize ? 1920u : config.width,
                                   defaultSize ? 1080u : config.height, std::nullopt);
    if (!geometry) return geometry.status();
    result.width = geometry->width;
    result.height = geometry->height;
    return LoadedScene{std::move(document).value(), *geometry};
}

void keepStats(std::span<const double> times, SceneBenchResult& result) {
    const TimingStats stats = summarize(times);
    result.medianMs = stats.median;
    result.minMs = stats.min;
    result.maxMs = stats.max;
    result.madMs = stats.mad;
}

/// Tessera renders of `scenes` in turn by one renderer: a warm-up frame of each, then
/// `iterations` rounds of one frame of each; a result per scene, in order.
Result<std::vector<SceneBenchResult>> benchTessera(const SceneBenchConfig& config,
                                                   const std::vector<std::string>& scenes) {
    std::vector<SceneBenchResult> results;
    std::vector<LoadedScene> loaded;
    for (const std::string& scene : scenes) {
        results.push_back(resultFor(config, scene));
        auto one = loadScene(config, scene, results.back());
        if (!one) return one.status();
        loaded.push_back(std::move(one).value());
    }
    auto renderer = makeRenderer(config, results.front());
    if (!renderer) return renderer.status();
    std::vector<TesseraFrame> frames;
    for (size_t i = 0; i < scenes.size(); ++i) {
        results[i].backend = results.front().backend;
        results[i].device = results.front().device;
        frames.emplace_back(loaded[i].document.list, loaded[i].geometry, config,
                            results[i].threads);
    }
    std::vector<std::vector<double>> times(scenes.size());
    for (uint32_t round = 0; round <= config.iterations; ++round)
        for (size_t i = 0; i < frames.size(); ++i) {
            const auto start = Clock::now();
            TESSERA_RETURN_IF_ERROR(frames[i].render(**renderer));
            if (round > 0) times[i].push_back(msSince(start));
        }
    for (size_t i = 0; i < scenes.size(); ++i)
        keepStats(times[i], results[i]);
    return results;
}

} // namespace

Result<SceneBenchResult> runSceneBench(const SceneBenchConfig& config) {
    if (config.engine == Engine::kTessera && !config.importOnly) {
        auto results = benchTessera(config, {config.scene});
        if (!results) return results.status();
        return std::move(results->front());
    }
    SceneBenchResult result = resultFor(config, config.scene);
    std::vector<double> times;
    if (config.importOnly) {
        result.importOnly = true;
        result.backend = "none";
        result.threads = 1;
        TESSERA_RETURN_IF_ERROR(runImports(config, times));
        keepStats(times, result);
        result.importMs = result.medianMs;
        return result;
    }
    auto scene = loadScene(config, config.scene, result);
    if (!scene) return scene.status();
    TESSERA_RETURN_IF_ERROR(runCairo(scene->document.list, scene->geometry, config, result, times));
    keepStats(times, result);
    return result;
}

Result<std::vector<SceneBenchResult>> runInterleavedBench(const SceneBenchConfig& config) {
    if (config.importOnly || config.engine != Engine::kTessera)
        return Status(ErrorCode::kInvalidArgument,
                      "interleaved scenes are Tessera renders: no --import-only, no Cairo");
    std::vector<std::string> scenes = {config.scene};
    scenes.insert(scenes.end(), config.alongside.begin(), config.alongside.end());
    return benchTessera(config, scenes);
}

std::string formatJson(const SceneBenchResult& r) {
    char numbers[320];
    std::snprintf(numbers, sizeof numbers,
                  "\"width\":%u,\"height\":%u,\"threads\":%u,\"iterations\":%u,\"import_ms\":%.3f,"
                  "\"median_ms\":%.3f,\"min_ms\":%.3f,\"max_ms\":%.3f,\"mad_ms\":%.3f",
                  r.width, r.height, r.threads, r.iterations, r.importMs, r.medianMs, r.minMs,
                  r.maxMs, r.madMs);
    std::string json = "{\"scene\":\"" + jsonEscape(r.scene) + "\",\"engine\":\"" + r.engine +
                       "\",\"backend\":\"" + r.backend + "\",\"color\":\"" + r.color + "\"," +
                       numbers;
    if (r.prepareEach) json += ",\"prepare_each\":true";
    if (r.importOnly) json += ",\"import_only\":true";
    if (!r.device.empty()) json += ",\"device\":\"" + jsonEscape(r.device) + "\"";
    if (r.cairoSkipped) json += ",\"cairo_skipped\":" + std::to_string(*r.cairoSkipped);
    return json + "}";
}

std::string formatHuman(const SceneBenchResult& r) {
    char line[400];
    std::snprintf(line, sizeof line,
                  "%s  %s/%s %s  %ux%u  %uT: median %.2f ms (min %.2f, max %.2f, mad %.2f) over %u,"
                  " import %.1f ms",
                  r.scene.c_str(), r.engine.c_str(), r.backend.c_str(), r.color.c_str(), r.width,
                  r.height, r.threads, r.medianMs, r.minMs, r.maxMs, r.madMs, r.iterations,
                  r.importMs);
    std::string text = line;
    if (r.importOnly) {
        std::snprintf(line, sizeof line,
                      "%s  %s import: median %.2f ms (min %.2f, max %.2f, mad %.2f) over %u",
                      r.scene.c_str(), r.engine.c_str(), r.medianMs, r.minMs, r.maxMs, r.madMs,
                      r.iterations);
        return line;
    }
    if (r.prepareEach) text += ", prepared each render";
    if (!r.device.empty()) text += ", on " + r.device;
    if (r.cairoSkipped) text += ", cairo skipped " + std::to_string(*r.cairoSkipped) + " commands";
    return text;
}

} // namespace tessera::bench
