// CLI11 throws for parse results; every throw is caught here and becomes a Status.

#include "tessera/load/load_options.h"

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <sstream>

namespace tessera::load {
namespace {

Status badMix(const std::string& text, const std::string& why) {
    return {ErrorCode::kInvalidArgument, "--mix '" + text + "': " + why};
}

Result<double> parseWeight(const std::string& text, const std::string& value) {
    double weight = 0;
    auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), weight);
    if (ec != std::errc() || end != value.data() + value.size() || !std::isfinite(weight) ||
        weight < 0)
        return badMix(text, "'" + value + "' is not a non-negative number");
    return weight;
}

/// Fills in a class left out with the rest of 1, then normalises.
Result<ClassMix> completeMix(const std::string& text, std::optional<double> interactive,
                             std::optional<double> batch) {
    if (!interactive) interactive = std::max(0.0, 1.0 - *batch);
    if (!batch) batch = std::max(0.0, 1.0 - *interactive);
    const double sum = *interactive + *batch;
    if (!(sum > 0)) return badMix(text, "weights sum to 0");
    return ClassMix{*interactive / sum, *batch / sum};
}

Status checkOptions(const LoadOptions& o) {
    auto usage = [](const std::string& m) { return Status(ErrorCode::kInvalidArgument, m); };
    if (o.concurrency == 0) return usage("--concurrency must be at least 1");
    if (!(o.durationS > 0)) return usage("--duration must be positive");
    if (!(o.rate >= 0) || !std::isfinite(o.rate)) return usage("--rate must be >= 0");
    if ((o.width == 0) != (o.height == 0))
        return usage("give both --width and --height, or neither");
    if (o.tileSize < 16 || o.tileSize > 4096) return usage("--tile must be in 16..4096");
    return Status::ok();
}

void addOptions(CLI::App& app, LoadOptions& o, std::string& mix, std::string& arrivals) {
    app.add_option("--server", o.server, "tesserad address: unix:PATH or tcp:HOST:PORT")
        ->required();
    app.add_option("--scene", o.scenes, "display list (.json) or document; repeatable")
        ->required()
        ->expected(1, -1);
    app.add_option("--concurrency", o.concurrency, "connections (closed loop: jobs in flight)")
        ->capture_default_str();
    app.add_option("--duration", o.durationS, "seconds to submit for")->capture_default_str();
    app.add_option("--rate", o.rate, "open loop: jobs/s overall (0 = closed loop)")
        ->capture_default_str();
    app.add_option("--arrivals", arrivals, "open loop spacing: poisson or fixed")
        ->check(CLI::IsMember({"poisson", "fixed"}))
        ->capture_default_str();
    app.add_option("--mix", mix, "class fractions, e.g. interactive=0.8,batch=0.2")
        ->capture_default_str();
    app.add_option("--width", o.width, "output width, pixels (with --height)");
    app.add_option("--height", o.height, "output height, pixels (with --width)");
    app.add_option("--tile", o.tileSize, "tile side, pixels")->capture_default_str();
    app.add_option("--token", o.token, "shared secret for the hello");
    app.add_option("--json", o.jsonPath, "write the JSON report here");
}

} // namespace

Result<ClassMix> parseMix(const std::string& text) {
    std::optional<double> interactive, batch;
    std::stringstream parts(text);
    std::string part;
    while (std::getline(parts, part, ',')) {
        const size_t equals = part.find('=');
        if (equals == std::string::npos) return badMix(text, "'" + part + "' is not CLASS=WEIGHT");
        const std::string name = part.substr(0, equals);
        auto weight = parseWeight(text, part.substr(equals + 1));
        if (!weight) return weight.status();
        std::optional<double>* slot = name == "interactive" ? &interactive
                                      : name == "batch"     ? &batch
                                                            : nullptr;
        if (!slot) return badMix(text, "unknown class '" + name + "' (interactive, batch)");
        if (slot->has_value()) return badMix(text, "class '" + name + "' given twice");
        *slot = *weight;
    }
    if (!interactive && !batch) return badMix(text, "no class given");
    return completeMix(text, interactive, batch);
}

Result<std::optional<LoadOptions>> parseLoadCommandLine(std::span<const std::string> args,
                                                        std::ostream& out) {
    try {
        CLI::App app{"tessera-load: drives a tesserad with render jobs and reports latency",
                     "tessera-load"};
        LoadOptions options;
        std::string mix = "interactive=1", arrivals = "poisson";
        addOptions(app, options, mix, arrivals);
        std::vector<std::string> reversed(args.rbegin(), args.rend());
        if (!reversed.empty()) reversed.pop_back();
        try {
            app.parse(reversed);
        } catch (const CLI::ParseError& e) {
            if (e.get_exit_code() != 0)
                return Status(ErrorCode::kInvalidArgument, std::string(e.what()));
            std::ostringstream ignored;
            (void)app.exit(e, out, ignored);
            return std::optional<LoadOptions>{};
        }
        auto parsedMix = parseMix(mix);
        if (!parsedMix) return parsedMix.status();
        options.mix = *parsedMix;
        options.arrivals = arrivals == "fixed" ? Arrivals::kFixed : Arrivals::kPoisson;
        TESSERA_RETURN_IF_ERROR(checkOptions(options));
        return std::optional<LoadOptions>{std::move(options)};
    } catch (const std::exception& e) {
        return Status(ErrorCode::kInternal, std::string("command line: ") + e.what());
    }
}

} // namespace tessera::load
