// validate(): the one gate between a draft DisplayListData and an immutable DisplayList.
// Checks run in an order where each relies only on what earlier ones proved: sizes before any
// work proportional to them, flat arrays before the records that index them, functions before
// the color spaces that use them, resources before the commands that refer to them.
#include "validate_internal.h"

namespace tessera::dl {
namespace detail {
namespace {

struct NamedArray {
    const char* what;
    size_t size;
};

} // namespace

Status validateCounts(const ValidationContext& ctx) {
    const DisplayListData& d = ctx.data;
    const Limits& l = ctx.limits;
    if (d.commands.size() > l.maxCommands)
        return limitExceeded("maxCommands", l.maxCommands, d.commands.size(), "commands");
    if (d.verbs.size() > l.maxVerbs)
        return limitExceeded("maxVerbs", l.maxVerbs, d.verbs.size(), "verbs");
    if (d.points.size() > l.maxPoints)
        return limitExceeded("maxPoints", l.maxPoints, d.points.size(), "points");
    const NamedArray arrays[] = {
        {"sub-lists", d.subLists.size()},
        {"paths", d.paths.size()},
        {"transforms", d.transforms.size()},
        {"paints", d.paints.size()},
        {"strokes", d.strokes.size()},
        {"groups", d.groups.size()},
        {"color spaces", d.colorSpaces.size()},
        {"functions", d.functions.size()},
        {"ICC profiles", d.iccProfiles.size()},
        {"soft masks", d.softMasks.size()},
        {"images", d.images.size()},
        {"shadings", d.shadings.size()},
        {"patterns", d.patterns.size()},
    };
    for (const NamedArray& a : arrays)
        if (a.size > l.maxResources)
            return limitExceeded("maxResources", l.maxResources, a.size, a.what);
    if (!finite(d.page) || d.page.isEmpty())
        return invalid("page rectangle must be finite and non-empty");
    return Status::ok();
}

Status validateFlatArrays(const ValidationContext& ctx) {
    const DisplayListData& d = ctx.data;
    for (size_t i = 0; i < d.verbs.size(); ++i)
        if (static_cast<uint8_t>(d.verbs[i]) > static_cast<uint8_t>(Verb::kClose))
            return invalid("verb " + std::to_string(i) +
                           " out of range: " + std::to_string(static_cast<unsigned>(d.verbs[i])));
    for (size_t i = 0; i < d.points.size(); ++i)
        if (!finite(d.points[i])) return invalid("point " + std::to_string(i) + " is not finite");
    for (size_t i = 0; i < d.floats.size(); ++i)
        if (!finite(d.floats[i])) return invalid("float " + std::to_string(i) + " is not finite");
    if (d.transforms.empty() || !(d.transforms[0] == Affine::identity()))
        return invalid("transform 0 must be the identity");
    for (size_t i = 0; i < d.transforms.size(); ++i)
        if (!d.transforms[i].isFinite())
            return invalid("transform " + std::to_string(i) + " is not finite");
    return Status::ok();
}

namespace {

Status validatePath(const DisplayListData& d, const PathRange& p) {
    if (!rangeInside(p.firstVerb, p.verbCount, d.verbs.size()))
        return invalid("verb range out of bounds");
    if (!rangeInside(p.firstPoint, p.pointCount, d.points.size()))
        return invalid("point range out of bounds");
    if (p.verbCount == 0) {
        if (p.pointCount != 0) return invalid("empty path has points");
        return Status::ok();
    }
    if (d.verbs[p.firstVerb] != Verb::kMoveTo) return invalid("first verb must be moveTo");
    uint64_t consumed = 0;
    for (uint32_t i = 0; i < p.verbCount; ++i)
        consumed += static_cast<uint64_t>(verbPointCount(d.verbs[p.firstVerb + i]));
    if (consumed != p.pointCount)
        return invalid("verbs consume " + std::to_string(consumed) + " points but the path has " +
                       std::to_string(p.pointCount));
    return Status::ok();
}

} // namespace

Status validatePaths(const ValidationContext& ctx) {
    const DisplayListData& d = ctx.data;
    // Paths may share ranges, so bound the work by the verbs and points they use together.
    uint64_t verbs = 0, points = 0;
    for (const PathRange& p : d.paths) {
        verbs += p.verbCount;
        points += p.pointCount;
    }
    if (verbs > ctx.limits.maxVerbs)
        return limitExceeded("maxVerbs", ctx.limits.maxVerbs, verbs, "verbs used by paths");
    if (points > ctx.limits.maxPoints)
        return limitExceeded("maxPoints", ctx.limits.maxPoints, points, "points used by paths");
    for (size_t i = 0; i < d.paths.size(); ++i)
        TESSERA_RETURN_IF_ERROR(
            withContext(validatePath(d, d.paths[i]), "path " + std::to_string(i) + ": "));
    return Status::ok();
}

namespace {

Status validateStroke(const ValidationContext& ctx, const StrokeStyle& s) {
    if (static_cast<uint8_t>(s.join) > static_cast<uint8_t>(LineJoin::kBevel))
        return invalid("line join out of range");
    if (static_cast<uint8_t>(s.cap) > static_cast<uint8_t>(LineCap::kSquare))
        return invalid("line cap out of range");
    if (!finite(s.width) || s.width < 0) return invalid("width must be finite and >= 0");
    if (!finite(s.miterLimit) || s.miterLimit < 1)
        return invalid("miterLimit must be finite and >= 1");
    if (!finite(s.dashPhase)) return invalid("dashPhase is not finite");
    if (s.dashCount > ctx.limits.maxDashes)
        return limitExceeded("maxDashes", ctx.limits.maxDashes, s.dashCount, "dashes");
    if (!rangeInside(s.firstDash, s.dashCount, ctx.data.floats.size()))
        return invalid("dash range out of bounds");
    double sum = 0;
    for (uint32_t i = 0; i < s.dashCount; ++i) {
        const float dash = ctx.data.floats[s.firstDash + i];
        if (dash < 0) return invalid("dash " + std::to_string(i) + " is negative");
        sum += dash;
    }
    if (s.dashCount > 0 && !(sum > 0)) return invalid("dash lengths sum to zero");
    return Status::ok();
}

} // namespace

Status validateStrokes(const ValidationContext& ctx) {
    for (size_t i = 0; i < ctx.data.strokes.size(); ++i)
        TESSERA_RETURN_IF_ERROR(withContext(validateStroke(ctx, ctx.data.strokes[i]),
                                            "stroke " + std::to_string(i) + ": "));
    return Status::ok();
}

/// DisplayList::memoryBytes(): every array of `d` and what its records own.
uint64_t memoryBytes(const DisplayListData& d) {
    const auto array = [](const auto& v) { return uint64_t(v.capacity()) * sizeof(v[0]); };
    uint64_t n = sizeof(d) + array(d.commands) + array(d.subLists) + array(d.verbs) +
                 array(d.points) + array(d.paths) + array(d.transforms) + array(d.floats) +
                 array(d.paints) + array(d.strokes) + array(d.groups) + array(d.colorSpaces) +
                 array(d.functions) + array(d.iccProfiles) + array(d.softMasks) + array(d.images) +
                 array(d.shadings) + array(d.patterns);
    for (const ColorSpace& cs : d.colorSpaces) {
        n += array(cs.colorants);
        for (const std::string& s : cs.colorants)
            n += s.capacity();
    }
    for (const SampledFunction& f : d.functions)
        n += array(f.domain) + array(f.size) + array(f.samples);
    for (const IccProfile& p : d.iccProfiles)
        n += array(p.bytes);
    for (const SoftMask& m : d.softMasks)
        n += array(m.backdrop);
    for (const Image& im : d.images)
        n += array(im.pixels) + array(im.decode);
    for (const Shading& s : d.shadings)
        n += array(s.meshPoints) + array(s.meshColors) + array(s.background);
    return n;
}

} // namespace detail

Result<DisplayList> validate(DisplayListData data, const Limits& limits) {
    using namespace detail;
    const ValidationContext ctx{data, limits};
    using Check = Status (*)(const ValidationContext&);
    static constexpr Check kChecks[] = {
        validateCounts,    validateFlatArrays,  validatePaths,       validateStrokes,
        validateFunctions, validateIccProfiles, validateColorSpaces, validatePaints,
        validateGroups,    validateSoftMasks,   validatePatterns,    validateImages,
        validateShadings,  validateCommands,
    };
    for (Check check : kChecks)
        TESSERA_RETURN_IF_ERROR(check(ctx));
    uint32_t mainNesting = 0;
    TESSERA_RETURN_IF_ERROR(validateCommandLists(ctx, mainNesting));
    const uint64_t bytes = memoryBytes(data);
    return DisplayList(std::make_shared<const DisplayListData>(std::move(data)), mainNesting,
                       limits, bytes);
}

} // namespace tessera::dl
