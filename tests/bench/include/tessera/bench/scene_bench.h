#pragma once
/// \file
/// `tessera-bench`: whole-scene timings of Tessera and of Cairo on the same display list.
/// A benchmark measures and prints; it asserts nothing about speed (STYLE: tests).

#include "tessera/dl/status.h"
#include "tessera/render/renderer.h"

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace tessera::bench {

/// kLibrsvg only with importOnly: librsvg's parse of an SVG (rsvg_handle_new_from_file).
enum class Engine : uint8_t { kTessera = 0, kCairo = 1, kLibrsvg = 2 };

/// One benchmark run, as given on the command line.
struct SceneBenchConfig {
    std::string scene; ///< document or .json display list
    /// More scenes (--scene given again): rendered in turn with `scene` by one renderer, a
    /// frame of each per iteration, each timed on its own; so a slow spell of the machine
    /// falls on all of them alike, and their times compare (Tessera renders only).
    std::vector<std::string> alongside;
    std::optional<uint32_t> width; ///< both unset: 1920 × 1080
    std::optional<uint32_t> height;
    uint32_t threads = 0;     ///< 0 = one per hardware thread (Cairo: always 1)
    uint32_t iterations = 20; ///< timed renders after one warm-up
    Engine engine = Engine::kTessera;
    render::BackendKind backend = render::BackendKind::kCpu;
    bool json = false; ///< one JSON object per run instead of a human line
    /// Tessera only: render NChannel (CMYK + `spots` + alpha, `depth` bits) instead of RGBA8.
    /// Every timed render prepares the list anew (Renderer::prepare), as the daemon does for
    /// each job; otherwise the renderer reuses the geometry of the previous identical render.
    bool prepareEach = false;
    bool cmyk = false;
    std::vector<std::string> spots;
    uint32_t depth = 8;
    /// GPU backend: MSAA samples (clamped to the device's maximum) and the device.
    uint32_t samples = 4;
    std::string gpuDevice = "auto";
    uint32_t tileSize = 256; ///< RenderOptions::tileSize
    /// Time the import (document → display list; librsvg: file → its tree) `iterations` times
    /// after one warm-up, and render nothing.
    bool importOnly = false;
};

/// The measurements of one run.
struct SceneBenchResult {
    std::string scene;   ///< file name only
    std::string engine;  ///< "tessera" or "cairo"
    std::string backend; ///< the backend's name ("cpu", "gpu"); "cpu" for Cairo's image surface
    std::string device;  ///< GPU backend: its GL_RENDERER and samples; empty otherwise
    std::string color = "rgb"; ///< "rgb", or "cmyk+N" (N spots), with "/16" at 16 bits
    uint32_t width = 0, height = 0, threads = 0, iterations = 0;
    double importMs = 0;
    bool prepareEach = false; ///< every render prepared the list anew
    bool importOnly = false;  ///< the timings are of imports, not renders
    double medianMs = 0, minMs = 0, maxMs = 0, madMs = 0;
    std::optional<uint32_t> cairoSkipped; ///< commands Cairo's replay did not draw
};

/// Parses the arguments (args[0] is the program name); nullopt when --help was answered on
/// `out`. Errors: kInvalidArgument.
Result<std::optional<SceneBenchConfig>> parseBenchArgs(std::span<const std::string> args,
                                                       std::ostream& out);

/// Imports once (timed), renders one warm-up and `iterations` timed frames.
/// Errors: those of loading, sizing, creating the renderer and rendering.
Result<SceneBenchResult> runSceneBench(const SceneBenchConfig& config);

/// runSceneBench for `scene` and every `alongside` one, interleaved: a warm-up frame of each,
/// then `iterations` rounds of one frame of each in command-line order. One result per scene,
/// in that order. Errors: as runSceneBench's; --import-only and Cairo are refused.
Result<std::vector<SceneBenchResult>> runInterleavedBench(const SceneBenchConfig& config);

/// `{"scene":...,"median_ms":...}` on one line, no newline.
std::string formatJson(const SceneBenchResult& result);
/// A one-line human summary, no newline.
std::string formatHuman(const SceneBenchResult& result);

/// Parses, runs and prints. Errors: one line `tessera-bench: error: <Code>: <message>` on
/// `err`; returns 2 for usage errors, 1 for others, 0 on success. Never throws.
int runBenchCli(std::span<const std::string> args, std::ostream& out, std::ostream& err);

} // namespace tessera::bench
