#pragma once
/// \file
/// Private to tessera_dl: the JSON writer's pieces, split by construct (json_write.cpp: the
/// document, layout, paths, commands, paints, strokes, groups; json_write_resources.cpp: the
/// other resources). Each writes the fields that differ from what the reader would default to.

#include "json_text_writer.h"

#include "tessera/dl/display_list.h"

#include <cstring>
#include <span>

namespace tessera::dl::detail {

/// Which shared arrays are laid out the builder's way (see json.h, "Explicit layout").
struct JsonLayout {
    bool compactFloats = true;
    bool compactPaths = true;
    bool compactCommands = true;
};

/// Same float, bit for bit (so -0 is not 0).
inline bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// Whether a paint reads color components (solid, or an uncolored pattern).
bool paintHasColor(const DisplayListData& d, const Paint& p);

void writeFloatArray(JsonTextWriter& w, std::span<const float> values);
void writeRect(JsonTextWriter& w, const Rect& r);
void writeAffine(JsonTextWriter& w, const Affine& m);

inline void floatField(JsonTextWriter& w, const char* key, float v, float def) {
    if (sameBits(v, def)) return;
    w.key(key);
    w.value(v);
}
inline void indexField(JsonTextWriter& w, const char* key, uint32_t v, uint32_t def) {
    if (v == def) return;
    w.key(key);
    w.index(v);
}
inline void boolField(JsonTextWriter& w, const char* key, bool v, bool def) {
    if (v == def) return;
    w.key(key);
    w.value(v);
}
inline void nameField(JsonTextWriter& w, const char* key, const char* v, const char* def) {
    if (def && std::strcmp(v, def) == 0) return;
    w.key(key);
    w.value(std::string_view(v));
}
inline void rectField(JsonTextWriter& w, const char* key, const Rect& r) {
    if (sameBits(r.x0, 0) && sameBits(r.y0, 0) && sameBits(r.x1, 0) && sameBits(r.y1, 0)) return;
    w.key(key);
    writeRect(w, r);
}
void affineField(JsonTextWriter& w, const char* key, const Affine& m);
inline void floatsField(JsonTextWriter& w, const char* key, std::span<const float> v) {
    if (v.empty()) return;
    w.key(key);
    writeFloatArray(w, v);
}

// json_write_resources.cpp
void writeColorSpaces(JsonTextWriter& w, const DisplayListData& d);
void writeFunctions(JsonTextWriter& w, const DisplayListData& d);
void writeIccProfiles(JsonTextWriter& w, const DisplayListData& d);
void writeSoftMasks(JsonTextWriter& w, const DisplayListData& d);
void writeImages(JsonTextWriter& w, const DisplayListData& d);
void writeShadings(JsonTextWriter& w, const DisplayListData& d);
void writePatterns(JsonTextWriter& w, const DisplayListData& d);

} // namespace tessera::dl::detail
