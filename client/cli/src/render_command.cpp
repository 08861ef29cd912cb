#include "tessera/cli/render_command.h"

#include "tessera/cli/document_loader.h"
#include "tessera/imageio/image_io.h"
#include "tessera/render/backends.h"

#include <chrono>
#include <cmath>
#include <ostream>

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

    RenderedPage page{render::RgbaImage(geometry->width, geometry->height),
                      (*renderer)->name(), 0};
    const auto start = std::chrono::steady_clock::now();
    TESSERA_RETURN_IF_ERROR((*renderer)->render(list, page.image.target(), options));
    page.milliseconds =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return page;
}

} // namespace

Status runRender(const RenderRequest& request, std::ostream& out, std::ostream& err) {
    TESSERA_RETURN_IF_ERROR(validateRequest(request));
    auto document = loadDocument(request.input, request.page);
    if (!document) return document.status();
    for (const LoadWarning& warning : document->warnings) err << formatWarning(warning) << '\n';

    if (!request.dumpJson.empty()) TESSERA_RETURN_IF_ERROR(writeJsonFile(request.dumpJson, document->list));
    if (request.output.empty()) return Status::ok();

    auto page = renderPage(document->list, request);
    if (!page) return page.status();
    TESSERA_RETURN_IF_ERROR(imageio::writeImage(request.output, page->image));
    out << "wrote " << request.output << " (" << page->image.width() << 'x' << page->image.height()
        << ", backend " << page->backendName << ", " << std::llround(page->milliseconds) << " ms)\n";
    return Status::ok();
}

} // namespace tessera::cli
