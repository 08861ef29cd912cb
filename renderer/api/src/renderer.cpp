#include "tessera/render/renderer.h"

#include <cmath>

namespace tessera::render {

const char* backendKindName(BackendKind kind) {
    switch (kind) {
    case BackendKind::kAuto: return "auto";
    case BackendKind::kCpu: return "cpu";
    case BackendKind::kGpu: return "gpu";
    case BackendKind::kNull: return "null";
    }
    return "unknown";
}

Result<BackendKind> parseBackendKind(std::string_view text) {
    for (BackendKind k :
         {BackendKind::kAuto, BackendKind::kCpu, BackendKind::kGpu, BackendKind::kNull})
        if (text == backendKindName(k)) return k;
    return Status(ErrorCode::kInvalidArgument,
                  "unknown backend '" + std::string(text) + "' (expected auto, cpu, gpu or null)");
}

namespace {
Status invalid(std::string message) { return {ErrorCode::kInvalidArgument, std::move(message)}; }
} // namespace

Status validateOptions(const RenderOptions& o, const RenderTarget& target,
                       uint64_t maxOutputPixels) {
    if (o.width == 0 || o.height == 0) return invalid("output size must be non-zero");
    if (uint64_t(o.width) * o.height > maxOutputPixels)
        return {ErrorCode::kLimitExceeded, "maxOutputPixels (" + std::to_string(maxOutputPixels) +
                                               ") exceeded: " + std::to_string(o.width) + "x" +
                                               std::to_string(o.height)};
    PixelRect region = o.region.isEmpty() ? PixelRect{0, 0, o.width, o.height} : o.region;
    if (region.x < 0 || region.y < 0 || uint64_t(region.x) + region.width > o.width ||
        uint64_t(region.y) + region.height > o.height)
        return invalid("region lies outside the output");
    if (target.width != region.width || target.height != region.height)
        return invalid("target size " + std::to_string(target.width) + "x" +
                       std::to_string(target.height) + " differs from the region's " +
                       std::to_string(region.width) + "x" + std::to_string(region.height));
    if (target.pixels == nullptr ||
        target.strideBytes < size_t(target.width) * target.bytesPerPixel())
        return invalid("target has no pixels or a stride shorter than a row");
    if (o.tileSize < 16 || o.tileSize > 4096) return invalid("tileSize must be in 16..4096");
    if (isNChannel(target.format) && target.spots.size() > kMaxTargetSpots)
        return {ErrorCode::kLimitExceeded, "an NChannel target has at most " +
                                               std::to_string(kMaxTargetSpots) + " spots, not " +
                                               std::to_string(target.spots.size())};
    return validateGeometryOptions(o);
}

Status validateGeometryOptions(const RenderOptions& o) {
    if (!(o.flatteningTolerance >= 0.01f && o.flatteningTolerance <= 4.0f))
        return invalid("flatteningTolerance must be in 0.01..4 device pixels");
    if (!o.pageToDevice.isFinite() || o.pageToDevice.determinant() == 0.0f)
        return invalid("pageToDevice must be finite and invertible");
    return Status::ok();
}

dl::Affine fitPageTransform(const dl::Rect& page, uint32_t width, uint32_t height) {
    if (page.isEmpty() || width == 0 || height == 0) return dl::Affine::identity();
    const float s = std::min(float(width) / page.width(), float(height) / page.height());
    const float tx = (float(width) - s * page.width()) * 0.5f - s * page.x0;
    const float ty = (float(height) - s * page.height()) * 0.5f - s * page.y0;
    return {s, 0, 0, s, tx, ty};
}

uint32_t sideKeepingAspect(uint32_t given, float givenPageSide, float otherPageSide) {
    const double side = std::round(double(given) * otherPageSide / givenPageSide);
    if (!(side >= 1.0)) return 1;
    return side > double(UINT32_MAX) ? UINT32_MAX : uint32_t(side);
}

Result<PageRaster> rasterAtDpi(const dl::Rect& page, float dpi) {
    if (!(dpi > 0.0f) || !std::isfinite(dpi)) return invalid("dpi must be positive");
    const float s = dpi / 72.0f;
    // Round the scaled page box out to whole pixels as MuPDF's fz_round_rect does (with its
    // 0.001 slack so that 612.0001 stays 612).
    const double x0 = std::floor(double(page.x0) * s + 0.001),
                 y0 = std::floor(double(page.y0) * s + 0.001);
    const double x1 = std::ceil(double(page.x1) * s - 0.001),
                 y1 = std::ceil(double(page.y1) * s - 0.001);
    if (!(x1 > x0 && y1 > y0) || x1 - x0 > 1 << 20 || y1 - y0 > 1 << 20)
        return invalid("page at this dpi has no pixels or is absurdly large");
    PageRaster r;
    r.width = uint32_t(x1 - x0);
    r.height = uint32_t(y1 - y0);
    r.pageToDevice = {s, 0, 0, s, float(-x0), float(-y0)};
    return r;
}

} // namespace tessera::render
