// The JSON reader for functions, ICC profiles, color spaces, soft masks, images, shadings and
// tiling patterns.
#include "json_defaults.h"
#include "json_read_internal.h"
#include "names_internal.h"

#include <algorithm>

namespace tessera::dl::detail {
namespace {

Status readUints(const Json& j, const std::string& path, uint32_t maxColorants,
                 std::vector<uint32_t>& out) {
    TESSERA_RETURN_IF_ERROR(checkArray(j, path, maxColorants, "maxColorants"));
    for (size_t i = 0; i < j.size(); ++i) {
        uint32_t v = 0;
        TESSERA_RETURN_IF_ERROR(toUint(j[i], elementPath(path, i), v));
        out.push_back(v);
    }
    return Status::ok();
}

Status readFunction(const ReadContext& ctx, const Json& j, const std::string& path,
                    SampledFunction& f) {
    ObjectReader r(j, path);
    r.count("inputs", f.inputs).count("outputs", f.outputs);
    if (!r.ok()) return r.finish();
    f.domain = defaultDomain(std::min(f.inputs, ctx.limits.maxColorants));
    r.floats("domain", f.domain, 2 * size_t{ctx.limits.maxColorants}, "maxColorants");
    if (const Json* size = r.get("size"))
        r.fail(readUints(*size, r.pathOf("size"), ctx.limits.maxColorants, f.size));
    r.floats("samples", f.samples, ctx.limits.maxFunctionSamples, "maxFunctionSamples");
    return r.finish();
}

Status readIccProfile(const Json& j, const std::string& path, IccProfile& p) {
    ObjectReader r(j, path);
    r.count("components", p.components);
    if (const Json* bytes = r.get("base64"))
        r.fail(toBytes(*bytes, r.pathOf("base64"), p.bytes, UINT64_MAX, "profile size"));
    return r.finish();
}

Status readColorant(const Json& j, const std::string& path, std::string& out) {
    if (j.is_string()) return toString(j, path, out);
    ObjectReader r(j, path);
    std::vector<uint8_t> bytes;
    if (const Json* b = r.require("base64").get("base64"))
        r.fail(toBytes(*b, r.pathOf("base64"), bytes, UINT64_MAX, "name size"));
    out.assign(bytes.begin(), bytes.end());
    return r.finish();
}

Status readColorSpace(const ReadContext& ctx, const Json& j, const std::string& path,
                      ColorSpace& cs) {
    cs = ColorSpace{};
    ObjectReader r(j, path);
    r.require("kind").name("kind", cs.kind, 0, 5, colorSpaceKindName);
    if (const Json* names = r.get("colorants"))
        r.fail(readArray(names, r.pathOf("colorants"), ctx.limits.maxColorants, "maxColorants",
                         cs.colorants, readColorant));
    r.index("alternate", cs.alternate).index("tintTransform", cs.tintTransform);
    r.index("iccProfile", cs.iccProfile);
    cs.components = derivedComponents(cs, ctx.data.iccProfiles);
    r.count("components", cs.components);
    return r.finish();
}

Status readSoftMask(const ReadContext& ctx, const Json& j, const std::string& path, SoftMask& m) {
    ObjectReader r(j, path);
    r.name("kind", m.kind, 0, 2, softMaskKindName).index("content", m.content);
    r.index("backdropSpace", m.backdropSpace).index("transfer", m.transfer);
    r.floats("backdrop", m.backdrop, ctx.limits.maxColorants, "maxColorants");
    return r.finish();
}

Status readPixels(const ReadContext& ctx, ObjectReader& r, Image& im) {
    const Json* base64 = r.get("base64");
    const Json* pixels = r.get("pixels");
    if (base64 && pixels) return parseError(r.path(), "give either base64 or pixels, not both");
    if (base64)
        return toBytes(*base64, r.pathOf("base64"), im.pixels, ctx.limits.maxImageBytes,
                       "maxImageBytes");
    if (!pixels) return Status::ok();
    const std::string path = r.pathOf("pixels");
    TESSERA_RETURN_IF_ERROR(checkArray(*pixels, path, ctx.limits.maxImageBytes, "maxImageBytes"));
    im.pixels.reserve(pixels->size());
    for (size_t i = 0; i < pixels->size(); ++i) {
        uint32_t v = 0;
        TESSERA_RETURN_IF_ERROR(toUint((*pixels)[i], elementPath(path, i), v));
        if (v > 255) return parseError(elementPath(path, i), "expected a byte (0..255)");
        im.pixels.push_back(static_cast<uint8_t>(v));
    }
    return Status::ok();
}

Status readImage(const ReadContext& ctx, const Json& j, const std::string& path, Image& im) {
    ObjectReader r(j, path);
    r.count("width", im.width).count("height", im.height).index("space", im.space);
    r.boolean("hasAlpha", im.hasAlpha).boolean("isMask", im.isMask);
    r.boolean("interpolate", im.interpolate).count("bitsPerComponent", im.bitsPerComponent);
    r.floats("decode", im.decode, 2 * size_t{ctx.limits.maxColorants}, "maxColorants");
    r.name("encoding", im.encoding, 0, kImageEncodingCount - 1, imageEncodingName);
    r.index("softMask", im.softMask);
    if (r.ok()) r.fail(readPixels(ctx, r, im));
    return r.finish();
}

/// Up to `out.size()` numbers, at least `minCount`; the rest keep their values.
template <size_t N>
Status readPrefix(const Json& j, const std::string& path, std::array<float, N>& out,
                  size_t minCount) {
    std::vector<float> values;
    TESSERA_RETURN_IF_ERROR(toFloats(j, path, values, N));
    if (values.size() < minCount || (N == 4 && values.size() == 3))
        return parseError(path, "wrong number of entries");
    std::copy(values.begin(), values.end(), out.begin());
    return Status::ok();
}

Status readExtend(const Json& j, const std::string& path, std::array<bool, 2>& out) {
    if (!j.is_array() || j.size() != 2) return parseError(path, "expected [bool, bool]");
    for (size_t i = 0; i < 2; ++i)
        TESSERA_RETURN_IF_ERROR(toBool(j[i], elementPath(path, i), out[i]));
    return Status::ok();
}

Status readMeshPoints(const ReadContext& ctx, const Json& j, const std::string& path,
                      std::vector<Point>& out) {
    TESSERA_RETURN_IF_ERROR(
        checkArray(j, path, 2 * uint64_t{ctx.limits.maxMeshVertices}, "maxMeshVertices"));
    if (j.size() % 2 != 0) return parseError(path, "expected x, y pairs");
    std::vector<float> xy;
    TESSERA_RETURN_IF_ERROR(toFloats(j, path, xy, j.size()));
    out.reserve(xy.size() / 2);
    for (size_t i = 0; i < xy.size(); i += 2)
        out.push_back({xy[i], xy[i + 1]});
    return Status::ok();
}

Status readShading(const ReadContext& ctx, const Json& j, const std::string& path, Shading& s) {
    ObjectReader r(j, path);
    const auto kindName = [](ShadingKind k) { return shadingKindName(k); };
    r.name("kind", s.kind, 1, 7, kindName).index("space", s.space).index("function", s.function);
    r.affine("functionMatrix", s.functionMatrix).count("verticesPerRow", s.verticesPerRow);
    r.rect("bbox", s.bbox)
        .floats("background", s.background, ctx.limits.maxColorants, "maxColorants");
    // Colors: at most maxColorants per mesh point (or corner, 4 per 12 points).
    const size_t maxColors = size_t{ctx.limits.maxMeshVertices} * ctx.limits.maxColorants;
    r.floats("meshColors", s.meshColors, maxColors, "maxMeshVertices × maxColorants");
    if (const Json* v = r.get("coords")) r.fail(readPrefix(*v, r.pathOf("coords"), s.coords, 0));
    if (const Json* v = r.get("domain")) r.fail(readPrefix(*v, r.pathOf("domain"), s.domain, 2));
    if (const Json* v = r.get("extend")) r.fail(readExtend(*v, r.pathOf("extend"), s.extend));
    if (const Json* v = r.get("meshPoints"))
        r.fail(readMeshPoints(ctx, *v, r.pathOf("meshPoints"), s.meshPoints));
    return r.finish();
}

Status readPattern(const Json& j, const std::string& path, TilingPattern& p) {
    ObjectReader r(j, path);
    r.index("cell", p.cell).rect("bbox", p.bbox).number("xStep", p.xStep);
    r.number("yStep", p.yStep).affine("matrix", p.matrix).boolean("colored", p.colored);
    return r.finish();
}

template <typename T, typename Fn>
Status readResources(ReadContext& ctx, const Json* j, const char* key, std::vector<T>& out,
                     Fn&& fn) {
    return readArray(
        j, key, ctx.limits.maxResources, "maxResources", out,
        [&](const Json& e, const std::string& path, T& item) { return fn(e, path, item); });
}

} // namespace

Status readFunctions(ReadContext& ctx, const Json* j) {
    return readResources(ctx, j, "functions", ctx.data.functions,
                         [&](const Json& e, const std::string& p, SampledFunction& f) {
                             return readFunction(ctx, e, p, f);
                         });
}

Status readIccProfiles(ReadContext& ctx, const Json* j) {
    return readResources(ctx, j, "iccProfiles", ctx.data.iccProfiles, readIccProfile);
}

Status readColorSpaces(ReadContext& ctx, const Json* j) {
    // The first entry is id 3, after the implicit device spaces.
    const uint64_t room = ctx.limits.maxResources > 3 ? ctx.limits.maxResources - 3 : 0;
    return readArray(j, "colorSpaces", room, "maxResources", ctx.data.colorSpaces,
                     [&](const Json& e, const std::string& p, ColorSpace& cs) {
                         return readColorSpace(ctx, e, p, cs);
                     });
}

Status readSoftMasks(ReadContext& ctx, const Json* j) {
    return readResources(ctx, j, "softMasks", ctx.data.softMasks,
                         [&](const Json& e, const std::string& p, SoftMask& m) {
                             return readSoftMask(ctx, e, p, m);
                         });
}

Status readImages(ReadContext& ctx, const Json* j) {
    return readResources(
        ctx, j, "images", ctx.data.images,
        [&](const Json& e, const std::string& p, Image& im) { return readImage(ctx, e, p, im); });
}

Status readShadings(ReadContext& ctx, const Json* j) {
    return readResources(
        ctx, j, "shadings", ctx.data.shadings,
        [&](const Json& e, const std::string& p, Shading& s) { return readShading(ctx, e, p, s); });
}

Status readPatterns(ReadContext& ctx, const Json* j) {
    return readResources(ctx, j, "patterns", ctx.data.patterns, readPattern);
}

} // namespace tessera::dl::detail
