// Validation of paints, groups, soft masks, tiling patterns and images.
#include "validate_internal.h"

namespace tessera::dl::detail {
namespace {

bool validBlend(BlendMode b) { return static_cast<unsigned>(b) < kBlendModeCount; }
bool unitInterval(float v) { return v >= 0 && v <= 1; } // false for NaN

/// The paint's color: `space` valid and its components inside floats.
Status validatePaintColor(const ValidationContext& ctx, const Paint& p) {
    const DisplayListData& d = ctx.data;
    if (!inRange(p.space, d.colorSpaces.size())) return invalid("space out of range");
    if (!rangeInside(p.firstComponent, d.colorSpaces[p.space].components, d.floats.size()))
        return invalid("color components out of bounds");
    return Status::ok();
}

Status validatePaint(const ValidationContext& ctx, const Paint& p) {
    const DisplayListData& d = ctx.data;
    if (!validBlend(p.blend)) return invalid("blend mode out of range");
    if (!unitInterval(p.alpha)) return invalid("alpha must be in [0, 1]");
    switch (p.kind) {
    case PaintKind::kSolid:
        if (p.shading != kNone || p.pattern != kNone)
            return invalid("solid paints have no shading or pattern");
        return validatePaintColor(ctx, p);
    case PaintKind::kShading:
        if (p.pattern != kNone) return invalid("shading paints have no pattern");
        if (!inRange(p.shading, d.shadings.size())) return invalid("shading out of range");
        if (!inRange(p.transform, d.transforms.size())) return invalid("transform out of range");
        return Status::ok();
    case PaintKind::kPattern:
        if (p.shading != kNone) return invalid("pattern paints have no shading");
        if (!inRange(p.pattern, d.patterns.size())) return invalid("pattern out of range");
        if (!validBool(d.patterns[p.pattern].colored)) return invalid("pattern flag corrupt");
        if (!d.patterns[p.pattern].colored) return validatePaintColor(ctx, p);
        return Status::ok();
    }
    return invalid("kind out of range");
}

Status validateGroup(const ValidationContext& ctx, const Group& g) {
    if (!validBool(g.isolated) || !validBool(g.knockout)) return invalid("flags corrupt");
    if (!validBlend(g.blend)) return invalid("blend mode out of range");
    if (!unitInterval(g.opacity)) return invalid("opacity must be in [0, 1]");
    if (!noneOrInRange(g.softMask, ctx.data.softMasks.size()))
        return invalid("softMask out of range");
    if (!noneOrInRange(g.colorSpace, ctx.data.colorSpaces.size()))
        return invalid("colorSpace out of range");
    if (!finite(g.bounds)) return invalid("bounds are not finite");
    return Status::ok();
}

Status validateSoftMask(const ValidationContext& ctx, const SoftMask& m) {
    const DisplayListData& d = ctx.data;
    if (static_cast<uint8_t>(m.kind) > static_cast<uint8_t>(SoftMaskKind::kLuminosity))
        return invalid("kind out of range");
    if (!inRange(m.content, d.subLists.size())) return invalid("content sub-list out of range");
    if (!inRange(m.backdropSpace, d.colorSpaces.size()))
        return invalid("backdropSpace out of range");
    const uint32_t components = d.colorSpaces[m.backdropSpace].components;
    if (!m.backdrop.empty() && m.backdrop.size() != components)
        return invalid("backdrop must be empty or have " + std::to_string(components) +
                       " components");
    for (float v : m.backdrop)
        if (!finite(v)) return invalid("backdrop is not finite");
    if (m.transfer != kNone) {
        if (!inRange(m.transfer, d.functions.size())) return invalid("transfer out of range");
        const SampledFunction& f = d.functions[m.transfer];
        if (f.inputs != 1 || f.outputs != 1) return invalid("transfer must map 1 → 1");
    }
    return Status::ok();
}

Status validatePattern(const ValidationContext& ctx, const TilingPattern& p) {
    if (!validBool(p.colored)) return invalid("colored flag corrupt");
    if (!inRange(p.cell, ctx.data.subLists.size())) return invalid("cell sub-list out of range");
    if (!finite(p.bbox)) return invalid("bbox is not finite");
    if (!finite(p.xStep) || !finite(p.yStep) || p.xStep == 0 || p.yStep == 0)
        return invalid("xStep and yStep must be finite and nonzero");
    const float det = p.matrix.determinant();
    if (!p.matrix.isFinite() || !finite(det) || det == 0)
        return invalid("matrix must be finite and invertible");
    return Status::ok();
}

Status validateImage(const ValidationContext& ctx, const Image& im, uint64_t& totalBytes) {
    const Limits& l = ctx.limits;
    if (!validBool(im.hasAlpha) || !validBool(im.isMask) || !validBool(im.interpolate))
        return invalid("flags corrupt");
    if (im.width < 1 || im.height < 1) return invalid("width and height must be >= 1");
    if (im.width > l.maxImageDimension || im.height > l.maxImageDimension)
        return limitExceeded("maxImageDimension", l.maxImageDimension,
                             std::max(im.width, im.height), "pixels wide or high");
    const uint64_t pixels = uint64_t{im.width} * im.height; // both <= 2^32: no overflow
    if (pixels > l.maxImagePixels)
        return limitExceeded("maxImagePixels", l.maxImagePixels, pixels, "pixels");
    uint64_t bytesPerPixel = 1;
    if (!im.isMask) {
        if (!inRange(im.space, ctx.data.colorSpaces.size())) return invalid("space out of range");
        bytesPerPixel = ctx.data.colorSpaces[im.space].components + (im.hasAlpha ? 1u : 0u);
    }
    // pixels < 2^64 / 2^33 unless maxImagePixels is absurd; guard the multiply anyway.
    if (pixels > UINT64_MAX / bytesPerPixel) return invalid("image size overflows");
    const uint64_t bytes = pixels * bytesPerPixel;
    if (im.pixels.size() != bytes)
        return invalid("expected " + std::to_string(bytes) + " pixel bytes, got " +
                       std::to_string(im.pixels.size()));
    totalBytes += bytes;
    if (totalBytes > l.maxImageBytes)
        return limitExceeded("maxImageBytes", l.maxImageBytes, totalBytes, "image bytes in total");
    return Status::ok();
}

template <typename T, typename Fn>
Status validateEach(const std::vector<T>& items, const char* what, Fn&& check) {
    for (size_t i = 0; i < items.size(); ++i)
        TESSERA_RETURN_IF_ERROR(
            withContext(check(items[i]), std::string(what) + " " + std::to_string(i) + ": "));
    return Status::ok();
}

} // namespace

Status validatePaints(const ValidationContext& ctx) {
    return validateEach(ctx.data.paints, "paint",
                        [&](const Paint& p) { return validatePaint(ctx, p); });
}

Status validateGroups(const ValidationContext& ctx) {
    return validateEach(ctx.data.groups, "group",
                        [&](const Group& g) { return validateGroup(ctx, g); });
}

Status validateSoftMasks(const ValidationContext& ctx) {
    return validateEach(ctx.data.softMasks, "soft mask",
                        [&](const SoftMask& m) { return validateSoftMask(ctx, m); });
}

Status validatePatterns(const ValidationContext& ctx) {
    return validateEach(ctx.data.patterns, "pattern",
                        [&](const TilingPattern& p) { return validatePattern(ctx, p); });
}

Status validateImages(const ValidationContext& ctx) {
    uint64_t totalBytes = 0;
    return validateEach(ctx.data.images, "image",
                        [&](const Image& im) { return validateImage(ctx, im, totalBytes); });
}

} // namespace tessera::dl::detail
