// tessera-gpu-check: what tests/bench/gpu-check.sh runs on a GPU machine, from JSON display lists
// only (no importer, no image files: the device build has neither MuPDF nor OpenImageIO).
//
//   tessera-gpu-check bench --list F.json --width W --height H [--iterations N] [--samples S]
//                           [--color rgb|cmyk] [--device auto|hardware|software] [--tile T]
//                           [--threads N]
//       one JSON line per backend (gpu, then cpu): median, spread (median absolute deviation),
//       min and max ms per frame after one warm-up render.
//   tessera-gpu-check compare --manifest FILE [--device D] [--samples S]
//       FILE: lines "id<TAB>list.json<TAB>width<TAB>height"; each list rendered fitted into
//       width × height on the GPU and the CPU and compared outside edge pixels (gpu_compare.h,
//       2/255, 0.5%); cases either backend does not draw are excluded. Exit 1 on a difference.
#include "gpu_compare.h"
#include "tessera/bench/timing_stats.h"
#include "tessera/dl/json.h"
#include "tessera/render/backends.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace tessera {
namespace {

using Args = std::map<std::string, std::string>;

Result<Args> parseArgs(int argc, char** argv, int first) {
    Args args;
    for (int i = first; i < argc; i += 2) {
        const std::string flag = argv[i];
        if (flag.rfind("--", 0) != 0 || i + 1 >= argc)
            return Status(ErrorCode::kInvalidArgument, "expected --flag VALUE, got '" + flag + "'");
        args[flag.substr(2)] = argv[i + 1];
    }
    return args;
}

std::string get(const Args& args, const std::string& key, const std::string& fallback) {
    auto it = args.find(key);
    return it == args.end() ? fallback : it->second;
}

uint32_t number(const Args& args, const std::string& key, uint32_t fallback) {
    auto it = args.find(key);
    return it == args.end() ? fallback : uint32_t(std::stoul(it->second));
}

Result<dl::DisplayList> loadList(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return Status(ErrorCode::kIo, "cannot open '" + path + "'");
    std::stringstream text;
    text << in.rdbuf();
    return dl::readJson(text.str());
}

Result<std::unique_ptr<render::Renderer>> makeRenderer(render::BackendKind kind, const Args& args) {
    render::RendererConfig config;
    config.threads = number(args, "threads", 0);
    config.gpu.samples = number(args, "samples", 8);
    auto device = gpu::parseDevicePreference(get(args, "device", "hardware"));
    if (!device) return device.status();
    config.gpu.device = *device;
    return render::createRenderer(kind, config);
}

struct Frame {
    render::PixelFormat format = render::PixelFormat::kRgba8Premultiplied;
    uint32_t width = 0, height = 0;
    size_t bytes() const { return size_t(width) * height * (render::isNChannel(format) ? 5u : 4u); }
    render::RenderTarget target(std::vector<uint8_t>& pixels) const {
        pixels.resize(bytes());
        return {format, width, height, bytes() / height, pixels.data(), {}};
    }
};

render::RenderOptions optionsFor(const dl::DisplayList& list, const Frame& f, uint32_t tile) {
    render::RenderOptions options;
    options.width = f.width;
    options.height = f.height;
    options.pageToDevice = render::fitPageTransform(list.page(), f.width, f.height);
    options.tileSize = tile;
    return options;
}

int runBench(const Args& args) {
    auto list = loadList(get(args, "list", ""));
    if (!list) return std::fprintf(stderr, "%s\n", list.status().toString().c_str()), 2;
    Frame f;
    f.width = number(args, "width", 1920);
    f.height = number(args, "height", 1080);
    const std::string color = get(args, "color", "rgb");
    if (color == "cmyk") f.format = render::PixelFormat::kNChannel8;
    const uint32_t iterations = std::max(1u, number(args, "iterations", 10));
    for (render::BackendKind kind : {render::BackendKind::kGpu, render::BackendKind::kCpu}) {
        auto renderer = makeRenderer(kind, args);
        if (!renderer) {
            std::printf("{\"backend\":\"%s\",\"error\":\"%s\"}\n", render::backendKindName(kind),
                        renderer.status().message().c_str());
            continue;
        }
        std::vector<uint8_t> pixels;
        const render::RenderTarget target = f.target(pixels);
        render::RenderOptions options = optionsFor(*list, f, number(args, "tile", 1024));
        options.threads = number(args, "threads", 0);
        std::vector<double> ms;
        Status status;
        for (uint32_t i = 0; i <= iterations && status.isOk(); ++i) {
            const auto start = std::chrono::steady_clock::now();
            status = (*renderer)->render(*list, target, options);
            const double elapsed =
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                    .count();
            if (i > 0) ms.push_back(elapsed); // the first render warms up
        }
        if (!status.isOk()) {
            std::printf("{\"backend\":\"%s\",\"error\":\"%s\"}\n", (*renderer)->name(),
                        status.message().c_str());
            continue;
        }
        const bench::TimingStats stats = bench::summarize(ms);
        std::string device;
        for (const auto& [key, value] : (*renderer)->report().info) {
            if (key == "renderer") device = value + device;
            if (key == "samples") device += " (" + value + "x MSAA)";
        }
        std::printf("{\"scene\":\"%s\",\"backend\":\"%s\",\"device\":\"%s\",\"color\":\"%s\","
                    "\"width\":%u,\"height\":%u,\"iterations\":%u,\"median_ms\":%.3f,"
                    "\"mad_ms\":%.3f,\"min_ms\":%.3f,\"max_ms\":%.3f}\n",
                    get(args, "list", "").c_str(), (*renderer)->name(), device.c_str(),
                    color.c_str(), f.width, f.height, iterations, stats.median, stats.mad,
                    stats.min, stats.max);
    }
    return 0;
}

int runCompare(const Args& args) {
    std::ifstream manifest(get(args, "manifest", ""));
    if (!manifest) return std::fprintf(stderr, "cannot open the manifest\n"), 2;
    auto gpuRenderer = makeRenderer(render::BackendKind::kGpu, args);
    if (!gpuRenderer)
        return std::fprintf(stderr, "gpu: %s\n", gpuRenderer.status().toString().c_str()), 2;
    auto cpuRenderer = makeRenderer(render::BackendKind::kCpu, args);
    if (!cpuRenderer) return 2;
    uint32_t passed = 0, failed = 0, excluded = 0;
    std::string line;
    while (std::getline(manifest, line)) {
        std::istringstream fields(line);
        std::string id, path;
        Frame f;
        if (!std::getline(fields, id, '\t') || !std::getline(fields, path, '\t') ||
            !(fields >> f.width >> f.height))
            continue;
        auto list = loadList(path);
        if (!list) {
            ++excluded;
            continue;
        }
        render::RenderOptions options = optionsFor(*list, f, 256);
        std::vector<uint8_t> gpu, cpu;
        const Status g = (*gpuRenderer)->render(*list, f.target(gpu), options);
        const Status c = (*cpuRenderer)->render(*list, f.target(cpu), options);
        if (g.code() == ErrorCode::kUnsupported || !c.isOk()) {
            ++excluded;
            continue;
        }
        if (!g.isOk()) {
            ++failed;
            std::printf("FAIL %s: gpu: %s\n", id.c_str(), g.toString().c_str());
            continue;
        }
        const std::vector<render::RenderOptions> probeOptions = testing::edgeProbeOptions(options);
        std::vector<std::vector<uint8_t>> probes(probeOptions.size());
        std::vector<const uint8_t*> probePixels;
        for (size_t i = 0; i < probes.size(); ++i) {
            (void)(*cpuRenderer)->render(*list, f.target(probes[i]), probeOptions[i]);
            probePixels.push_back(probes[i].data());
        }
        const testing::GpuCpuDiff d =
            testing::compareGpuCpu(gpu.data(), cpu.data(), probePixels, f.width, f.height, 4, 1, 2);
        if (d.passes(2, 0.005)) {
            ++passed;
        } else {
            ++failed;
            std::printf("FAIL %s: %s\n", id.c_str(), d.describe().c_str());
        }
    }
    std::printf("%u passed, %u failed, %u excluded (not drawn by a backend, or unreadable)\n",
                passed, failed, excluded);
    return failed == 0 ? 0 : 1;
}

} // namespace
} // namespace tessera

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: tessera-gpu-check bench|compare --flag VALUE ...\n");
        return 2;
    }
    auto args = tessera::parseArgs(argc, argv, 2);
    if (!args) return std::fprintf(stderr, "%s\n", args.status().toString().c_str()), 2;
    const std::string mode = argv[1];
    if (mode == "bench") return tessera::runBench(*args);
    if (mode == "compare") return tessera::runCompare(*args);
    std::fprintf(stderr, "unknown mode '%s' (bench or compare)\n", mode.c_str());
    return 2;
}
