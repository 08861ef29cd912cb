// writeJson(): the document, layout detection, and the path, command, paint, stroke and group
// records. Other resources are in json_write_resources.cpp.
#include "json_write_internal.h"
#include "names_internal.h"
#include "tessera/dl/json.h"

namespace tessera::dl {
namespace detail {

bool paintHasColor(const DisplayListData& d, const Paint& p) {
    return p.kind == PaintKind::kSolid ||
           (p.kind == PaintKind::kPattern && !d.patterns[p.pattern].colored);
}

void writeFloatArray(JsonTextWriter& w, std::span<const float> values) {
    w.beginArray(true);
    for (float v : values)
        w.value(v);
    w.endArray();
}

void writeRect(JsonTextWriter& w, const Rect& r) {
    const float v[4] = {r.x0, r.y0, r.x1, r.y1};
    writeFloatArray(w, v);
}

void writeAffine(JsonTextWriter& w, const Affine& m) {
    const float v[6] = {m.a, m.b, m.c, m.d, m.e, m.f};
    writeFloatArray(w, v);
}

void affineField(JsonTextWriter& w, const char* key, const Affine& m) {
    const Affine id;
    if (sameBits(m.a, id.a) && sameBits(m.b, id.b) && sameBits(m.c, id.c) && sameBits(m.d, id.d) &&
        sameBits(m.e, id.e) && sameBits(m.f, id.f))
        return;
    w.key(key);
    writeAffine(w, m);
}

namespace {

JsonLayout detectLayout(const DisplayListData& d) {
    JsonLayout layout;
    uint64_t next = d.main.commandCount;
    layout.compactCommands = d.main.firstCommand == 0;
    for (const SubList& list : d.subLists) {
        if (list.firstCommand != next) layout.compactCommands = false;
        next += list.commandCount;
    }
    layout.compactCommands = layout.compactCommands && next == d.commands.size();
    uint64_t verbs = 0, points = 0;
    for (const PathRange& p : d.paths) {
        if (p.firstVerb != verbs || p.firstPoint != points) layout.compactPaths = false;
        verbs += p.verbCount;
        points += p.pointCount;
    }
    layout.compactPaths =
        layout.compactPaths && verbs == d.verbs.size() && points == d.points.size();
    uint64_t floats = 0;
    for (const Paint& p : d.paints) {
        if (p.firstComponent != floats) layout.compactFloats = false;
        if (paintHasColor(d, p)) floats += d.colorSpaces[p.space].components;
    }
    for (const StrokeStyle& s : d.strokes) {
        if (s.firstDash != floats) layout.compactFloats = false;
        floats += s.dashCount;
    }
    layout.compactFloats = layout.compactFloats && floats == d.floats.size();
    return layout;
}

std::string pathText(const DisplayListData& d, const PathRange& p) {
    std::string text;
    uint32_t point = p.firstPoint;
    for (uint32_t i = 0; i < p.verbCount; ++i) {
        const Verb verb = d.verbs[p.firstVerb + i];
        if (!text.empty()) text += ' ';
        text += verbLetter(verb);
        for (int k = 0; k < verbPointCount(verb); ++k, ++point) {
            text += ' ';
            text += formatFloat(d.points[point].x);
            text += ' ';
            text += formatFloat(d.points[point].y);
        }
    }
    return text;
}

void writePaths(JsonTextWriter& w, const DisplayListData& d, const JsonLayout& layout) {
    if (!layout.compactPaths) {
        std::string verbs;
        verbs.reserve(d.verbs.size());
        for (Verb v : d.verbs)
            verbs += verbLetter(v);
        w.key("verbs");
        w.value(std::string_view(verbs));
        w.key("points");
        w.beginArray(true);
        for (Point p : d.points) {
            w.value(p.x);
            w.value(p.y);
        }
        w.endArray();
    }
    if (d.paths.empty()) return;
    w.key("paths");
    w.beginArray();
    for (const PathRange& p : d.paths) {
        if (layout.compactPaths) {
            w.value(std::string_view(pathText(d, p)));
            continue;
        }
        w.beginArray(true);
        for (uint32_t v : {p.firstVerb, p.verbCount, p.firstPoint, p.pointCount})
            w.value(uint64_t{v});
        w.endArray();
    }
    w.endArray();
}

void writeTransforms(JsonTextWriter& w, const DisplayListData& d) {
    if (d.transforms.size() <= 1) return;
    w.key("transforms");
    w.beginArray();
    for (size_t i = 1; i < d.transforms.size(); ++i)
        writeAffine(w, d.transforms[i]);
    w.endArray();
}

void writePaint(JsonTextWriter& w, const DisplayListData& d, const Paint& p, bool compact) {
    const Paint def;
    w.beginObject(true);
    nameField(w, "kind", paintKindName(p.kind), nullptr);
    indexField(w, "space", p.space, def.space);
    if (compact && paintHasColor(d, p)) {
        w.key("color");
        writeFloatArray(w, std::span<const float>(d.floats).subspan(
                               p.firstComponent, d.colorSpaces[p.space].components));
    }
    if (!compact) indexField(w, "firstComponent", p.firstComponent, def.firstComponent);
    floatField(w, "alpha", p.alpha, def.alpha);
    nameField(w, "blend", blendModeName(p.blend), blendModeName(def.blend));
    indexField(w, "shading", p.shading, def.shading);
    indexField(w, "pattern", p.pattern, def.pattern);
    indexField(w, "transform", p.transform, def.transform);
    boolField(w, "overprint", p.overprint, def.overprint);
    boolField(w, "antialias", p.antialias, def.antialias);
    if (p.overprintMode != def.overprintMode) {
        w.key("overprintMode");
        w.value(uint64_t{p.overprintMode});
    }
    w.endObject();
}

void writeStroke(JsonTextWriter& w, const DisplayListData& d, const StrokeStyle& s, bool compact) {
    const StrokeStyle def;
    w.beginObject(true);
    floatField(w, "width", s.width, def.width);
    nameField(w, "join", lineJoinName(s.join), lineJoinName(def.join));
    nameField(w, "cap", lineCapName(s.cap), lineCapName(def.cap));
    floatField(w, "miterLimit", s.miterLimit, def.miterLimit);
    if (compact) {
        floatsField(w, "dashes",
                    std::span<const float>(d.floats).subspan(s.firstDash, s.dashCount));
    } else {
        indexField(w, "firstDash", s.firstDash, def.firstDash);
        indexField(w, "dashCount", s.dashCount, def.dashCount);
    }
    floatField(w, "dashPhase", s.dashPhase, def.dashPhase);
    w.endObject();
}

void writeGroup(JsonTextWriter& w, const Group& g) {
    const Group def;
    w.beginObject(true);
    boolField(w, "isolated", g.isolated, def.isolated);
    boolField(w, "knockout", g.knockout, def.knockout);
    nameField(w, "blend", blendModeName(g.blend), blendModeName(def.blend));
    floatField(w, "opacity", g.opacity, def.opacity);
    indexField(w, "softMask", g.softMask, def.softMask);
    indexField(w, "colorSpace", g.colorSpace, def.colorSpace);
    rectField(w, "bounds", g.bounds);
    w.endObject();
}

template <typename T, typename Fn>
void writeArray(JsonTextWriter& w, const char* key, const std::vector<T>& items, Fn&& fn) {
    if (items.empty()) return;
    w.key(key);
    w.beginArray();
    for (const T& item : items)
        fn(item);
    w.endArray();
}

const char* resourceKey(CommandTag tag) {
    switch (tag) {
    case CommandTag::kBeginGroup: return "group";
    case CommandTag::kDrawImage:
    case CommandTag::kDrawImageMask: return "image";
    default: return "resource";
    }
}

void writeCommand(JsonTextWriter& w, const Command& c) {
    const Command def;
    w.beginObject(true);
    nameField(w, "op", commandTagName(c.tag), nullptr);
    indexField(w, resourceKey(c.tag), c.resource, def.resource);
    indexField(w, "path", c.path, def.path);
    indexField(w, "transform", c.transform, def.transform);
    nameField(w, "rule", fillRuleName(c.fillRule), fillRuleName(def.fillRule));
    indexField(w, "stroke", c.stroke, def.stroke);
    indexField(w, "paint", c.paint, def.paint);
    w.endObject();
}

void writeCommandRange(JsonTextWriter& w, const DisplayListData& d, const SubList& list) {
    w.key("commands");
    w.beginArray();
    for (uint32_t i = 0; i < list.commandCount; ++i)
        writeCommand(w, d.commands[list.firstCommand + i]);
    w.endArray();
}

void writeRange(JsonTextWriter& w, const SubList& list) {
    w.beginObject(true);
    w.key("first");
    w.value(uint64_t{list.firstCommand});
    w.key("count");
    w.value(uint64_t{list.commandCount});
    w.endObject();
}

void writeCommandLists(JsonTextWriter& w, const DisplayListData& d, const JsonLayout& layout) {
    if (layout.compactCommands) {
        writeCommandRange(w, d, d.main);
    } else {
        writeCommandRange(w, d, {0, static_cast<uint32_t>(d.commands.size())});
        w.key("main");
        writeRange(w, d.main);
    }
    writeArray(w, "subLists", d.subLists, [&](const SubList& list) {
        if (!layout.compactCommands) return writeRange(w, list);
        w.beginObject();
        writeCommandRange(w, d, list);
        w.endObject();
    });
}

} // namespace
} // namespace detail

std::string writeJson(const DisplayList& list, bool pretty) {
    using namespace detail;
    const DisplayListData& d = list.data();
    const JsonLayout layout = detectLayout(d);
    JsonTextWriter w(pretty);
    w.beginObject();
    w.key("tessera");
    w.value(uint64_t{1});
    w.key("page");
    writeRect(w, d.page);
    if (d.outputIntent != kNone) {
        w.key("outputIntent");
        w.value(uint64_t{d.outputIntent});
    }
    if (d.paperBackdrop) {
        w.key("paperBackdrop");
        w.value(true);
    }
    writeTransforms(w, d);
    writeColorSpaces(w, d);
    writeFunctions(w, d);
    writeIccProfiles(w, d);
    if (!layout.compactFloats) {
        w.key("floats");
        writeFloatArray(w, d.floats);
    }
    writePaths(w, d, layout);
    writeArray(w, "paints", d.paints,
               [&](const Paint& p) { writePaint(w, d, p, layout.compactFloats); });
    writeArray(w, "strokes", d.strokes,
               [&](const StrokeStyle& s) { writeStroke(w, d, s, layout.compactFloats); });
    writeArray(w, "groups", d.groups, [&](const Group& g) { writeGroup(w, g); });
    writeSoftMasks(w, d);
    writeImages(w, d);
    writeShadings(w, d);
    writePatterns(w, d);
    writeCommandLists(w, d, layout);
    w.endObject();
    std::string text = w.take();
    if (pretty) text += '\n';
    return text;
}

} // namespace tessera::dl
