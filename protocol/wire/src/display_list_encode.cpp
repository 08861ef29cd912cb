// DisplayListData → DisplayList table (display_list_codec.h).
#include "display_list_codec.h"

#include <algorithm>

namespace tessera::wire::detail {
namespace {

using flatbuffers::FlatBufferBuilder;
using flatbuffers::Offset;
using flatbuffers::Vector;

// Points and transforms are plain float records on both sides: their bytes are copied as they
// are (little-endian host, checked in codec_internal.h).
static_assert(sizeof(fb::Point) == sizeof(dl::Point) && sizeof(fb::Affine) == sizeof(dl::Affine));

fb::Rect pack(const dl::Rect& r) { return fb::Rect(r.x0, r.y0, r.x1, r.y1); }
fb::Affine pack(const dl::Affine& m) { return fb::Affine(m.a, m.b, m.c, m.d, m.e, m.f); }
fb::SubList pack(const dl::SubList& s) { return fb::SubList(s.firstCommand, s.commandCount); }

fb::PathRange pack(const dl::PathRange& p) {
    return fb::PathRange(p.firstVerb, p.verbCount, p.firstPoint, p.pointCount);
}

fb::Command pack(const dl::Command& c) {
    return fb::Command(castEnum<fb::CommandTag>(c.tag), castEnum<fb::FillRule>(c.fillRule), c.path,
                       c.transform, c.paint, c.stroke, c.resource);
}

fb::StrokeStyle pack(const dl::StrokeStyle& s) {
    return fb::StrokeStyle(s.width, castEnum<fb::LineJoin>(s.join), castEnum<fb::LineCap>(s.cap),
                           s.miterLimit, s.firstDash, s.dashCount, s.dashPhase);
}

fb::Paint pack(const dl::Paint& p) {
    return fb::Paint(castEnum<fb::PaintKind>(p.kind), castEnum<fb::BlendMode>(p.blend), p.alpha,
                     p.space, p.firstComponent, p.shading, p.pattern, p.transform);
}

fb::Group pack(const dl::Group& g) {
    return fb::Group(g.isolated, g.knockout, castEnum<fb::BlendMode>(g.blend), g.opacity,
                     g.softMask, g.colorSpace, pack(g.bounds));
}

fb::TilingPattern pack(const dl::TilingPattern& p) {
    return fb::TilingPattern(p.cell, pack(p.bbox), p.xStep, p.yStep, pack(p.matrix), p.colored);
}

/// A vector of schema structs converted one by one with pack(); no field when empty.
template <typename Fb, typename T>
Offset<Vector<const Fb*>> packed(FlatBufferBuilder& b, const std::vector<T>& in) {
    if (in.empty()) return 0;
    return b.CreateVectorOfNativeStructs<Fb, T>(in.data(), in.size(), &pack);
}

/// A vector of schema structs whose bytes equal those of `T`.
template <typename Fb, typename T>
Offset<Vector<const Fb*>> copied(FlatBufferBuilder& b, const std::vector<T>& in) {
    static_assert(sizeof(Fb) == sizeof(T) && std::is_trivially_copyable_v<T>);
    if (in.empty()) return 0;
    return b.CreateVectorOfStructs(reinterpret_cast<const Fb*>(in.data()), in.size());
}

Offset<Vector<fb::Verb>> verbs(FlatBufferBuilder& b, const std::vector<dl::Verb>& in) {
    if (in.empty()) return 0;
    uint8_t* out = nullptr;
    const auto offset = b.CreateUninitializedVector(in.size(), 1, &out);
    std::memcpy(out, in.data(), in.size());
    return Offset<Vector<fb::Verb>>(offset);
}

/// Builds each record's table with `make(record, index)` (children first, as FlatBuffers
/// requires), then the vector of their offsets.
template <typename Table, typename T, typename Make>
Offset<Vector<Offset<Table>>> tables(FlatBufferBuilder& b, const std::vector<T>& in, Make make) {
    if (in.empty()) return 0;
    std::vector<Offset<Table>> offsets;
    offsets.reserve(in.size());
    for (size_t i = 0; i < in.size(); ++i)
        offsets.push_back(make(in[i], i));
    return b.CreateVector(offsets);
}

bool omitted(const std::vector<bool>& flags, size_t index) {
    return index < flags.size() && flags[index];
}

Offset<fb::ColorSpace> colorSpace(FlatBufferBuilder& b, const dl::ColorSpace& cs) {
    const auto colorants = stringsOrNone(b, cs.colorants);
    return fb::CreateColorSpace(b, castEnum<fb::ColorSpaceKind>(cs.kind), cs.components, colorants,
                                cs.alternate, cs.tintTransform, cs.iccProfile);
}

Offset<fb::SampledFunction> function(FlatBufferBuilder& b, const dl::SampledFunction& f) {
    const auto domain = vectorOrNone(b, f.domain);
    const auto size = vectorOrNone(b, f.size);
    const auto samples = vectorOrNone(b, f.samples);
    return fb::CreateSampledFunction(b, f.inputs, f.outputs, domain, size, samples);
}

Offset<fb::SoftMask> softMask(FlatBufferBuilder& b, const dl::SoftMask& m) {
    const auto backdrop = vectorOrNone(b, m.backdrop);
    return fb::CreateSoftMask(b, castEnum<fb::SoftMaskKind>(m.kind), m.content, m.backdropSpace,
                              backdrop, m.transfer);
}

Offset<fb::Image> image(FlatBufferBuilder& b, const dl::Image& im, bool omitPixels) {
    const auto pixels = omitPixels ? 0 : vectorOrNone(b, im.pixels);
    const auto decode = vectorOrNone(b, im.decode);
    return fb::CreateImage(b, im.width, im.height, im.space, im.hasAlpha, im.isMask, im.interpolate,
                           pixels, im.bitsPerComponent, decode,
                           castEnum<fb::ImageEncoding>(im.encoding), im.softMask);
}

Offset<fb::Shading> shading(FlatBufferBuilder& b, const dl::Shading& s) {
    const auto points = copied<fb::Point>(b, s.meshPoints);
    const auto colors = vectorOrNone(b, s.meshColors);
    const auto background = vectorOrNone(b, s.background);
    const fb::ShadingGeometry geometry(flatbuffers::span<const float, 6>(s.coords),
                                       flatbuffers::span<const float, 4>(s.domain));
    const fb::Affine matrix = pack(s.functionMatrix);
    const fb::Rect bbox = pack(s.bbox);
    return fb::CreateShading(b, castEnum<fb::ShadingKind>(s.kind), s.space, &geometry, s.extend[0],
                             s.extend[1], &matrix, s.function, points, colors, s.verticesPerRow,
                             background, &bbox);
}

/// The resource tables, built before the DisplayList table starts.
struct ResourceTables {
    Offset<Vector<Offset<fb::ColorSpace>>> colorSpaces;
    Offset<Vector<Offset<fb::SampledFunction>>> functions;
    Offset<Vector<Offset<fb::IccProfile>>> iccProfiles;
    Offset<Vector<Offset<fb::SoftMask>>> softMasks;
    Offset<Vector<Offset<fb::Image>>> images;
    Offset<Vector<Offset<fb::Shading>>> shadings;
};

ResourceTables resourceTables(FlatBufferBuilder& b, const dl::DisplayListData& d,
                              const OmittedBytes& omit) {
    ResourceTables t;
    t.colorSpaces = tables<fb::ColorSpace>(
        b, d.colorSpaces, [&](const dl::ColorSpace& cs, size_t) { return colorSpace(b, cs); });
    t.functions = tables<fb::SampledFunction>(
        b, d.functions, [&](const dl::SampledFunction& f, size_t) { return function(b, f); });
    t.iccProfiles =
        tables<fb::IccProfile>(b, d.iccProfiles, [&](const dl::IccProfile& p, size_t i) {
            const auto bytes = omitted(omit.profileBytes, i) ? 0 : vectorOrNone(b, p.bytes);
            return fb::CreateIccProfile(b, p.components, bytes);
        });
    t.softMasks = tables<fb::SoftMask>(
        b, d.softMasks, [&](const dl::SoftMask& m, size_t) { return softMask(b, m); });
    t.images = tables<fb::Image>(b, d.images, [&](const dl::Image& im, size_t i) {
        return image(b, im, omitted(omit.imagePixels, i));
    });
    t.shadings = tables<fb::Shading>(b, d.shadings,
                                     [&](const dl::Shading& s, size_t) { return shading(b, s); });
    return t;
}

uint64_t vectorBound(uint64_t count, uint64_t elementBytes) {
    return count * elementBytes + 16; // length field and alignment padding
}

} // namespace

uint64_t encodedSizeBound(const dl::DisplayListData& d) {
    constexpr uint64_t kTable = 160; // vtable, fields and offset of one resource table
    uint64_t n = 1024 + vectorBound(d.commands.size(), sizeof(fb::Command)) +
                 vectorBound(d.subLists.size(), sizeof(fb::SubList)) +
                 vectorBound(d.verbs.size(), 1) + vectorBound(d.points.size(), sizeof(fb::Point)) +
                 vectorBound(d.paths.size(), sizeof(fb::PathRange)) +
                 vectorBound(d.transforms.size(), sizeof(fb::Affine)) +
                 vectorBound(d.floats.size(), 4) + vectorBound(d.paints.size(), sizeof(fb::Paint)) +
                 vectorBound(d.paints.size(), 1) +
                 vectorBound(d.strokes.size(), sizeof(fb::StrokeStyle)) +
                 vectorBound(d.groups.size(), sizeof(fb::Group)) +
                 vectorBound(d.patterns.size(), sizeof(fb::TilingPattern));
    for (const dl::ColorSpace& cs : d.colorSpaces) {
        n += kTable + vectorBound(cs.colorants.size(), 4);
        for (const std::string& s : cs.colorants)
            n += vectorBound(s.size() + 1, 1);
    }
    for (const dl::SampledFunction& f : d.functions)
        n += kTable + vectorBound(f.domain.size(), 4) + vectorBound(f.size.size(), 4) +
             vectorBound(f.samples.size(), 4);
    for (const dl::IccProfile& p : d.iccProfiles)
        n += kTable + vectorBound(p.bytes.size(), 1);
    for (const dl::SoftMask& m : d.softMasks)
        n += kTable + vectorBound(m.backdrop.size(), 4);
    for (const dl::Image& im : d.images)
        n += kTable + vectorBound(im.pixels.size(), 1) + vectorBound(im.decode.size(), 4);
    for (const dl::Shading& s : d.shadings)
        n += kTable + sizeof(fb::ShadingGeometry) + vectorBound(s.meshPoints.size(), 8) +
             vectorBound(s.meshColors.size(), 4) + vectorBound(s.background.size(), 4);
    return n;
}

Offset<fb::DisplayList> encodeDisplayListTable(FlatBufferBuilder& b, const dl::DisplayListData& d,
                                               const OmittedBytes& omit) {
    const ResourceTables resources = resourceTables(b, d, omit);
    const auto commands = packed<fb::Command>(b, d.commands);
    const auto subLists = packed<fb::SubList>(b, d.subLists);
    const auto verbVector = verbs(b, d.verbs);
    const auto points = copied<fb::Point>(b, d.points);
    const auto paths = packed<fb::PathRange>(b, d.paths);
    const auto transforms = copied<fb::Affine>(b, d.transforms);
    const auto floats = vectorOrNone(b, d.floats);
    const auto paints = packed<fb::Paint>(b, d.paints);
    flatbuffers::Offset<flatbuffers::Vector<uint8_t>> overprint;
    if (std::any_of(d.paints.begin(), d.paints.end(), [](const dl::Paint& p) {
            return p.overprint || p.overprintMode != 0 || !p.antialias;
        })) {
        std::vector<uint8_t> flags;
        flags.reserve(d.paints.size());
        for (const dl::Paint& p : d.paints)
            flags.push_back(uint8_t((p.overprint ? 1 : 0) | (p.overprintMode != 0 ? 2 : 0) |
                                    (p.antialias ? 0 : 4)));
        overprint = b.CreateVector(flags);
    }
    const auto strokes = packed<fb::StrokeStyle>(b, d.strokes);
    const auto groups = packed<fb::Group>(b, d.groups);
    const auto patterns = packed<fb::TilingPattern>(b, d.patterns);
    const fb::Rect page = pack(d.page);
    const fb::SubList main = pack(d.main);
    return fb::CreateDisplayList(b, &page, commands, &main, subLists, verbVector, points, paths,
                                 transforms, floats, paints, strokes, groups, resources.colorSpaces,
                                 resources.functions, resources.iccProfiles, resources.softMasks,
                                 resources.images, resources.shadings, patterns, d.outputIntent,
                                 d.paperBackdrop, overprint);
}

} // namespace tessera::wire::detail
