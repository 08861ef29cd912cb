#include "tessera/cli/render_request.h"

#include <cmath>

namespace tessera::cli {
namespace {

Status usage(std::string message) { return {ErrorCode::kInvalidArgument, std::move(message)}; }

} // namespace

Status validateRequest(const RenderRequest& request) {
    if (request.input.empty()) return usage("no INPUT given");
    if (request.output.empty() && request.dumpJson.empty())
        return usage("nothing to do: give -o OUTPUT and/or --dump-json FILE");
    if (request.dpi && (request.width || request.height))
        return usage("--dpi cannot be combined with --width or --height");
    if ((request.width && *request.width == 0) || (request.height && *request.height == 0))
        return usage("--width and --height must be at least 1");
    if (request.dpi && !(*request.dpi > 0.0f && std::isfinite(*request.dpi)))
        return usage("--dpi must be a positive number");
    if (request.page == 0) return usage("--page counts from 1");
    if (!request.token.empty() && request.server.empty()) return usage("--token needs --server");
    if (request.tileSize < 16 || request.tileSize > 4096)
        return usage("--tile must be in 16..4096");
    return Status::ok();
}

Result<OutputGeometry> computeOutputGeometry(const dl::Rect& page, std::optional<uint32_t> width,
                                             std::optional<uint32_t> height,
                                             std::optional<float> dpi, uint64_t maxOutputPixels) {
    if (page.isEmpty()) return usage("the page is empty: nothing to fit");
    if (dpi && (width || height)) return usage("--dpi cannot be combined with --width or --height");
    if ((width && *width == 0) || (height && *height == 0))
        return usage("output width and height must be at least 1");
    OutputGeometry geometry;
    if (width || height) {
        geometry.width =
            width ? *width : render::sideKeepingAspect(*height, page.height(), page.width());
        geometry.height =
            height ? *height : render::sideKeepingAspect(*width, page.width(), page.height());
        geometry.pageToDevice = render::fitPageTransform(page, geometry.width, geometry.height);
    } else {
        auto raster = render::rasterAtDpi(page, dpi ? *dpi : 72.0f);
        if (!raster) return raster.status();
        geometry = {raster->width, raster->height, raster->pageToDevice};
    }
    if (uint64_t(geometry.width) * geometry.height > maxOutputPixels)
        return Status(ErrorCode::kLimitExceeded, "output " + std::to_string(geometry.width) + "x" +
                                                     std::to_string(geometry.height) +
                                                     " is over maxOutputPixels (" +
                                                     std::to_string(maxOutputPixels) + ")");
    return geometry;
}

} // namespace tessera::cli
