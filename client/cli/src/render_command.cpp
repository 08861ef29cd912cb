#include "tessera/cli/render_command.h"

#include "tessera/cli/document_loader.h"
#include "tessera/cli/nchannel_output.h"
#include "tessera/cli/remote_render.h"
#include "tessera/codec/load.h"
#include "tessera/imageio/image_io.h"
#include "tessera/render/backends.h"

#include <chrono>
#include <cmath>
#include <future>
#include <iostream>
#include <optional>
#include <ostream>
#include <system_error>
#include <unistd.h>

namespace tessera::cli {
namespace {

/// Whether an output of `request` is written through the codec module: every RGB file, an
/// NChannel job's PNG proof and its separations (PAM and the separated TIFF are written here).
bool writesThroughCodecs(const RenderRequest& request) {
    if (!request.separations.empty()) return true;
    if (request.output.empty()) return false;
    return !request.cmyk || extensionOf(request.output) == ".png";
}

/// The resolution the page is rendered at, from its transform (page units are 1/72 inch): --dpi
/// as given, or the scale a fitted size gave it.
float resolutionOf(const OutputGeometry& geometry) {
    return 72.0f * std::sqrt(std::fabs(geometry.pageToDevice.determinant()));
}

struct RenderedPage {
    render::RgbaImage image;
    render::NChannelImage nchannel; ///< --color cmyk
    std::string backendName;
    double milliseconds = 0;
};

/// What the page is rendered into: RGBA, or NChannel with `spots`.
struct OutputColor {
    bool nchannel = false;
    std::vector<std::string> spots;
    uint32_t depth = 8;
    std::shared_ptr<const std::vector<uint8_t>> profile;
};

Result<RenderedPage> renderPage(const dl::DisplayList& list, const RenderRequest& request,
                                const OutputColor& color) {
    auto geometry = computeOutputGeometry(list.page(), request.width, request.height, request.dpi);
    if (!geometry) return geometry.status();
    render::RendererConfig config;
    config.threads = request.threads;
    config.gpu.samples = request.samples;
    if (auto device = gpu::parseDevicePreference(request.gpuDevice)) config.gpu.device = *device;
    auto renderer = render::createRenderer(request.backend, config);
    if (!renderer) return renderer.status();

    render::RenderOptions options;
    options.width = geometry->width;
    options.height = geometry->height;
    options.pageToDevice = geometry->pageToDevice;
    options.threads = request.threads;
    options.tileSize = request.tileSize;
    options.outputProfile = color.profile;
    options.displaySpace = request.displaySpace;

    RenderedPage page{render::RgbaImage(), render::NChannelImage(), (*renderer)->name(), 0};
    if (color.nchannel) {
        page.nchannel =
            render::NChannelImage(geometry->width, geometry->height, color.spots, color.depth);
        page.nchannel.setResolution(resolutionOf(*geometry));
    } else
        page.image = render::RgbaImage(geometry->width, geometry->height);
    const auto start = std::chrono::steady_clock::now();
    TESSERA_RETURN_IF_ERROR((*renderer)->render(
        list, color.nchannel ? page.nchannel.target() : page.image.target(), options));
    page.milliseconds =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return page;
}

/// Renders through --server, in the shape of the local result. The progress bar goes to stderr
/// only when `err` is stderr and a terminal, so pipes and logs stay clean.
Result<RenderedPage> renderOnServer(const dl::DisplayList& list, const RenderRequest& request,
                                    const OutputColor& color, std::ostream& err) {
    // The output profile travels inside the job: one more ICC profile of the display list,
    // named by the job's outputProfile.
    std::optional<dl::DisplayList> withProfile;
    uint32_t outputProfile = dl::kNone;
    if (color.profile) {
        dl::DisplayListData data = list.data();
        outputProfile = uint32_t(data.iccProfiles.size());
        data.iccProfiles.push_back(dl::IccProfile{4, *color.profile});
        auto validated = dl::validate(std::move(data));
        if (!validated) return validated.status();
        withProfile.emplace(std::move(validated).value());
    }
    const bool bar = &err == &std::cerr && ::isatty(STDERR_FILENO) == 1;
    auto remote = renderRemotely(request, withProfile ? *withProfile : list, color.spots,
                                 outputProfile, bar ? &err : nullptr);
    if (!remote) return remote.status();
    auto geometry = computeOutputGeometry(list.page(), request.width, request.height, request.dpi);
    if (!geometry) return geometry.status();
    remote->nchannel.setResolution(resolutionOf(*geometry));
    return RenderedPage{std::move(remote->image), std::move(remote->nchannel), remote->backendNames,
                        remote->milliseconds};
}

} // namespace

Status runRender(const RenderRequest& request, std::ostream& out, std::ostream& err) {
    TESSERA_RETURN_IF_ERROR(validateRequest(request));
    // The codec module (OpenImageIO: 0.3 s of loading libraries, most of a small job) loads on
    // the other core while the document is imported and rendered. The future waits for it.
    std::future<void> codecs;
    if (writesThroughCodecs(request)) try {
            codecs = std::async(std::launch::async, [] { (void)codec::codecs(); });
        } catch (const std::system_error&) {
            // No thread to spare: the writer loads it when it needs it.
        }
    auto document = loadDocument(request.input, request.page);
    if (!document) return document.status();
    for (const LoadWarning& warning : document->warnings)
        err << formatWarning(warning) << '\n';

    if (!request.dumpJson.empty())
        TESSERA_RETURN_IF_ERROR(writeJsonFile(request.dumpJson, document->list));
    if (request.output.empty() && request.separations.empty()) return Status::ok();

    OutputColor color;
    if (request.cmyk) {
        auto spots = resolveSpots(request, document->list);
        if (!spots) return spots.status();
        auto profile = loadOutputProfile(request);
        if (!profile) return profile.status();
        color = {true, std::move(spots).value(), request.depth, std::move(profile).value()};
    }
    auto page = request.server.empty() ? renderPage(document->list, request, color)
                                       : renderOnServer(document->list, request, color, err);
    if (!page) return page.status();
    std::string written = request.output;
    uint32_t width = page->image.width(), height = page->image.height();
    if (color.nchannel) {
        auto files = writeNChannelOutputs(request, document->list, page->nchannel, color.profile);
        if (!files) return files.status();
        written.clear();
        for (const std::string& file : *files)
            written += (written.empty() ? "" : ", ") + file;
        width = page->nchannel.width();
        height = page->nchannel.height();
    } else {
        TESSERA_RETURN_IF_ERROR(imageio::writeImage(request.output, page->image));
    }
    out << "wrote " << written << " (" << width << 'x' << height << ", backend "
        << page->backendName << ", " << std::llround(page->milliseconds) << " ms)\n";
    return Status::ok();
}

} // namespace tessera::cli
