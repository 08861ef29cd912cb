// tessera-imgdiff A.png B.png [--over-white] [--threshold N] [--diff OUT.png] [--json]
//
// Prints how far apart two images are (tessera::test::compare): the mean |Δ| over all channels in
// 1/255 units, the largest channel delta, and the fraction of pixels whose largest channel delta
// exceeds the threshold (default 32). Exit status: 0 when compared, 2 on bad usage, 1 on any
// other error (unreadable file, sizes differ). It judges nothing: callers apply their limits.

#include "image_compare.h"

#include "tessera/imageio/image_io.h"

#include <charconv>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>

namespace {

struct DiffArgs {
    std::string pathA, pathB, diffPath;
    uint32_t threshold = 32;
    bool overWhite = false;
    bool json = false;
};

std::optional<uint32_t> parseThreshold(const char* text) {
    uint32_t value = 0;
    const char* end = text + std::strlen(text);
    auto [ptr, ec] = std::from_chars(text, end, value);
    if (ec != std::errc() || ptr != end || value > 255) return std::nullopt;
    return value;
}

std::optional<DiffArgs> parseArgs(int argc, char** argv) {
    DiffArgs args;
    int positional = 0;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--over-white") {
            args.overWhite = true;
        } else if (arg == "--json") {
            args.json = true;
        } else if (arg == "--threshold" && i + 1 < argc) {
            auto value = parseThreshold(argv[++i]);
            if (!value) return std::nullopt;
            args.threshold = *value;
        } else if (arg == "--diff" && i + 1 < argc) {
            args.diffPath = argv[++i];
        } else if (!arg.starts_with("--") && positional < 2) {
            (positional++ == 0 ? args.pathA : args.pathB) = arg;
        } else {
            return std::nullopt;
        }
    }
    if (positional != 2) return std::nullopt;
    return args;
}

void printStats(const tessera::test::DiffStats& s, const DiffArgs& args) {
    if (args.json) {
        std::printf("{\"mean_abs\": %.6f, \"max_delta\": %u, \"pixels_over\": %llu, "
                    "\"pixels\": %llu, \"fraction_over\": %.8f, \"threshold\": %u, "
                    "\"over_white\": %s}\n",
                    s.meanAbs, s.maxDelta, (unsigned long long)s.pixelsOver,
                    (unsigned long long)s.pixels, s.fractionOver(), args.threshold,
                    args.overWhite ? "true" : "false");
        return;
    }
    std::printf("mean_abs=%.4f max_delta=%u fraction_over=%.6f pixels_over=%llu pixels=%llu "
                "threshold=%u\n",
                s.meanAbs, s.maxDelta, s.fractionOver(), (unsigned long long)s.pixelsOver,
                (unsigned long long)s.pixels, args.threshold);
}

int fail(const std::string& message) {
    std::fprintf(stderr, "tessera-imgdiff: %s\n", message.c_str());
    return 1;
}

} // namespace

int main(int argc, char** argv) {
    const auto args = parseArgs(argc, argv);
    if (!args) {
        std::fprintf(stderr, "usage: tessera-imgdiff A.png B.png [--over-white] [--threshold N]"
                             " [--diff OUT.png] [--json]\n");
        return 2;
    }
    auto a = tessera::imageio::readImage(args->pathA);
    if (!a) return fail(a.status().toString());
    auto b = tessera::imageio::readImage(args->pathB);
    if (!b) return fail(b.status().toString());
    if (a->width() != b->width() || a->height() != b->height())
        return fail("sizes differ: " + std::to_string(a->width()) + "x" +
                    std::to_string(a->height()) + " vs " + std::to_string(b->width()) + "x" +
                    std::to_string(b->height()));
    printStats(tessera::test::compare(*a, *b, args->threshold, args->overWhite), *args);
    if (!args->diffPath.empty()) {
        const auto image = tessera::test::diffImage(*a, *b, args->threshold, args->overWhite);
        const tessera::Status written = tessera::imageio::writeImage(args->diffPath, image);
        if (!written) return fail(written.toString());
    }
    return 0;
}
