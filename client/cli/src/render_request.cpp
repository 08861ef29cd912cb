#include "tessera/cli/render_request.h"

#include <cctype>
#include <cmath>

namespace tessera::cli {
namespace {

Status usage(std::string message) { return {ErrorCode::kInvalidArgument, std::move(message)}; }

} // namespace

std::string extensionOf(const std::string& path) {
    const size_t slash = path.find_last_of('/');
    const size_t dot = path.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
    std::string ext = path.substr(dot);
    for (char& c : ext)
        c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

namespace {} // namespace

Status validateRequest(const RenderRequest& request) {
    if (request.input.empty()) return usage("no INPUT given");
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
    if (request.output.empty() && request.dumpJson.empty() && request.separations.empty())
        return usage("nothing to do: give -o OUTPUT, --separations PREFIX and/or --dump-json FILE");
    if (!request.cmyk) {
        if (!request.spots.empty() || request.allSpots) return usage("--spots needs --color cmyk");
        if (request.depth != 8) return usage("--depth 16 needs --color cmyk");
        if (!request.profile.empty()) return usage("--profile needs --color cmyk");
        if (!request.separations.empty()) return usage("--separations needs --color cmyk");
    }
    if (request.depth != 8 && request.depth != 16) return usage("--depth must be 8 or 16");
    if (request.cmyk && !request.displaySpace.empty())
        return usage("--display-space is for RGB output, not --color cmyk");
    if (request.allSpots && !request.spots.empty())
        return usage("--spots takes either 'all' or a list of names");
    if (request.cmyk && !request.output.empty()) {
        const std::string ext = extensionOf(request.output);
        if (ext != ".png" && ext != ".tif" && ext != ".tiff" && ext != ".pam")
            return usage("--color cmyk writes .tif (CMYK + spots), .pam or .png (an sRGB proof), "
                         "not '" +
                         request.output + "'");
    }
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
