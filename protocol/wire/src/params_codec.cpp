// Limits and job parameters on the wire, and validateJobParams() (submit_job.h).
#include "params_codec.h"

#include "tessera/wire/submit_job.h"

#include <cmath>
#include <set>

namespace tessera::wire {
namespace detail {
namespace {

fb::Rect toFb(const dl::Rect& r) { return fb::Rect(r.x0, r.y0, r.x1, r.y1); }
dl::Rect fromFb(const fb::Rect& r) { return {r.x0(), r.y0(), r.x1(), r.y1()}; }

fb::PixelRect toFb(const render::PixelRect& r) {
    return fb::PixelRect(r.x, r.y, r.width, r.height);
}
render::PixelRect fromFb(const fb::PixelRect& r) { return {r.x(), r.y(), r.width(), r.height()}; }

} // namespace

flatbuffers::Offset<fb::DisplayListLimits> encodeLimits(flatbuffers::FlatBufferBuilder& b,
                                                        const dl::Limits& l) {
    return fb::CreateDisplayListLimits(
        b, l.maxCommands, l.maxVerbs, l.maxPoints, l.maxNestingDepth, l.maxSubListDepth,
        l.maxDashes, l.maxImageDimension, l.maxImagePixels, l.maxImageBytes, l.maxColorants,
        l.maxFunctionSamples, l.maxMeshVertices, l.maxResources, l.maxOutputPixels);
}

flatbuffers::Offset<fb::JobLimits> encodeLimits(flatbuffers::FlatBufferBuilder& b,
                                                const JobLimits& l) {
    return fb::CreateJobLimits(b, l.maxOutputDimension, l.maxOutputPixels, l.minTileSize,
                               l.maxTileSize, l.maxSpots, l.maxIdempotencyKeyBytes,
                               l.maxDeadlineMs);
}

dl::Limits decodeLimits(const fb::DisplayListLimits& in) {
    dl::Limits l;
    l.maxCommands = in.max_commands();
    l.maxVerbs = in.max_verbs();
    l.maxPoints = in.max_points();
    l.maxNestingDepth = in.max_nesting_depth();
    l.maxSubListDepth = in.max_sub_list_depth();
    l.maxDashes = in.max_dashes();
    l.maxImageDimension = in.max_image_dimension();
    l.maxImagePixels = in.max_image_pixels();
    l.maxImageBytes = in.max_image_bytes();
    l.maxColorants = in.max_colorants();
    l.maxFunctionSamples = in.max_function_samples();
    l.maxMeshVertices = in.max_mesh_vertices();
    l.maxResources = in.max_resources();
    l.maxOutputPixels = in.max_output_pixels();
    return l;
}

JobLimits decodeLimits(const fb::JobLimits& in) {
    JobLimits l;
    l.maxOutputDimension = in.max_output_dimension();
    l.maxOutputPixels = in.max_output_pixels();
    l.minTileSize = in.min_tile_size();
    l.maxTileSize = in.max_tile_size();
    l.maxSpots = in.max_spots();
    l.maxIdempotencyKeyBytes = in.max_idempotency_key_bytes();
    l.maxDeadlineMs = in.max_deadline_ms();
    return l;
}

flatbuffers::Offset<fb::JobParams> encodeJobParams(flatbuffers::FlatBufferBuilder& b,
                                                   const JobParams& p) {
    const auto spots = stringsOrNone(b, p.spots);
    const auto key = stringOrNone(b, p.idempotencyKey);
    const auto display = stringOrNone(b, p.displaySpace);
    const fb::Rect pageBox = toFb(p.pageBox);
    const fb::PixelRect region = toFb(p.region);
    return fb::CreateJobParams(b, &pageBox, p.width, p.height, p.dpi, p.tileSize, &region,
                               castEnum<fb::ColorMode>(p.colorMode), spots, p.antialias,
                               castEnum<fb::BackendKind>(p.backend),
                               castEnum<fb::PriorityClass>(p.priority), p.deadlineMs, key,
                               p.allSpots, p.outputProfile, display);
}

Status decodeJobParams(const fb::JobParams& in, const JobLimits& limits, DecodeBudget& budget,
                       JobParams& out) {
    if (in.page_box() != nullptr) out.pageBox = fromFb(*in.page_box());
    out.width = in.width();
    out.height = in.height();
    out.dpi = in.dpi();
    out.tileSize = in.tile_size();
    if (in.region() != nullptr) out.region = fromFb(*in.region());
    out.colorMode = castEnum<ColorMode>(in.color_mode());
    TESSERA_RETURN_IF_ERROR(copyVector(
        in.spots(), limits.maxSpots, "maxSpots", "spots", budget, out.spots,
        [&](const flatbuffers::String* s, std::string& name) {
            return copyString(s, kMaxNameBytes, "kMaxNameBytes", "spot name", budget, name);
        }));
    out.antialias = in.antialias();
    out.backend = castEnum<render::BackendKind>(in.backend());
    out.priority = castEnum<PriorityClass>(in.priority());
    out.deadlineMs = in.deadline_ms();
    out.allSpots = in.all_spots();
    out.outputProfile = in.output_profile();
    TESSERA_RETURN_IF_ERROR(copyString(in.display_space(), kMaxNameBytes, "kMaxNameBytes",
                                       "display space", budget, out.displaySpace));
    TESSERA_RETURN_IF_ERROR(copyString(in.idempotency_key(), limits.maxIdempotencyKeyBytes,
                                       "maxIdempotencyKeyBytes", "idempotency key", budget,
                                       out.idempotencyKey));
    return validateJobParams(out, limits);
}

} // namespace detail

namespace {

using detail::invalid;
using detail::limitExceeded;

Status validateEnums(const JobParams& p) {
    if (static_cast<uint8_t>(p.colorMode) > static_cast<uint8_t>(ColorMode::kNChannel16))
        return invalid("color mode out of range: " + std::to_string(unsigned(p.colorMode)));
    if (static_cast<uint8_t>(p.backend) > static_cast<uint8_t>(render::BackendKind::kNull))
        return invalid("backend out of range: " + std::to_string(unsigned(p.backend)));
    if (static_cast<uint8_t>(p.priority) >= kPriorityClassCount)
        return invalid("priority out of range: " + std::to_string(unsigned(p.priority)));
    return Status::ok();
}

Status validateOutput(const JobParams& p, const JobLimits& l) {
    const dl::Rect& box = p.pageBox;
    if (!std::isfinite(box.x0) || !std::isfinite(box.y0) || !std::isfinite(box.x1) ||
        !std::isfinite(box.y1))
        return invalid("page box is not finite");
    if ((p.width == 0) != (p.height == 0))
        return invalid("width and height must both be set or both be 0 (size from dpi)");
    if (p.width > l.maxOutputDimension || p.height > l.maxOutputDimension)
        return limitExceeded("maxOutputDimension", l.maxOutputDimension,
                             std::max(p.width, p.height), "pixels wide or high");
    const uint64_t pixels = uint64_t{p.width} * p.height;
    if (pixels > l.maxOutputPixels)
        return limitExceeded("maxOutputPixels", l.maxOutputPixels, pixels, "output pixels");
    if (!std::isfinite(p.dpi) || p.dpi <= 0) return invalid("dpi must be finite and > 0");
    if (p.tileSize < l.minTileSize || p.tileSize > l.maxTileSize)
        return invalid("tile size " + std::to_string(p.tileSize) + " is outside " +
                       std::to_string(l.minTileSize) + ".." + std::to_string(l.maxTileSize));
    const render::PixelRect& r = p.region;
    if (r.isEmpty()) return Status::ok();
    if (r.x < 0 || r.y < 0) return invalid("region starts at negative coordinates");
    // Without a pixel size the output depends on the page: the server checks it after sizing.
    const uint64_t maxX = p.width == 0 ? l.maxOutputDimension : p.width;
    const uint64_t maxY = p.height == 0 ? l.maxOutputDimension : p.height;
    if (uint64_t(r.x) + r.width > maxX || uint64_t(r.y) + r.height > maxY)
        return invalid("region is outside the output");
    return Status::ok();
}

Status validateSpots(const JobParams& p, const JobLimits& l) {
    if (p.spots.size() > l.maxSpots)
        return limitExceeded("maxSpots", l.maxSpots, p.spots.size(), "spots");
    if (!isNChannel(p.colorMode) && (!p.spots.empty() || p.allSpots))
        return invalid("spots are only for NChannel output");
    if (!isNChannel(p.colorMode) && p.outputProfile != dl::kNone)
        return invalid("an output profile is only for NChannel output");
    if (p.allSpots && !p.spots.empty()) return invalid("allSpots and a spot list are exclusive");
    if (isNChannel(p.colorMode) && !p.displaySpace.empty())
        return invalid("a display space is only for RGB output");
    std::set<std::string_view> seen;
    for (const std::string& s : p.spots) {
        if (s.empty()) return invalid("a spot colorant has an empty name");
        if (!seen.insert(s).second) return invalid("spot colorant '" + s + "' is listed twice");
    }
    return Status::ok();
}

} // namespace

Status validateJobParams(const JobParams& p, const JobLimits& l) {
    TESSERA_RETURN_IF_ERROR(validateEnums(p));
    TESSERA_RETURN_IF_ERROR(validateOutput(p, l));
    TESSERA_RETURN_IF_ERROR(validateSpots(p, l));
    if (p.idempotencyKey.size() > l.maxIdempotencyKeyBytes)
        return limitExceeded("maxIdempotencyKeyBytes", l.maxIdempotencyKeyBytes,
                             p.idempotencyKey.size(), "bytes of idempotency key");
    if (p.deadlineMs > l.maxDeadlineMs)
        return limitExceeded("maxDeadlineMs", l.maxDeadlineMs, p.deadlineMs, "ms of deadline");
    return Status::ok();
}

} // namespace tessera::wire
