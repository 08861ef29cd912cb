// The JSON writer for color spaces, functions, ICC profiles, soft masks, images, shadings and
// tiling patterns.
#include "base64.h"
#include "json_defaults.h"
#include "json_write_internal.h"
#include "names_internal.h"

namespace tessera::dl::detail {

bool isValidUtf8(std::string_view text) {
    size_t i = 0;
    while (i < text.size()) {
        const auto lead = static_cast<unsigned char>(text[i]);
        if (lead < 0x80) {
            ++i;
            continue;
        }
        // Lead byte → continuation count, payload bits and the smallest code point it may
        // encode (anything smaller is an overlong form).
        size_t extra = 0;
        uint32_t cp = 0, min = 0;
        if (lead >= 0xC2 && lead <= 0xDF) {
            extra = 1, cp = lead & 0x1Fu, min = 0x80;
        } else if (lead >= 0xE0 && lead <= 0xEF) {
            extra = 2, cp = lead & 0x0Fu, min = 0x800;
        } else if (lead >= 0xF0 && lead <= 0xF4) {
            extra = 3, cp = lead & 0x07u, min = 0x10000;
        } else {
            return false;
        }
        if (i + extra >= text.size()) return false;
        for (size_t k = 1; k <= extra; ++k) {
            const auto cont = static_cast<unsigned char>(text[i + k]);
            if ((cont & 0xC0) != 0x80) return false;
            cp = (cp << 6) | (cont & 0x3Fu);
        }
        if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
        i += extra + 1;
    }
    return true;
}

namespace {

template <typename T, typename Fn>
void writeArray(JsonTextWriter& w, const char* key, const std::vector<T>& items, Fn&& fn) {
    if (items.empty()) return;
    w.key(key);
    w.beginArray();
    for (const T& item : items)
        fn(item);
    w.endArray();
}

void writeBytes(JsonTextWriter& w, const char* key, std::span<const uint8_t> bytes) {
    w.key(key);
    w.value(std::string_view(encodeBase64(bytes)));
}

void writeColorant(JsonTextWriter& w, const std::string& name) {
    if (isValidUtf8(name)) return w.value(std::string_view(name));
    w.beginObject(true);
    const auto* bytes = reinterpret_cast<const uint8_t*>(name.data());
    writeBytes(w, "base64", std::span<const uint8_t>(bytes, name.size()));
    w.endObject();
}

void writeColorSpace(JsonTextWriter& w, const DisplayListData& d, const ColorSpace& cs) {
    w.beginObject(true);
    nameField(w, "kind", colorSpaceKindName(cs.kind), nullptr);
    if (cs.components != derivedComponents(cs, d.iccProfiles)) {
        w.key("components");
        w.value(uint64_t{cs.components});
    }
    if (!cs.colorants.empty()) {
        w.key("colorants");
        w.beginArray(true);
        for (const std::string& name : cs.colorants)
            writeColorant(w, name);
        w.endArray();
    }
    indexField(w, "alternate", cs.alternate, kNone);
    indexField(w, "tintTransform", cs.tintTransform, kNone);
    indexField(w, "iccProfile", cs.iccProfile, kNone);
    w.endObject();
}

void writeUints(JsonTextWriter& w, const char* key, const std::vector<uint32_t>& values) {
    w.key(key);
    w.beginArray(true);
    for (uint32_t v : values)
        w.value(uint64_t{v});
    w.endArray();
}

bool sameFloats(std::span<const float> a, std::span<const float> b) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i)
        if (!sameBits(a[i], b[i])) return false;
    return true;
}

void writeFunction(JsonTextWriter& w, const SampledFunction& f) {
    w.beginObject(true);
    w.key("inputs");
    w.value(uint64_t{f.inputs});
    w.key("outputs");
    w.value(uint64_t{f.outputs});
    if (!sameFloats(f.domain, defaultDomain(f.inputs))) {
        w.key("domain");
        writeFloatArray(w, f.domain);
    }
    writeUints(w, "size", f.size);
    w.key("samples");
    writeFloatArray(w, f.samples);
    w.endObject();
}

void writeSoftMask(JsonTextWriter& w, const SoftMask& m) {
    const SoftMask def;
    w.beginObject(true);
    nameField(w, "kind", softMaskKindName(m.kind), nullptr);
    indexField(w, "content", m.content, def.content);
    indexField(w, "backdropSpace", m.backdropSpace, def.backdropSpace);
    floatsField(w, "backdrop", m.backdrop);
    indexField(w, "transfer", m.transfer, def.transfer);
    w.endObject();
}

void writeImage(JsonTextWriter& w, const Image& im) {
    const Image def;
    w.beginObject(true);
    w.key("width");
    w.value(uint64_t{im.width});
    w.key("height");
    w.value(uint64_t{im.height});
    indexField(w, "space", im.space, def.space);
    boolField(w, "hasAlpha", im.hasAlpha, def.hasAlpha);
    boolField(w, "isMask", im.isMask, def.isMask);
    boolField(w, "interpolate", im.interpolate, def.interpolate);
    if (im.bitsPerComponent != def.bitsPerComponent) {
        w.key("bitsPerComponent");
        w.value(uint64_t{im.bitsPerComponent});
    }
    floatsField(w, "decode", im.decode);
    if (im.encoding != def.encoding)
        nameField(w, "encoding", imageEncodingName(im.encoding), nullptr);
    indexField(w, "softMask", im.softMask, def.softMask);
    writeBytes(w, "base64", im.pixels);
    w.endObject();
}

/// Coords without trailing +0 entries (the reader fills missing ones with 0).
void writeCoords(JsonTextWriter& w, const std::array<float, 6>& coords) {
    size_t n = coords.size();
    while (n > 0 && sameBits(coords[n - 1], 0.0f))
        --n;
    if (n == 0) return;
    w.key("coords");
    writeFloatArray(w, std::span<const float>(coords.data(), n));
}

/// Domain as 2 entries when the last two are the default 0, 1; omitted when all default.
void writeShadingDomain(JsonTextWriter& w, const std::array<float, 4>& domain) {
    const Shading def;
    if (sameFloats(domain, def.domain)) return;
    const bool shortForm = sameBits(domain[2], def.domain[2]) && sameBits(domain[3], def.domain[3]);
    w.key("domain");
    writeFloatArray(w, std::span<const float>(domain.data(), shortForm ? 2 : 4));
}

void writeMeshPoints(JsonTextWriter& w, const std::vector<Point>& points) {
    if (points.empty()) return;
    w.key("meshPoints");
    w.beginArray(true);
    for (Point p : points) {
        w.value(p.x);
        w.value(p.y);
    }
    w.endArray();
}

void writeShading(JsonTextWriter& w, const Shading& s) {
    const Shading def;
    w.beginObject(true);
    nameField(w, "kind", shadingKindName(s.kind), nullptr);
    indexField(w, "space", s.space, def.space);
    writeCoords(w, s.coords);
    writeShadingDomain(w, s.domain);
    if (s.extend[0] || s.extend[1]) {
        w.key("extend");
        w.beginArray(true);
        w.value(s.extend[0]);
        w.value(s.extend[1]);
        w.endArray();
    }
    affineField(w, "functionMatrix", s.functionMatrix);
    indexField(w, "function", s.function, def.function);
    writeMeshPoints(w, s.meshPoints);
    floatsField(w, "meshColors", s.meshColors);
    indexField(w, "verticesPerRow", s.verticesPerRow, def.verticesPerRow);
    floatsField(w, "background", s.background);
    rectField(w, "bbox", s.bbox);
    w.endObject();
}

void writePattern(JsonTextWriter& w, const TilingPattern& p) {
    const TilingPattern def;
    w.beginObject(true);
    indexField(w, "cell", p.cell, def.cell);
    rectField(w, "bbox", p.bbox);
    floatField(w, "xStep", p.xStep, def.xStep);
    floatField(w, "yStep", p.yStep, def.yStep);
    affineField(w, "matrix", p.matrix);
    boolField(w, "colored", p.colored, def.colored);
    w.endObject();
}

} // namespace

void writeColorSpaces(JsonTextWriter& w, const DisplayListData& d) {
    if (d.colorSpaces.size() <= 3) return;
    w.key("colorSpaces");
    w.beginArray();
    for (size_t i = 3; i < d.colorSpaces.size(); ++i)
        writeColorSpace(w, d, d.colorSpaces[i]);
    w.endArray();
}

void writeFunctions(JsonTextWriter& w, const DisplayListData& d) {
    writeArray(w, "functions", d.functions, [&](const SampledFunction& f) { writeFunction(w, f); });
}

void writeIccProfiles(JsonTextWriter& w, const DisplayListData& d) {
    writeArray(w, "iccProfiles", d.iccProfiles, [&](const IccProfile& p) {
        w.beginObject(true);
        w.key("components");
        w.value(uint64_t{p.components});
        writeBytes(w, "base64", p.bytes);
        w.endObject();
    });
}

void writeSoftMasks(JsonTextWriter& w, const DisplayListData& d) {
    writeArray(w, "softMasks", d.softMasks, [&](const SoftMask& m) { writeSoftMask(w, m); });
}

void writeImages(JsonTextWriter& w, const DisplayListData& d) {
    writeArray(w, "images", d.images, [&](const Image& im) { writeImage(w, im); });
}

void writeShadings(JsonTextWriter& w, const DisplayListData& d) {
    writeArray(w, "shadings", d.shadings, [&](const Shading& s) { writeShading(w, s); });
}

void writePatterns(JsonTextWriter& w, const DisplayListData& d) {
    writeArray(w, "patterns", d.patterns, [&](const TilingPattern& p) { writePattern(w, p); });
}

} // namespace tessera::dl::detail
