#include "tessera/cli/render_command.h"

#include "tessera/cli/document_loader.h"
#include "tessera/cli/remote_render.h"
#include "tessera/imageio/image_io.h"
#include "tessera/render/backends.h"

#include <chrono>
#include <cmath>
#include <iostream>
#include <ostream>
#include <unistd.h>

namespace tessera::cli {
namespace {

struct RenderedPage {
    render::RgbaImage image;
    std::string backendName;
    double milliseconds = 0;
};

Result<RenderedPage> renderPage(const dl::DisplayList& list, const RenderRequest& request) {
    auto geometry = computeOutputGeometry(list.page(), request.width, request.height, request.dpi);
    if (!geometry) return geometry.status();
    auto renderer = render::createRenderer(request.backend, {request.threads});
    if (!renderer) return renderer.status();

    render::RenderOptions options;
    options.width = geometry->width;
    options.height = geometry->height;
    options.pageToDevice = geometry->pageToDevice;
    options.threads = request.threads;
    options.tileSize = request.tileSize;

    RenderedPage page{render::RgbaImage(geometry->width, geometry->height), (*renderer)->name(), 0};
    const auto start = std::chrono::steady_clock::now();
    TESSERA_RETURN_IF_ERROR((*renderer)->render(list, page.image.target(), options));
    page.milliseconds =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return page;
}

/// Renders through --server, in the shape of the local result. The progress bar goes to stderr
/// only when `err` is stderr and a terminal, so pipes and logs stay clean.
Result<RenderedPage> renderOnServer(const dl::DisplayList& list, const RenderRequest& request,
                                    std::ostream& err) {
    const bool bar = &err == &std::cerr && ::isatty(STDERR_FILENO) == 1;
    auto remote = renderRemotely(request, list, bar ? &err : nullptr);
    if (!remote) return remote.status();
    return RenderedPage{std::move(remote->image), remote->backendNames, remote->milliseconds};
}

} // namespace

Status runRender(const RenderRequest& request, std::ostream& out, std::ostream& err) {
    TESSERA_RETURN_IF_ERROR(validateRequest(request));
    auto document = loadDocument(request.input, request.page);
    if (!document) return document.status();
    for (const LoadWarning& warning : document->warnings)
        err << formatWarning(warning) << '\n';

    if (!request.dumpJson.empty())
        TESSERA_RETURN_IF_ERROR(writeJsonFile(request.dumpJson, document->list));
    if (request.output.empty()) return Status::ok();

    auto page = request.server.empty() ? renderPage(document->list, request)
                                       : renderOnServer(document->list, request, err);
    if (!page) return page.status();
    TESSERA_RETURN_IF_ERROR(imageio::writeImage(request.output, page->image));
    out << "wrote " << request.output << " (" << page->image.width() << 'x' << page->image.height()
        << ", backend " << page->backendName << ", " << std::llround(page->milliseconds)
        << " ms)\n";
    return Status::ok();
}

} // namespace tessera::cli
