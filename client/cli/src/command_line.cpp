// CLI11 throws for parse results (errors, --help, --version): every throw is caught here and
// turned into a Status or an exit status, so nothing escapes runCli().

#include "tessera/cli/command_line.h"

#include "tessera/cli/render_command.h"
#include "tessera/gpu/gpu_renderer.h"

#include <CLI/CLI.hpp>
#include <ostream>
#include <sstream>
#include <vector>

#ifndef TESSERA_VERSION
#define TESSERA_VERSION "unknown"
#endif

namespace tessera::cli {
namespace {

/// Raw values of the `render` options; optional ones are kept only when given.
struct RenderOptionValues {
    uint32_t width = 0, height = 0;
    float dpi = 0;
    std::string backend = "auto";
    std::string priority = "interactive";
    std::string color = "rgb";
    std::string spots;
    CLI::Option *widthOption = nullptr, *heightOption = nullptr, *dpiOption = nullptr;
};

void addRenderOptions(CLI::App& command, RenderRequest& request, RenderOptionValues& values) {
    command
        .add_option("INPUT", request.input,
                    "display list (.json) or document (.pdf, .svg, ...) to render")
        ->required();
    command.add_option("-o,--output", request.output,
                       "image file to write (.png, .tif, .jpg, ...)");
    values.widthOption = command.add_option("--width", values.width,
                                            "output width in pixels; the page is fitted, centred");
    values.heightOption = command.add_option(
        "--height", values.height, "output height in pixels; the page is fitted, centred");
    values.dpiOption = command.add_option("--dpi", values.dpi,
                                          "resolution, page units being 1/72 inch (default 72)");
    command.add_option("--page", request.page, "page to render, from 1")->capture_default_str();
    command.add_option("--backend", values.backend, "auto, cpu or gpu")->capture_default_str();
    command.add_option("--threads", request.threads, "worker threads, 0 = one per hardware thread")
        ->capture_default_str();
    command.add_option("--tile", request.tileSize, "tile side in pixels (16..4096)")
        ->capture_default_str();
    command
        .add_option("--samples", request.samples,
                    "with the gpu backend: MSAA samples per pixel (1..32, clamped to the device)")
        ->check(CLI::Range(1u, 32u))
        ->capture_default_str();
    command
        .add_option("--gpu-device", request.gpuDevice,
                    "with the gpu backend: auto (hardware, else llvmpipe), hardware or software")
        ->capture_default_str();
    command.add_option("--dump-json", request.dumpJson, "also write the display list as JSON");
    command.add_option("--server", request.server,
                       "render on a tesserad at unix:PATH or tcp:HOST:PORT instead of in-process");
    command.add_option("--token", request.token, "shared secret for --server");
    command.add_option("--priority", values.priority, "interactive or batch (with --server)")
        ->capture_default_str();
    command.add_option("--color", values.color, "rgb, or cmyk: CMYK + spots (NChannel) output")
        ->capture_default_str();
    command.add_option("--spots", values.spots,
                       "with --color cmyk: spot channels NAME,NAME,… or 'all' (every spot used)");
    command.add_option("--depth", request.depth, "with --color cmyk: 8 or 16 bits per channel")
        ->capture_default_str();
    command.add_option("--profile", request.profile,
                       "with --color cmyk: CMYK output ICC profile (default: Ghostscript's "
                       "default_cmyk.icc)");
    command.add_option("--display-space", request.displaySpace,
                       "RGB output's display color space: sRGB (default), 'Linear sRGB', "
                       "'Display P3', 'Rec.709' (OpenColorIO; TESSERA_OCIO_CONFIG replaces the "
                       "built-in config)");
    command.add_option("--separations", request.separations,
                       "with --color cmyk: write PREFIX(Cyan).tif … PREFIX(Spot).tif, one gray "
                       "TIFF per ink as gs -sDEVICE=tiffsep does");
}

/// "A,B,C" → {"A", "B", "C"}; spot names may hold spaces, not commas.
std::vector<std::string> splitList(const std::string& text) {
    std::vector<std::string> out;
    size_t start = 0;
    while (start <= text.size()) {
        const size_t comma = text.find(',', start);
        const size_t end = comma == std::string::npos ? text.size() : comma;
        out.push_back(text.substr(start, end - start));
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return out;
}

Result<RenderRequest> finishRequest(RenderRequest request, const RenderOptionValues& values) {
    if (values.widthOption->count() > 0) request.width = values.width;
    if (values.heightOption->count() > 0) request.height = values.height;
    if (values.dpiOption->count() > 0) request.dpi = values.dpi;
    auto backend = render::parseBackendKind(values.backend);
    if (!backend) return backend.status();
    request.backend = *backend;
    if (auto device = gpu::parseDevicePreference(request.gpuDevice); !device)
        return Status(ErrorCode::kInvalidArgument,
                      device.status().message() + " (see 'tessera render --help')");
    if (values.priority != "interactive" && values.priority != "batch")
        return Status(ErrorCode::kInvalidArgument,
                      "--priority must be interactive or batch, not '" + values.priority +
                          "' (see 'tessera render --help')");
    request.batch = values.priority == "batch";
    if (values.color != "rgb" && values.color != "cmyk")
        return Status(ErrorCode::kInvalidArgument, "--color must be rgb or cmyk, not '" +
                                                       values.color +
                                                       "' (see 'tessera render --help')");
    request.cmyk = values.color == "cmyk";
    if (values.spots == "all")
        request.allSpots = true;
    else if (!values.spots.empty())
        request.spots = splitList(values.spots);
    TESSERA_RETURN_IF_ERROR(validateRequest(request));
    return request;
}

Status usageError(const std::string& message) {
    return {ErrorCode::kInvalidArgument, message + " (see 'tessera render --help')"};
}

} // namespace

Result<std::optional<RenderRequest>> parseCommandLine(std::span<const std::string> args,
                                                      std::ostream& out) {
    try {
        CLI::App app{"Tessera: renders pages of the PDF imaging model", "tessera"};
        app.set_version_flag("--version", std::string("tessera ") + TESSERA_VERSION);
        app.require_subcommand(1);
        RenderRequest request;
        RenderOptionValues values;
        CLI::App* render = app.add_subcommand("render", "render one page to an image file");
        addRenderOptions(*render, request, values);

        // CLI11 consumes its argument vector from the back, without the program name.
        std::vector<std::string> reversed(args.rbegin(), args.rend());
        if (!reversed.empty()) reversed.pop_back();
        try {
            app.parse(reversed);
        } catch (const CLI::ParseError& e) {
            if (e.get_exit_code() != 0) return usageError(e.what());
            std::ostringstream ignored;
            (void)app.exit(e, out, ignored); // prints the help or version text
            return std::optional<RenderRequest>{};
        }
        auto finished = finishRequest(std::move(request), values);
        if (!finished) return finished.status();
        return std::optional<RenderRequest>{std::move(finished).value()};
    } catch (const std::exception& e) {
        return Status(ErrorCode::kInternal, std::string("command line: ") + e.what());
    }
}

int runCli(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
    auto printError = [&err](const Status& status) {
        err << "tessera: error: " << status.toString() << '\n';
    };
    try {
        auto parsed = parseCommandLine(args, out);
        if (!parsed) {
            printError(parsed.status());
            return parsed.status().code() == ErrorCode::kInvalidArgument ? kExitUsage
                                                                         : kExitFailure;
        }
        if (!parsed->has_value()) return kExitOk;
        const Status status = runRender(**parsed, out, err);
        if (!status.isOk()) {
            printError(status);
            return kExitFailure;
        }
        return kExitOk;
    } catch (const std::exception& e) {
        printError(Status(ErrorCode::kInternal, e.what()));
        return kExitFailure;
    }
}

} // namespace tessera::cli
