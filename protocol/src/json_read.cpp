// readJson(): the document, paths, commands, transforms, paints, strokes and groups. Other
// resources are in json_read_resources.cpp. nlohmann::json throws; every exception is caught
// here and becomes a Status.
#include "json_read_internal.h"
#include "names_internal.h"
#include "tessera/dl/json.h"

#include <charconv>
#include <new>

namespace tessera::dl {
namespace detail {
namespace {

bool isPathSeparator(char c) { return c == ' ' || c == ',' || c == '\t' || c == '\n' || c == '\r'; }

std::optional<Verb> verbFromLetter(char c) {
    for (int v = 0; v <= static_cast<int>(Verb::kClose); ++v)
        if (verbLetter(static_cast<Verb>(v)) == c) return static_cast<Verb>(v);
    return std::nullopt;
}

/// Parses "M x y L x y Q x y x y C x y x y x y Z": one letter per segment, absolute
/// coordinates. from_chars rounds each number straight to float, so the text is exact.
Status parsePathText(std::string_view text, const std::string& path, DisplayListData& d) {
    size_t pos = 0;
    const auto skip = [&] {
        while (pos < text.size() && isPathSeparator(text[pos]))
            ++pos;
    };
    const auto at = [&](const char* what) {
        return parseError(path, "at offset " + std::to_string(pos) + ": expected " + what);
    };
    for (skip(); pos < text.size(); skip()) {
        const auto verb = verbFromLetter(text[pos]);
        if (!verb) return at("M, L, Q, C or Z");
        ++pos;
        d.verbs.push_back(*verb);
        for (int k = 0; k < verbPointCount(*verb); ++k) {
            float xy[2];
            for (float& v : xy) {
                skip();
                const auto res = std::from_chars(text.data() + pos, text.data() + text.size(), v);
                if (res.ec != std::errc() || !std::isfinite(v)) return at("a finite number");
                pos = static_cast<size_t>(res.ptr - text.data());
                if (pos < text.size() && !isPathSeparator(text[pos]) && !verbFromLetter(text[pos]))
                    return at("a separator");
            }
            d.points.push_back({xy[0], xy[1]});
        }
    }
    return Status::ok();
}

Status readCompactPath(ReadContext& ctx, const Json& j, const std::string& path, PathRange& out) {
    if (!j.is_string()) return parseError(path, "expected path string");
    DisplayListData& d = ctx.data;
    out.firstVerb = static_cast<uint32_t>(d.verbs.size());
    out.firstPoint = static_cast<uint32_t>(d.points.size());
    TESSERA_RETURN_IF_ERROR(parsePathText(j.get_ref<const std::string&>(), path, d));
    if (d.verbs.size() > ctx.limits.maxVerbs)
        return Status(ErrorCode::kLimitExceeded,
                      "maxVerbs (" + std::to_string(ctx.limits.maxVerbs) + ") exceeded at " + path);
    if (d.points.size() > ctx.limits.maxPoints)
        return Status(ErrorCode::kLimitExceeded, "maxPoints (" +
                                                     std::to_string(ctx.limits.maxPoints) +
                                                     ") exceeded at " + path);
    out.verbCount = static_cast<uint32_t>(d.verbs.size() - out.firstVerb);
    out.pointCount = static_cast<uint32_t>(d.points.size() - out.firstPoint);
    return Status::ok();
}

Status readExplicitPath(const Json& j, const std::string& path, PathRange& out) {
    if (!j.is_array() || j.size() != 4)
        return parseError(path, "expected [firstVerb, verbCount, firstPoint, pointCount]");
    uint32_t v[4];
    for (size_t i = 0; i < 4; ++i)
        TESSERA_RETURN_IF_ERROR(toUint(j[i], elementPath(path, i), v[i]));
    out = {v[0], v[1], v[2], v[3]};
    return Status::ok();
}

Status readPathArrays(ReadContext& ctx, ObjectReader& top) {
    DisplayListData& d = ctx.data;
    if (const Json* verbs = top.get("verbs")) {
        if (!verbs->is_string()) return parseError("verbs", "expected string");
        const auto& text = verbs->get_ref<const std::string&>();
        if (text.size() > ctx.limits.maxVerbs)
            return Status(ErrorCode::kLimitExceeded,
                          "maxVerbs (" + std::to_string(ctx.limits.maxVerbs) +
                              ") exceeded: " + std::to_string(text.size()) + " verbs");
        d.verbs.reserve(text.size());
        for (size_t i = 0; i < text.size(); ++i) {
            const auto verb = verbFromLetter(text[i]);
            if (!verb) return parseError(elementPath("verbs", i), "expected M, L, Q, C or Z");
            d.verbs.push_back(*verb);
        }
    }
    if (const Json* points = top.get("points")) {
        TESSERA_RETURN_IF_ERROR(
            checkArray(*points, "points", 2 * uint64_t{ctx.limits.maxPoints}, "maxPoints"));
        if (points->size() % 2 != 0) return parseError("points", "expected x, y pairs");
        std::vector<float> xy;
        TESSERA_RETURN_IF_ERROR(toFloats(*points, "points", xy, points->size()));
        for (size_t i = 0; i < xy.size(); i += 2)
            d.points.push_back({xy[i], xy[i + 1]});
    }
    return readArray(top.get("paths"), "paths", ctx.limits.maxResources, "maxResources", d.paths,
                     [&](const Json& j, const std::string& path, PathRange& out) {
                         return ctx.explicitPaths ? readExplicitPath(j, path, out)
                                                  : readCompactPath(ctx, j, path, out);
                     });
}

Status readPaint(ReadContext& ctx, const Json& j, const std::string& path, Paint& p) {
    ObjectReader r(j, path);
    r.name("kind", p.kind, 0, 2, paintKindName).index("space", p.space).number("alpha", p.alpha);
    r.name("blend", p.blend, 0, kBlendModeCount - 1, blendModeName);
    r.index("shading", p.shading).index("pattern", p.pattern).index("transform", p.transform);
    uint32_t mode = p.overprintMode;
    r.boolean("overprint", p.overprint)
        .boolean("antialias", p.antialias)
        .count("overprintMode", mode);
    p.overprintMode = uint8_t(std::min<uint32_t>(mode, 255));
    if (ctx.explicitFloats) {
        r.index("firstComponent", p.firstComponent);
    } else {
        std::vector<float> color;
        r.floats("color", color, ctx.limits.maxColorants, "maxColorants");
        p.firstComponent = static_cast<uint32_t>(ctx.data.floats.size());
        ctx.data.floats.insert(ctx.data.floats.end(), color.begin(), color.end());
    }
    return r.finish();
}

Status readStroke(ReadContext& ctx, const Json& j, const std::string& path, StrokeStyle& s) {
    ObjectReader r(j, path);
    r.number("width", s.width).name("join", s.join, 0, 2, lineJoinName);
    r.name("cap", s.cap, 0, 2, lineCapName).number("miterLimit", s.miterLimit);
    r.number("dashPhase", s.dashPhase);
    if (ctx.explicitFloats) {
        r.index("firstDash", s.firstDash).count("dashCount", s.dashCount);
    } else {
        std::vector<float> dashes;
        r.floats("dashes", dashes, ctx.limits.maxDashes, "maxDashes");
        s.firstDash = static_cast<uint32_t>(ctx.data.floats.size());
        s.dashCount = static_cast<uint32_t>(dashes.size());
        ctx.data.floats.insert(ctx.data.floats.end(), dashes.begin(), dashes.end());
    }
    return r.finish();
}

Status readGroup(const Json& j, const std::string& path, Group& g) {
    ObjectReader r(j, path);
    r.boolean("isolated", g.isolated).boolean("knockout", g.knockout);
    r.name("blend", g.blend, 0, kBlendModeCount - 1, blendModeName).number("opacity", g.opacity);
    r.index("softMask", g.softMask).index("colorSpace", g.colorSpace).rect("bounds", g.bounds);
    return r.finish();
}

const char* resourceKey(CommandTag tag) {
    switch (tag) {
    case CommandTag::kBeginGroup: return "group";
    case CommandTag::kDrawImage:
    case CommandTag::kDrawImageMask: return "image";
    default: return "resource";
    }
}

Status readCommand(const Json& j, const std::string& path, Command& c) {
    ObjectReader r(j, path);
    r.require("op").name("op", c.tag, 0, kCommandTagCount - 1, commandTagName);
    r.index("path", c.path).index("transform", c.transform);
    r.name("rule", c.fillRule, 0, 1, fillRuleName);
    r.index("stroke", c.stroke).index("paint", c.paint).index(resourceKey(c.tag), c.resource);
    return r.finish();
}

Status readCommandArray(ReadContext& ctx, const Json* j, const std::string& path, SubList& list) {
    std::vector<Command>& commands = ctx.data.commands;
    list.firstCommand = static_cast<uint32_t>(commands.size());
    if (j) {
        const uint64_t room =
            ctx.limits.maxCommands - std::min<uint64_t>(commands.size(), ctx.limits.maxCommands);
        TESSERA_RETURN_IF_ERROR(checkArray(*j, path, room, "maxCommands"));
    }
    TESSERA_RETURN_IF_ERROR(readArray(j, path, UINT64_MAX, "", commands, readCommand));
    list.commandCount = static_cast<uint32_t>(commands.size() - list.firstCommand);
    return Status::ok();
}

Status readRange(const Json& j, const std::string& path, SubList& list) {
    ObjectReader r(j, path);
    r.require("first").count("first", list.firstCommand);
    r.require("count").count("count", list.commandCount);
    return r.finish();
}

Status readCommandLists(ReadContext& ctx, ObjectReader& top) {
    DisplayListData& d = ctx.data;
    if (ctx.explicitCommands) {
        SubList all;
        TESSERA_RETURN_IF_ERROR(readCommandArray(ctx, top.get("commands"), "commands", all));
        const Json* main = top.get("main");
        if (main) TESSERA_RETURN_IF_ERROR(readRange(*main, "main", d.main));
        return readArray(top.get("subLists"), "subLists", ctx.limits.maxResources, "maxResources",
                         d.subLists, readRange);
    }
    TESSERA_RETURN_IF_ERROR(readCommandArray(ctx, top.get("commands"), "commands", d.main));
    return readArray(top.get("subLists"), "subLists", ctx.limits.maxResources, "maxResources",
                     d.subLists, [&](const Json& j, const std::string& path, SubList& list) {
                         ObjectReader r(j, path);
                         const Json* commands = r.get("commands");
                         TESSERA_RETURN_IF_ERROR(r.finish());
                         return readCommandArray(ctx, commands, childPath(path, "commands"), list);
                     });
}

Status readRecords(ReadContext& ctx, ObjectReader& top) {
    DisplayListData& d = ctx.data;
    const uint64_t maxRes = ctx.limits.maxResources;
    TESSERA_RETURN_IF_ERROR(readArray(top.get("transforms"), "transforms", maxRes, "maxResources",
                                      d.transforms, toAffine));
    TESSERA_RETURN_IF_ERROR(readFunctions(ctx, top.get("functions")));
    TESSERA_RETURN_IF_ERROR(readIccProfiles(ctx, top.get("iccProfiles")));
    TESSERA_RETURN_IF_ERROR(readColorSpaces(ctx, top.get("colorSpaces")));
    if (const Json* floats = top.get("floats"))
        TESSERA_RETURN_IF_ERROR(toFloats(*floats, "floats", d.floats, SIZE_MAX));
    TESSERA_RETURN_IF_ERROR(readPathArrays(ctx, top));
    // Compact layout appends paint colors, then dashes: the order the writer expects.
    TESSERA_RETURN_IF_ERROR(readArray(top.get("paints"), "paints", maxRes, "maxResources", d.paints,
                                      [&](const Json& j, const std::string& p, Paint& out) {
                                          return readPaint(ctx, j, p, out);
                                      }));
    TESSERA_RETURN_IF_ERROR(readArray(top.get("strokes"), "strokes", maxRes, "maxResources",
                                      d.strokes,
                                      [&](const Json& j, const std::string& p, StrokeStyle& out) {
                                          return readStroke(ctx, j, p, out);
                                      }));
    TESSERA_RETURN_IF_ERROR(
        readArray(top.get("groups"), "groups", maxRes, "maxResources", d.groups, readGroup));
    TESSERA_RETURN_IF_ERROR(readSoftMasks(ctx, top.get("softMasks")));
    TESSERA_RETURN_IF_ERROR(readImages(ctx, top.get("images")));
    TESSERA_RETURN_IF_ERROR(readShadings(ctx, top.get("shadings")));
    TESSERA_RETURN_IF_ERROR(readPatterns(ctx, top.get("patterns")));
    return readCommandLists(ctx, top);
}

Status readDocument(const Json& root, const Limits& limits, DisplayListData& data) {
    ObjectReader top(root, "");
    uint32_t version = 0;
    top.require("tessera").count("tessera", version).rect("page", data.page);
    top.index("outputIntent", data.outputIntent).boolean("paperBackdrop", data.paperBackdrop);
    if (!top.ok()) return top.finish();
    if (version != 1)
        return parseError("tessera", "unsupported version " + std::to_string(version));
    ReadContext ctx{limits, data};
    ctx.explicitFloats = root.contains("floats");
    ctx.explicitPaths = root.contains("verbs") || root.contains("points");
    ctx.explicitCommands = root.contains("main");
    top.fail(readRecords(ctx, top));
    return top.finish();
}

} // namespace
} // namespace detail

Result<DisplayList> readJson(std::string_view text, const Limits& limits) {
    using detail::Json;
    DisplayListData data;
    try {
        const Json root = Json::parse(text.begin(), text.end());
        TESSERA_RETURN_IF_ERROR(detail::readDocument(root, limits, data));
    } catch (const Json::exception& e) {
        return Status(ErrorCode::kParse, std::string("JSON: ") + e.what());
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory, "out of memory reading JSON");
    } catch (const std::length_error&) {
        return Status(ErrorCode::kOutOfMemory, "out of memory reading JSON");
    }
    return validate(std::move(data), limits);
}

} // namespace tessera::dl
