#include "svg_font.h"

#include "svg_dom.h"

#include <algorithm>
#include <cstring>

#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(leak_sanitizer)
#define TESSERA_LSAN 1
#endif
#elif defined(__SANITIZE_ADDRESS__)
#define TESSERA_LSAN 1
#endif
#ifdef TESSERA_LSAN
#include <sanitizer/lsan_interface.h>
#endif
#include <fontconfig/fontconfig.h>
#include <hb-ot.h>
#include <hb.h>

namespace tessera::import::svg {
namespace {

GlyphOutline& outlineOf(void* data) { return *static_cast<GlyphOutline*>(data); }

void moveTo(hb_draw_funcs_t*, void* data, hb_draw_state_t*, float x, float y, void*) {
    GlyphOutline& o = outlineOf(data);
    o.verbs.push_back(GlyphOutline::kMove);
    o.points.insert(o.points.end(), {x, y});
}

void lineTo(hb_draw_funcs_t*, void* data, hb_draw_state_t*, float x, float y, void*) {
    GlyphOutline& o = outlineOf(data);
    o.verbs.push_back(GlyphOutline::kLine);
    o.points.insert(o.points.end(), {x, y});
}

void quadTo(hb_draw_funcs_t*, void* data, hb_draw_state_t*, float cx, float cy, float x, float y,
            void*) {
    GlyphOutline& o = outlineOf(data);
    o.verbs.push_back(GlyphOutline::kQuad);
    o.points.insert(o.points.end(), {cx, cy, x, y});
}

void cubicTo(hb_draw_funcs_t*, void* data, hb_draw_state_t*, float c1x, float c1y, float c2x,
             float c2y, float x, float y, void*) {
    GlyphOutline& o = outlineOf(data);
    o.verbs.push_back(GlyphOutline::kCubic);
    o.points.insert(o.points.end(), {c1x, c1y, c2x, c2y, x, y});
}

void closePath(hb_draw_funcs_t*, void* data, hb_draw_state_t*, void*) {
    outlineOf(data).verbs.push_back(GlyphOutline::kClose);
}

/// The draw callbacks, made once and immutable (HarfBuzz objects are then thread-safe).
hb_draw_funcs_t* drawFuncs() {
    static hb_draw_funcs_t* const funcs = [] {
        hb_draw_funcs_t* f = hb_draw_funcs_create();
        hb_draw_funcs_set_move_to_func(f, moveTo, nullptr, nullptr);
        hb_draw_funcs_set_line_to_func(f, lineTo, nullptr, nullptr);
        hb_draw_funcs_set_quadratic_to_func(f, quadTo, nullptr, nullptr);
        hb_draw_funcs_set_cubic_to_func(f, cubicTo, nullptr, nullptr);
        hb_draw_funcs_set_close_path_func(f, closePath, nullptr, nullptr);
        hb_draw_funcs_make_immutable(f);
        return f;
    }();
    return funcs;
}

/// CSS generic families as fontconfig names them.
std::string fontconfigFamily(const std::string& family) {
    if (family == "system-ui" || family == "ui-sans-serif") return "sans-serif";
    if (family == "ui-serif") return "serif";
    if (family == "ui-monospace") return "monospace";
    return family;
}

int fontconfigSlant(FontSlant slant) {
    switch (slant) {
    case FontSlant::kItalic: return FC_SLANT_ITALIC;
    case FontSlant::kOblique: return FC_SLANT_OBLIQUE;
    case FontSlant::kNormal: break;
    }
    return FC_SLANT_ROMAN;
}

} // namespace

Font::Font(hb_font_t* font, std::string file) : mFont(font), mFile(std::move(file)) {
    mUnitsPerEm = float(hb_face_get_upem(hb_font_get_face(font)));
    const auto metric = [&](hb_ot_metrics_tag_t tag, float& out) {
        hb_position_t v = 0;
        if (hb_ot_metrics_get_position(font, tag, &v)) out = float(v);
    };
    metric(HB_OT_METRICS_TAG_HORIZONTAL_ASCENDER, mAscender);
    metric(HB_OT_METRICS_TAG_HORIZONTAL_DESCENDER, mDescender);
    metric(HB_OT_METRICS_TAG_UNDERLINE_OFFSET, mUnderlineOffset);
    metric(HB_OT_METRICS_TAG_UNDERLINE_SIZE, mUnderlineSize);
    metric(HB_OT_METRICS_TAG_STRIKEOUT_OFFSET, mStrikeoutOffset);
    metric(HB_OT_METRICS_TAG_STRIKEOUT_SIZE, mStrikeoutSize);
}

Font::~Font() { hb_font_destroy(mFont); }

std::vector<ShapedGlyph> Font::shape(std::u32string_view text) const {
    hb_buffer_t* buffer = hb_buffer_create();
    hb_buffer_add_utf32(buffer, reinterpret_cast<const uint32_t*>(text.data()), int(text.size()), 0,
                        int(text.size()));
    hb_buffer_set_direction(buffer, HB_DIRECTION_LTR);
    hb_buffer_guess_segment_properties(buffer);
    hb_shape(mFont, buffer, nullptr, 0);
    unsigned count = 0;
    const hb_glyph_info_t* info = hb_buffer_get_glyph_infos(buffer, &count);
    const hb_glyph_position_t* pos = hb_buffer_get_glyph_positions(buffer, &count);
    std::vector<ShapedGlyph> glyphs(count);
    for (unsigned i = 0; i < count; ++i)
        glyphs[i] = {info[i].codepoint, info[i].cluster, float(pos[i].x_advance),
                     float(pos[i].x_offset), float(pos[i].y_offset)};
    hb_buffer_destroy(buffer);
    return glyphs;
}

std::shared_ptr<const GlyphOutline> Font::outline(uint32_t glyph) const {
    {
        std::lock_guard lock(mOutlinesLock);
        if (const auto it = mOutlines.find(glyph); it != mOutlines.end()) return it->second;
    }
    auto outline = std::make_shared<GlyphOutline>();
#if HB_VERSION_ATLEAST(7, 0, 0)
    hb_font_draw_glyph(mFont, glyph, drawFuncs(), outline.get());
#else
    hb_font_get_glyph_shape(mFont, glyph, drawFuncs(), outline.get());
#endif
    std::lock_guard lock(mOutlinesLock);
    return mOutlines.try_emplace(glyph, std::move(outline)).first->second;
}

FontLibrary& FontLibrary::instance() {
    static FontLibrary library;
    return library;
}

std::shared_ptr<const Font> FontLibrary::match(const FontQuery& query) {
    std::string key;
    for (const std::string& family : query.families)
        key += family + '\n';
    key += std::to_string(query.weight) + '/' + std::to_string(int(query.slant));
    std::lock_guard lock(mLock);
    if (const auto it = mByQuery.find(key); it != mByQuery.end()) return it->second;

    // One configuration for the process, loaded on first use (fontconfig's own is global).
    // Parsing fontconfig's XML files loses a few hundred bytes once, inside the library
    // (fontconfig 2.14 through expat): LeakSanitizer is told to look away while it loads.
    static FcConfig* const config = [] {
#ifdef TESSERA_LSAN
        __lsan::ScopedDisabler disabled;
#endif
        return FcInitLoadConfigAndFonts();
    }();
    std::shared_ptr<const Font> font;
    if (config) {
        FcPattern* pattern = FcPatternCreate();
        for (const std::string& family : query.families)
            FcPatternAddString(pattern, FC_FAMILY,
                               reinterpret_cast<const FcChar8*>(fontconfigFamily(family).c_str()));
        FcPatternAddInteger(pattern, FC_WEIGHT, int(FcWeightFromOpenTypeDouble(query.weight)));
        FcPatternAddInteger(pattern, FC_SLANT, fontconfigSlant(query.slant));
        FcPatternAddBool(pattern, FC_SCALABLE, FcTrue);
        FcConfigSubstitute(config, pattern, FcMatchPattern);
        FcDefaultSubstitute(pattern);
        FcResult result = FcResultNoMatch;
        FcPattern* matched = FcFontMatch(config, pattern, &result);
        FcChar8* file = nullptr;
        int index = 0;
        if (matched && FcPatternGetString(matched, FC_FILE, 0, &file) == FcResultMatch) {
            FcPatternGetInteger(matched, FC_INDEX, 0, &index);
            const std::string path = reinterpret_cast<const char*>(file);
            const std::string faceKey = path + '#' + std::to_string(index);
            if (const auto it = mByFile.find(faceKey); it != mByFile.end()) {
                font = it->second;
            } else if (hb_blob_t* blob = hb_blob_create_from_file_or_fail(path.c_str())) {
                hb_face_t* face = hb_face_create(blob, unsigned(index));
                hb_blob_destroy(blob);
                if (hb_face_get_glyph_count(face) > 0) {
                    hb_font_t* hb = hb_font_create(face);
                    const int upem = int(hb_face_get_upem(face));
                    hb_font_set_scale(hb, upem, upem); // positions and outlines in font units
                    hb_font_make_immutable(hb);
                    font = std::make_shared<const Font>(hb, path);
                    mByFile.emplace(faceKey, font);
                }
                hb_face_destroy(face);
            }
        }
        if (matched) FcPatternDestroy(matched);
        FcPatternDestroy(pattern);
    }
    if (mByQuery.size() >= kMaxQueries) mByQuery.clear(); // the faces stay in mByFile
    mByQuery.emplace(key, font);
    return font;
}

size_t FontLibrary::cachedQueries() {
    std::lock_guard lock(mLock);
    return mByQuery.size();
}

std::vector<std::string> parseFontFamilies(std::string_view text) {
    std::vector<std::string> families;
    size_t i = 0;
    while (i < text.size()) {
        const size_t comma = [&] {
            char quote = 0;
            for (size_t j = i; j < text.size(); ++j) {
                if (quote) {
                    if (text[j] == quote) quote = 0;
                } else if (text[j] == '"' || text[j] == '\'') {
                    quote = text[j];
                } else if (text[j] == ',') {
                    return j;
                }
            }
            return text.size();
        }();
        std::string_view item = trim(text.substr(i, comma - i));
        i = comma + 1;
        if (item.size() >= 2 && (item.front() == '"' || item.front() == '\'') &&
            item.back() == item.front()) {
            families.emplace_back(item.substr(1, item.size() - 2));
            continue;
        }
        std::string name; // unquoted: identifiers separated by white space
        size_t k = 0;
        while (k < item.size()) {
            const size_t end = std::min(item.find_first_of(" \t\n\r\f", k), item.size());
            if (end > k) {
                if (!name.empty()) name += ' ';
                name += item.substr(k, end - k);
            }
            k = end + 1;
        }
        if (!name.empty()) families.push_back(std::move(name));
    }
    return families;
}

} // namespace tessera::import::svg
