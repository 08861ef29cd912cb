#include "tessera/server/job_plan.h"

#include "tessera/render/color_manager.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace tessera::server {
namespace {

using wire::JobLimits;
using wire::JobParams;

Status invalid(std::string message) { return {ErrorCode::kInvalidArgument, std::move(message)}; }
Status overLimit(std::string message) { return {ErrorCode::kLimitExceeded, std::move(message)}; }

bool isAllZero(const dl::Rect& r) { return r.x0 == 0 && r.y0 == 0 && r.x1 == 0 && r.y1 == 0; }
bool isAllZero(const render::PixelRect& r) {
    return r.x == 0 && r.y == 0 && r.width == 0 && r.height == 0;
}

/// The enum fields arrive from the wire as bytes; values outside the enums are malformed.
Status checkSchedulingFields(const JobParams& p, const JobLimits& limits) {
    if (uint32_t(p.priority) >= wire::kPriorityClassCount)
        return invalid("priority " + std::to_string(int(p.priority)) + " is not a priority class");
    if (uint32_t(p.backend) > uint32_t(render::BackendKind::kNull))
        return invalid("backend " + std::to_string(int(p.backend)) + " is not a backend kind");
    if (uint32_t(p.colorMode) > uint32_t(wire::ColorMode::kNChannel16))
        return invalid("colorMode " + std::to_string(int(p.colorMode)) + " is not a color mode");
    if (p.deadlineMs > limits.maxDeadlineMs)
        return overLimit("deadlineMs " + std::to_string(p.deadlineMs) + " exceeds maxDeadlineMs " +
                         std::to_string(limits.maxDeadlineMs));
    if (p.idempotencyKey.size() > limits.maxIdempotencyKeyBytes)
        return overLimit("idempotencyKey of " + std::to_string(p.idempotencyKey.size()) +
                         " bytes exceeds maxIdempotencyKeyBytes " +
                         std::to_string(limits.maxIdempotencyKeyBytes));
    return Status::ok();
}

Result<dl::Rect> pickPageBox(const JobParams& p, const dl::DisplayList& list) {
    if (isAllZero(p.pageBox)) return list.page();
    const dl::Rect& b = p.pageBox;
    if (!std::isfinite(b.x0) || !std::isfinite(b.y0) || !std::isfinite(b.x1) ||
        !std::isfinite(b.y1) || b.isEmpty())
        return invalid(
            "pageBox must be finite with x1 > x0 and y1 > y0 (all zero = the list's page)");
    return b;
}

Status checkOutputSize(uint32_t width, uint32_t height, const JobLimits& limits,
                       const std::string& origin) {
    if (width > limits.maxOutputDimension)
        return overLimit("width " + std::to_string(width) + origin +
                         " exceeds maxOutputDimension " +
                         std::to_string(limits.maxOutputDimension));
    if (height > limits.maxOutputDimension)
        return overLimit("height " + std::to_string(height) + origin +
                         " exceeds maxOutputDimension " +
                         std::to_string(limits.maxOutputDimension));
    if (uint64_t(width) * height > limits.maxOutputPixels)
        return overLimit("maxOutputPixels (" + std::to_string(limits.maxOutputPixels) +
                         ") exceeded by width × height " + std::to_string(width) + "x" +
                         std::to_string(height) + origin);
    return Status::ok();
}

/// Output size and transform into `plan`.
Status planOutput(const JobParams& p, const JobLimits& limits, JobPlan& plan) {
    if (p.width == 0 && p.height == 0) {
        if (!std::isfinite(p.dpi) || !(p.dpi > 0.0f))
            return invalid("dpi must be finite and positive when width and height are 0");
        Result<render::PageRaster> raster = render::rasterAtDpi(plan.pageBox, p.dpi);
        if (!raster)
            return invalid("dpi " + std::to_string(p.dpi) + ": " + raster.status().message());
        TESSERA_RETURN_IF_ERROR(checkOutputSize(raster->width, raster->height, limits,
                                                " (from dpi " + std::to_string(p.dpi) + ")"));
        plan.width = raster->width;
        plan.height = raster->height;
        plan.pageToDevice = raster->pageToDevice;
        return Status::ok();
    }
    if (p.width == 0) return invalid("width is 0 while height is not (both 0 = size from dpi)");
    if (p.height == 0) return invalid("height is 0 while width is not (both 0 = size from dpi)");
    TESSERA_RETURN_IF_ERROR(checkOutputSize(p.width, p.height, limits, ""));
    plan.width = p.width;
    plan.height = p.height;
    plan.pageToDevice = render::fitPageTransform(plan.pageBox, p.width, p.height);
    return Status::ok();
}

Status planRegionAndTiles(const JobParams& p, const JobLimits& limits, JobPlan& plan) {
    if (isAllZero(p.region)) {
        plan.region = {0, 0, plan.width, plan.height};
    } else {
        const render::PixelRect& r = p.region;
        if (r.isEmpty())
            return invalid(
                "region must have a non-zero width and height (all zero = whole output)");
        if (r.x < 0 || r.y < 0 || uint64_t(r.x) + r.width > plan.width ||
            uint64_t(r.y) + r.height > plan.height)
            return invalid("region " + std::to_string(r.x) + "," + std::to_string(r.y) + " " +
                           std::to_string(r.width) + "x" + std::to_string(r.height) +
                           " lies outside the " + std::to_string(plan.width) + "x" +
                           std::to_string(plan.height) + " output");
        plan.region = r;
    }
    if (p.tileSize < limits.minTileSize || p.tileSize > limits.maxTileSize)
        return overLimit(
            "tileSize " + std::to_string(p.tileSize) + " is outside minTileSize..maxTileSize " +
            std::to_string(limits.minTileSize) + ".." + std::to_string(limits.maxTileSize));
    const uint64_t columns = (uint64_t(plan.region.width) + p.tileSize - 1) / p.tileSize;
    const uint64_t rows = (uint64_t(plan.region.height) + p.tileSize - 1) / p.tileSize;
    // Tile indices travel as uint32; a configuration with huge outputs and tiny tiles could
    // overflow them.
    if (columns * rows > (1ull << 31))
        return overLimit("tileSize " + std::to_string(p.tileSize) + " makes " +
                         std::to_string(columns * rows) + " tiles (more than 2^31)");
    plan.tileSize = p.tileSize;
    plan.tileColumns = uint32_t(columns);
    plan.tileRows = uint32_t(rows);
    return Status::ok();
}

Status planColor(const JobParams& p, const dl::DisplayList& list, const JobLimits& limits,
                 JobPlan& plan) {
    if (p.colorMode == wire::ColorMode::kRgba8) {
        if (!p.spots.empty() || p.allSpots) return invalid("spots must be empty for RGBA output");
        if (p.outputProfile != dl::kNone)
            return invalid("an output profile is only for NChannel output");
        plan.format = render::PixelFormat::kRgba8Premultiplied;
        plan.displaySpace = p.displaySpace;
        return Status::ok();
    }
    if (!p.displaySpace.empty()) return invalid("a display space is only for RGB output");
    plan.format = p.colorMode == wire::ColorMode::kNChannel16 ? render::PixelFormat::kNChannel16
                                                              : render::PixelFormat::kNChannel8;
    if (p.allSpots && !p.spots.empty()) return invalid("allSpots and a spot list are exclusive");
    plan.spots = p.allSpots ? render::collectSpots(list) : p.spots;
    if (plan.spots.size() > limits.maxSpots)
        return overLimit("spots: " + std::to_string(plan.spots.size()) + " colorants" +
                         (p.allSpots ? " used by the document" : "") + " exceed maxSpots " +
                         std::to_string(limits.maxSpots));
    std::set<std::string> seen;
    for (const std::string& spot : plan.spots) {
        if (spot.empty()) return invalid("spots: a colorant name is empty");
        if (!seen.insert(spot).second)
            return invalid("spots: colorant '" + spot + "' appears twice");
        for (const char* process : render::kProcessInkNames)
            if (spot == process)
                return invalid("spots: '" + spot + "' is a process ink, always in the output");
    }
    if (p.outputProfile != dl::kNone) {
        const auto& profiles = list.data().iccProfiles;
        if (p.outputProfile >= profiles.size())
            return invalid("outputProfile " + std::to_string(p.outputProfile) +
                           " is not an ICC profile of the display list (it has " +
                           std::to_string(profiles.size()) + ")");
        const dl::IccProfile& profile = profiles[p.outputProfile];
        if (profile.components != 4)
            return invalid("outputProfile " + std::to_string(p.outputProfile) + " has " +
                           std::to_string(profile.components) + " components, not CMYK's 4");
        plan.outputProfile = std::make_shared<const std::vector<uint8_t>>(profile.bytes);
    }
    return Status::ok();
}

} // namespace

render::PixelRect JobPlan::tileRect(uint32_t index) const {
    const uint32_t column = index % tileColumns, row = index / tileColumns;
    const uint32_t dx = column * tileSize, dy = row * tileSize;
    return {region.x + int32_t(dx), region.y + int32_t(dy), std::min(tileSize, region.width - dx),
            std::min(tileSize, region.height - dy)};
}

render::RenderOptions JobPlan::tileOptions(uint32_t index) const {
    render::RenderOptions options;
    options.width = width;
    options.height = height;
    options.pageToDevice = pageToDevice;
    options.region = tileRect(index);
    // The renderer splits its own work into tiles of 16..4096; one job tile is at most one of
    // them unless the job limits allow tiles outside that range.
    options.tileSize = std::clamp(tileSize, 16u, 4096u);
    options.antialias = antialias;
    options.outputProfile = outputProfile;
    options.displaySpace = displaySpace;
    return options;
}

uint32_t JobPlan::bytesPerPixel() const {
    return uint32_t(render::RenderTarget{format, 0, 0, 0, nullptr, spots}.bytesPerPixel());
}

Result<JobPlan> planJob(const JobParams& params, const dl::DisplayList& list,
                        const JobLimits& limits) {
    TESSERA_RETURN_IF_ERROR(checkSchedulingFields(params, limits));
    JobPlan plan;
    Result<dl::Rect> pageBox = pickPageBox(params, list);
    if (!pageBox) return pageBox.status();
    plan.pageBox = *pageBox;
    TESSERA_RETURN_IF_ERROR(planOutput(params, limits, plan));
    TESSERA_RETURN_IF_ERROR(planRegionAndTiles(params, limits, plan));
    TESSERA_RETURN_IF_ERROR(planColor(params, list, limits, plan));
    plan.antialias = params.antialias;
    return plan;
}

} // namespace tessera::server
