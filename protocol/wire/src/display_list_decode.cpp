// DisplayList table → DisplayListData (display_list_codec.h). Every vector's length is checked
// against its dl::Limits bound (the validator's, or the bound implied by it) before anything is
// reserved for it, and every copied byte is charged to the decode budget. Values are copied as
// they come: range and consistency checks are dl::validate()'s, which runs on the result.
#include "display_list_codec.h"

namespace tessera::wire::detail {
namespace {

static_assert(sizeof(fb::Point) == sizeof(dl::Point) && sizeof(fb::Affine) == sizeof(dl::Affine));
static_assert(sizeof(fb::Verb) == sizeof(dl::Verb));
// The schema's enums carry the dl enums' values (display_list.fbs).
static_assert(uint8_t(fb::CommandTag::MAX) + 1 == dl::kCommandTagCount);
static_assert(uint8_t(fb::BlendMode::MAX) + 1 == dl::kBlendModeCount);
static_assert(uint8_t(fb::Verb::MAX) == uint8_t(dl::Verb::kClose));
static_assert(uint8_t(fb::ShadingKind::MAX) == uint8_t(dl::ShadingKind::kTensorPatch));
static_assert(uint8_t(fb::ColorSpaceKind::MAX) == uint8_t(dl::ColorSpaceKind::kICC));
static_assert(uint8_t(fb::ImageEncoding::MAX) + 1 == dl::kImageEncodingCount);

dl::Rect unpack(const fb::Rect& r) { return {r.x0(), r.y0(), r.x1(), r.y1()}; }
dl::Affine unpack(const fb::Affine& m) { return {m.a(), m.b(), m.c(), m.d(), m.e(), m.f()}; }

Status unpackCommand(const fb::Command* c, dl::Command& out) {
    out = {castEnum<dl::CommandTag>(c->tag()),
           castEnum<dl::FillRule>(c->fill_rule()),
           c->path(),
           c->transform(),
           c->paint(),
           c->stroke(),
           c->resource()};
    return Status::ok();
}

Status unpackSubList(const fb::SubList* s, dl::SubList& out) {
    out = {s->first_command(), s->command_count()};
    return Status::ok();
}

Status unpackPath(const fb::PathRange* p, dl::PathRange& out) {
    out = {p->first_verb(), p->verb_count(), p->first_point(), p->point_count()};
    return Status::ok();
}

Status unpackPaint(const fb::Paint* p, dl::Paint& out) {
    out = {castEnum<dl::PaintKind>(p->kind()),
           castEnum<dl::BlendMode>(p->blend()),
           p->alpha(),
           p->space(),
           p->first_component(),
           p->shading(),
           p->pattern(),
           p->transform(),
           false,
           0};
    return Status::ok();
}

Status unpackStroke(const fb::StrokeStyle* s, dl::StrokeStyle& out) {
    out = {s->width(),
           castEnum<dl::LineJoin>(s->join()),
           castEnum<dl::LineCap>(s->cap()),
           s->miter_limit(),
           s->first_dash(),
           s->dash_count(),
           s->dash_phase()};
    return Status::ok();
}

Status unpackGroup(const fb::Group* g, dl::Group& out) {
    out = {g->isolated(),      g->knockout(),  castEnum<dl::BlendMode>(g->blend()),
           g->opacity(),       g->soft_mask(), g->color_space(),
           unpack(g->bounds())};
    return Status::ok();
}

Status unpackPattern(const fb::TilingPattern* p, dl::TilingPattern& out) {
    out = {p->cell(),   unpack(p->bbox()),   p->x_step(),
           p->y_step(), unpack(p->matrix()), p->colored()};
    return Status::ok();
}

/// What the resource-table readers share.
struct Reader {
    const dl::Limits& limits;
    const DecodeLimits& decode;
    DecodeBudget& budget;
    uint64_t imageBytes = 0; ///< all images' pixel bytes so far (maxImageBytes is a total)

    template <typename E>
    Status floats(const flatbuffers::Vector<E>* in, uint64_t limit, const char* limitName,
                  const char* what, std::vector<float>& out) {
        return copyBytes(in, limit, limitName, what, budget, out);
    }

    Status colorSpace(const fb::ColorSpace* in, dl::ColorSpace& out) {
        out.kind = castEnum<dl::ColorSpaceKind>(in->kind());
        out.components = in->components();
        out.alternate = in->alternate();
        out.tintTransform = in->tint_transform();
        out.iccProfile = in->icc_profile();
        return copyVector(in->colorants(), limits.maxColorants, "maxColorants", "colorants", budget,
                          out.colorants, [&](const flatbuffers::String* s, std::string& name) {
                              return copyString(s, kMaxFlatBufferBytes, "the payload size",
                                                "colorant", budget, name);
                          });
    }

    Status function(const fb::SampledFunction* in, dl::SampledFunction& out) {
        out.inputs = in->inputs();
        out.outputs = in->outputs();
        const uint64_t maxInputs = limits.maxColorants;
        TESSERA_RETURN_IF_ERROR(
            floats(in->domain(), 2 * maxInputs, "maxColorants", "domain values", out.domain));
        TESSERA_RETURN_IF_ERROR(
            copyBytes(in->size(), maxInputs, "maxColorants", "sizes", budget, out.size));
        return floats(in->samples(), limits.maxFunctionSamples, "maxFunctionSamples", "samples",
                      out.samples);
    }

    Status iccProfile(const fb::IccProfile* in, dl::IccProfile& out) {
        out.components = in->components();
        return copyBytes(in->bytes(), decode.maxIccProfileBytes, "maxIccProfileBytes",
                         "profile bytes", budget, out.bytes);
    }

    Status softMask(const fb::SoftMask* in, dl::SoftMask& out) {
        out.kind = castEnum<dl::SoftMaskKind>(in->kind());
        out.content = in->content();
        out.backdropSpace = in->backdrop_space();
        out.transfer = in->transfer();
        return floats(in->backdrop(), limits.maxColorants, "maxColorants", "backdrop components",
                      out.backdrop);
    }

    Status image(const fb::Image* in, dl::Image& out) {
        out.width = in->width();
        out.height = in->height();
        out.space = in->space();
        out.hasAlpha = in->has_alpha();
        out.isMask = in->is_mask();
        out.interpolate = in->interpolate();
        out.bitsPerComponent = in->bits_per_component();
        out.encoding = castEnum<dl::ImageEncoding>(in->encoding());
        out.softMask = in->soft_mask();
        TESSERA_RETURN_IF_ERROR(floats(in->decode(), 2 * uint64_t{limits.maxColorants},
                                       "maxColorants", "decode values", out.decode));
        const uint64_t room = limits.maxImageBytes - std::min(imageBytes, limits.maxImageBytes);
        if (in->pixels() != nullptr && in->pixels()->size() > room)
            return limitExceeded("maxImageBytes", limits.maxImageBytes,
                                 imageBytes + in->pixels()->size(), "image bytes in total");
        TESSERA_RETURN_IF_ERROR(
            copyBytes(in->pixels(), room, "maxImageBytes", "pixel bytes", budget, out.pixels));
        imageBytes += out.pixels.size();
        return Status::ok();
    }

    Status shading(const fb::Shading* in, dl::Shading& out);
};

Status Reader::shading(const fb::Shading* in, dl::Shading& out) {
    out.kind = castEnum<dl::ShadingKind>(in->kind());
    out.space = in->space();
    if (const fb::ShadingGeometry* g = in->geometry()) {
        for (size_t i = 0; i < out.coords.size(); ++i)
            out.coords[i] = g->coords()->Get(i);
        for (size_t i = 0; i < out.domain.size(); ++i)
            out.domain[i] = g->domain()->Get(i);
    }
    out.extend = {in->extend_start(), in->extend_end()};
    if (in->function_matrix() != nullptr) out.functionMatrix = unpack(*in->function_matrix());
    out.function = in->function();
    out.verticesPerRow = in->vertices_per_row();
    if (in->bbox() != nullptr) out.bbox = unpack(*in->bbox());
    const uint64_t maxVertices = limits.maxMeshVertices;
    TESSERA_RETURN_IF_ERROR(copyBytes(in->mesh_points(), maxVertices, "maxMeshVertices",
                                      "mesh points", budget, out.meshPoints));
    TESSERA_RETURN_IF_ERROR(floats(in->mesh_colors(), maxVertices * limits.maxColorants,
                                   "maxMeshVertices * maxColorants", "mesh color values",
                                   out.meshColors));
    return floats(in->background(), limits.maxColorants, "maxColorants", "background components",
                  out.background);
}

Status decodeResources(const fb::DisplayList& in, Reader& r, dl::DisplayListData& out) {
    const uint64_t maxRes = r.limits.maxResources;
    DecodeBudget& budget = r.budget;
    using CS = const fb::ColorSpace*;
    TESSERA_RETURN_IF_ERROR(
        copyVector(in.color_spaces(), maxRes, "maxResources", "colorSpaces", budget,
                   out.colorSpaces, [&](CS t, dl::ColorSpace& o) { return r.colorSpace(t, o); }));
    TESSERA_RETURN_IF_ERROR(copyVector(
        in.functions(), maxRes, "maxResources", "functions", budget, out.functions,
        [&](const fb::SampledFunction* t, dl::SampledFunction& o) { return r.function(t, o); }));
    TESSERA_RETURN_IF_ERROR(copyVector(
        in.icc_profiles(), maxRes, "maxResources", "iccProfiles", budget, out.iccProfiles,
        [&](const fb::IccProfile* t, dl::IccProfile& o) { return r.iccProfile(t, o); }));
    TESSERA_RETURN_IF_ERROR(
        copyVector(in.soft_masks(), maxRes, "maxResources", "softMasks", budget, out.softMasks,
                   [&](const fb::SoftMask* t, dl::SoftMask& o) { return r.softMask(t, o); }));
    TESSERA_RETURN_IF_ERROR(
        copyVector(in.images(), maxRes, "maxResources", "images", budget, out.images,
                   [&](const fb::Image* t, dl::Image& o) { return r.image(t, o); }));
    return copyVector(in.shadings(), maxRes, "maxResources", "shadings", budget, out.shadings,
                      [&](const fb::Shading* t, dl::Shading& o) { return r.shading(t, o); });
}

/// The bound on `floats`: color components of every paint plus every stroke's dashes, as the
/// validator's limits allow them (it has no limit of its own).
uint64_t maxFloats(const dl::Limits& l) {
    return uint64_t{l.maxResources} * (uint64_t{l.maxColorants} + l.maxDashes);
}

} // namespace

Status decodeDisplayListTable(const fb::DisplayList& in, const DecodeLimits& limits,
                              DecodeBudget& budget, dl::DisplayListData& out) {
    const dl::Limits& l = limits.displayList;
    const uint64_t maxRes = l.maxResources;
    if (in.page() != nullptr) out.page = unpack(*in.page());
    out.outputIntent = in.output_intent();
    out.paperBackdrop = in.paper_backdrop();
    if (in.main() != nullptr) out.main = {in.main()->first_command(), in.main()->command_count()};
    TESSERA_RETURN_IF_ERROR(copyVector(in.commands(), l.maxCommands, "maxCommands", "commands",
                                       budget, out.commands, unpackCommand));
    TESSERA_RETURN_IF_ERROR(copyVector(in.sub_lists(), maxRes, "maxResources", "subLists", budget,
                                       out.subLists, unpackSubList));
    TESSERA_RETURN_IF_ERROR(
        copyBytes(in.verbs(), l.maxVerbs, "maxVerbs", "verbs", budget, out.verbs));
    TESSERA_RETURN_IF_ERROR(
        copyBytes(in.points(), l.maxPoints, "maxPoints", "points", budget, out.points));
    TESSERA_RETURN_IF_ERROR(
        copyVector(in.paths(), maxRes, "maxResources", "paths", budget, out.paths, unpackPath));
    TESSERA_RETURN_IF_ERROR(
        copyBytes(in.transforms(), maxRes, "maxResources", "transforms", budget, out.transforms));
    TESSERA_RETURN_IF_ERROR(copyBytes(in.floats(), maxFloats(l),
                                      "maxResources * (maxColorants + maxDashes)", "floats", budget,
                                      out.floats));
    TESSERA_RETURN_IF_ERROR(
        copyVector(in.paints(), maxRes, "maxResources", "paints", budget, out.paints, unpackPaint));
    if (const auto* overprint = in.paint_overprint(); overprint != nullptr) {
        if (overprint->size() != out.paints.size())
            return Status(ErrorCode::kProtocol,
                          "paint_overprint has " + std::to_string(overprint->size()) +
                              " entries for " + std::to_string(out.paints.size()) + " paints");
        for (size_t i = 0; i < out.paints.size(); ++i) {
            out.paints[i].overprint = (overprint->Get(uint32_t(i)) & 1) != 0;
            out.paints[i].overprintMode = (overprint->Get(uint32_t(i)) & 2) != 0 ? 1 : 0;
            out.paints[i].antialias = (overprint->Get(uint32_t(i)) & 4) == 0;
        }
    }
    TESSERA_RETURN_IF_ERROR(copyVector(in.strokes(), maxRes, "maxResources", "strokes", budget,
                                       out.strokes, unpackStroke));
    TESSERA_RETURN_IF_ERROR(
        copyVector(in.groups(), maxRes, "maxResources", "groups", budget, out.groups, unpackGroup));
    TESSERA_RETURN_IF_ERROR(copyVector(in.patterns(), maxRes, "maxResources", "patterns", budget,
                                       out.patterns, unpackPattern));
    Reader reader{l, limits, budget};
    return decodeResources(in, reader, out);
}

} // namespace tessera::wire::detail
