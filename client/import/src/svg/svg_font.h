#pragma once
/// \file
/// Fonts for SVG text: fontconfig picks a face for a CSS font query (families in order of
/// preference, generic families included, weight and slant), HarfBuzz shapes runs of text with
/// it (kerning, ligatures, marks) and gives each glyph's outline, unhinted, in font units.
///
/// One process-wide library of faces, shared by concurrent imports: a face is opened once and
/// never changes after (HarfBuzz's immutable fonts may be used from any thread); outlines are
/// cached per face under its own lock.

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

struct hb_font_t;

namespace tessera::import::svg {

/// CSS font-style, as fontconfig's slant.
enum class FontSlant : uint8_t { kNormal, kItalic, kOblique };

/// What a text run asks for (CSS Fonts §5: the first family that exists, else the system's
/// default; then the closest weight and slant).
struct FontQuery {
    std::vector<std::string> families; ///< names or generic families (serif, sans-serif, ...)
    int weight = 400;                  ///< 1..1000
    FontSlant slant = FontSlant::kNormal;
};

/// A glyph's outline in font units, y up: verbs of dl::PathBuilder (move, line, quad, cubic,
/// close) with their points.
struct GlyphOutline {
    enum Verb : uint8_t { kMove, kLine, kQuad, kCubic, kClose };
    std::vector<Verb> verbs;
    std::vector<float> points; ///< x, y pairs: one per move/line, two per quad, three per cubic
};

/// One shaped glyph: its id, the index in the run of the character it starts from (HarfBuzz's
/// cluster), and its advance and offset in font units.
struct ShapedGlyph {
    uint32_t glyph;
    uint32_t cluster;
    float advance, offsetX, offsetY;
};

class Font {
  public:
    Font(hb_font_t* font, std::string file);
    ~Font();
    Font(const Font&) = delete;
    Font& operator=(const Font&) = delete;

    const std::string& file() const { return mFile; }
    float unitsPerEm() const { return mUnitsPerEm; }
    /// Typographic metrics in font units, y up (descender negative; offsets of a line's
    /// centre from the baseline, size its thickness).
    float ascender() const { return mAscender; }
    float descender() const { return mDescender; }
    float underlineOffset() const { return mUnderlineOffset; }
    float underlineSize() const { return mUnderlineSize; }
    float strikeoutOffset() const { return mStrikeoutOffset; }
    float strikeoutSize() const { return mStrikeoutSize; }

    /// Shapes `text` left to right (the script guessed from the text), with letter spacing
    /// off; kerning and standard ligatures on as CSS's defaults.
    std::vector<ShapedGlyph> shape(std::u32string_view text) const;
    /// The glyph's outline (empty for a space); computed once per glyph.
    std::shared_ptr<const GlyphOutline> outline(uint32_t glyph) const;

  private:
    hb_font_t* mFont;
    std::string mFile;
    float mUnitsPerEm = 1000;
    float mAscender = 800, mDescender = -200;
    float mUnderlineOffset = -100, mUnderlineSize = 50;
    float mStrikeoutOffset = 250, mStrikeoutSize = 50;
    mutable std::mutex mOutlinesLock;
    mutable std::unordered_map<uint32_t, std::shared_ptr<const GlyphOutline>> mOutlines;
};

/// The process's faces. Thread-safe.
class FontLibrary {
  public:
    static FontLibrary& instance();
    /// The face fontconfig matches for `query`, opened once; null when the system has no font
    /// at all or the matched file cannot be read.
    std::shared_ptr<const Font> match(const FontQuery& query);
    /// Queries answered from memory; at most kMaxQueries (documents name any family they
    /// like, and the daemon lives long: the answers are forgotten all at once when full).
    size_t cachedQueries();
    static constexpr size_t kMaxQueries = 1024;

  private:
    FontLibrary() = default;
    std::mutex mLock;
    std::unordered_map<std::string, std::shared_ptr<const Font>> mByQuery; ///< query key → face
    std::unordered_map<std::string, std::shared_ptr<const Font>> mByFile;  ///< file#index → face
};

/// CSS font-family (CSS Fonts §5.1): comma-separated names, quoted or not; an unquoted name's
/// words are joined by single spaces. An empty result when nothing parses.
std::vector<std::string> parseFontFamilies(std::string_view text);

} // namespace tessera::import::svg
