// Validation of paints, groups, soft masks, tiling patterns and images.
#include "tessera/dl/image_format.h"
#include "validate_internal.h"

#include <algorithm>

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
    if (p.overprintMode > 1) return invalid("overprintMode must be 0 or 1");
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
    if (static_cast<uint8_t>(m.kind) > static_cast<uint8_t>(SoftMaskKind::kLuminance))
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

/// Color components of an image's samples: its space's, or 1 for a stencil mask.
/// Precondition: `space` checked when !isMask.
uint32_t imageComponents(const ValidationContext& ctx, const Image& im) {
    return im.isMask ? 1u : ctx.data.colorSpaces[im.space].components;
}

Status validateDecode(const Image& im, uint32_t components) {
    if (im.decode.empty()) return Status::ok();
    if (im.decode.size() != 2 * uint64_t{components})
        return invalid("decode must be empty or have " + std::to_string(2 * uint64_t{components}) +
                       " values, has " + std::to_string(im.decode.size()));
    for (float v : im.decode)
        if (!finite(v)) return invalid("decode is not finite");
    return Status::ok();
}

/// The soft mask an image names (PDF §11.6.5.3): one DeviceGray component, no alpha, no soft
/// mask of its own, not a stencil. Reads the target's flags only after checking their bytes
/// (it may come later in the array, not validated yet).
Status validateSoftMaskImage(const ValidationContext& ctx, const Image& im) {
    if (im.softMask == kNone) return Status::ok();
    if (im.isMask) return invalid("a stencil mask has no softMask");
    if (!inRange(im.softMask, ctx.data.images.size())) return invalid("softMask out of range");
    const Image& m = ctx.data.images[im.softMask];
    if (!validBool(m.isMask) || !validBool(m.hasAlpha)) return invalid("softMask flags corrupt");
    if (m.isMask) return invalid("softMask is a stencil mask");
    if (m.softMask != kNone) return invalid("softMask has a softMask of its own");
    if (m.hasAlpha) return invalid("softMask has an alpha channel");
    if (!inRange(m.space, ctx.data.colorSpaces.size()) ||
        ctx.data.colorSpaces[m.space].kind != ColorSpaceKind::kGray ||
        ctx.data.colorSpaces[m.space].components != 1)
        return invalid("softMask must be a DeviceGray image");
    return Status::ok();
}

/// Raw samples: `pixels` holds exactly height rows of rawImageRowBytes.
Status validateRawImage(const Image& im, uint32_t components, uint64_t& bytes) {
    if (!isImageBitDepth(im.bitsPerComponent))
        return invalid("bitsPerComponent must be 1, 2, 4, 8 or 16, is " +
                       std::to_string(im.bitsPerComponent));
    const uint32_t alpha = im.hasAlpha && !im.isMask ? 1u : 0u;
    // components <= maxColorants, which a config could set absurdly high: check the multiplies.
    uint64_t bits = 0;
    if (__builtin_mul_overflow(uint64_t{im.width}, uint64_t{components} + alpha, &bits) ||
        __builtin_mul_overflow(bits, uint64_t{im.bitsPerComponent}, &bits) ||
        __builtin_mul_overflow((bits + 7) / 8, uint64_t{im.height}, &bytes))
        return invalid("image size overflows");
    if (im.pixels.size() != bytes)
        return invalid("expected " + std::to_string(bytes) + " pixel bytes, got " +
                       std::to_string(im.pixels.size()));
    return Status::ok();
}

/// An encoded file: its bytes within what is left of maxImageBytes, then its header (read, not
/// decoded) within the dimension limits and matching the record. `bytes` is charged the larger
/// of the file and its decoded samples, so a small file cannot expand past maxImageBytes.
Status validateEncodedImage(const ValidationContext& ctx, const Image& im, uint32_t components,
                            uint64_t totalBytes, uint64_t& bytes) {
    const Limits& l = ctx.limits;
    if (im.bitsPerComponent != 8)
        return invalid("bitsPerComponent describes raw samples; leave it 8 for encoded images");
    if (im.pixels.empty()) return invalid("no file bytes for an encoded image");
    if (im.pixels.size() > l.maxImageBytes - std::min(totalBytes, l.maxImageBytes))
        return limitExceeded("maxImageBytes", l.maxImageBytes, totalBytes + im.pixels.size(),
                             "image bytes in total");
    Result<EncodedImageHeader> header = readEncodedImageHeader(im.encoding, im.pixels);
    if (!header)
        return withContext(header.status(), imageEncodingName(im.encoding) + std::string(": "));
    const EncodedImageHeader& h = *header;
    if (h.width > l.maxImageDimension || h.height > l.maxImageDimension)
        return limitExceeded("maxImageDimension", l.maxImageDimension, std::max(h.width, h.height),
                             "pixels wide or high in the file's header");
    if (uint64_t{h.width} * h.height > l.maxImagePixels)
        return limitExceeded("maxImagePixels", l.maxImagePixels, uint64_t{h.width} * h.height,
                             "pixels in the file's header");
    if (h.width != im.width || h.height != im.height)
        return invalid("the file is " + std::to_string(h.width) + " x " + std::to_string(h.height) +
                       ", the image says " + std::to_string(im.width) + " x " +
                       std::to_string(im.height));
    const bool alpha = im.hasAlpha && !im.isMask;
    if (h.colorComponents != components || h.hasAlpha != alpha)
        return invalid("the file has " + std::to_string(h.colorComponents) + " color components" +
                       (h.hasAlpha ? " and alpha" : "") + ", the image says " +
                       std::to_string(components) + (alpha ? " and alpha" : ""));
    if (!im.isMask) {
        // Device spaces match what the file holds; an ICC space of as many components says
        // which profile the samples are in (an embedded profile is not read).
        const ColorSpaceKind kind = ctx.data.colorSpaces[im.space].kind;
        const bool device = kind == ColorSpaceKind::kGray || kind == ColorSpaceKind::kRGB ||
                            kind == ColorSpaceKind::kCMYK;
        if (!device && kind != ColorSpaceKind::kICC)
            return invalid("an encoded image's space must be a device or ICC space");
    }
    bytes = std::max<uint64_t>(im.pixels.size(), h.decodedBytes());
    return Status::ok();
}

Status validateImage(const ValidationContext& ctx, const Image& im, uint64_t& totalBytes) {
    const Limits& l = ctx.limits;
    if (!validBool(im.hasAlpha) || !validBool(im.isMask) || !validBool(im.interpolate))
        return invalid("flags corrupt");
    if (static_cast<uint8_t>(im.encoding) >= kImageEncodingCount)
        return invalid("encoding out of range");
    if (im.width < 1 || im.height < 1) return invalid("width and height must be >= 1");
    if (im.width > l.maxImageDimension || im.height > l.maxImageDimension)
        return limitExceeded("maxImageDimension", l.maxImageDimension,
                             std::max(im.width, im.height), "pixels wide or high");
    const uint64_t pixels = uint64_t{im.width} * im.height; // both <= 2^32: no overflow
    if (pixels > l.maxImagePixels)
        return limitExceeded("maxImagePixels", l.maxImagePixels, pixels, "pixels");
    if (!im.isMask && !inRange(im.space, ctx.data.colorSpaces.size()))
        return invalid("space out of range");
    const uint32_t components = imageComponents(ctx, im);
    TESSERA_RETURN_IF_ERROR(validateDecode(im, components));
    TESSERA_RETURN_IF_ERROR(validateSoftMaskImage(ctx, im));
    uint64_t bytes = 0;
    if (im.encoding == ImageEncoding::kRaw)
        TESSERA_RETURN_IF_ERROR(validateRawImage(im, components, bytes));
    else
        TESSERA_RETURN_IF_ERROR(validateEncodedImage(ctx, im, components, totalBytes, bytes));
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
