// <text>: its characters (text, tspan and a content, white space handled as xml:space says),
// positioned per character (x, y, dx, dy, rotate), cut into text chunks and anchored
// (text-anchor), shaped per span with HarfBuzz (svg_font.h) and drawn as glyph outlines filled
// and stroked with each span's paint; text-decoration lines with the decorating element's.
// SVG 1.1 §10 and SVG 2 §11 for static horizontal text; textPath, tref, vertical writing modes
// and font fallback are not drawn yet and warn.
#include "svg_converter.h"
#include "svg_geometry.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace tessera::import::svg {
namespace {

/// Decodes UTF-8, appending code points; a malformed or overlong sequence, a surrogate or a
/// value past U+10FFFF becomes U+FFFD, one per byte skipped.
void decodeUtf8(std::string_view s, std::vector<char32_t>& out) {
    static constexpr char32_t kLeast[] = {0, 0x80, 0x800, 0x10000};
    size_t i = 0;
    while (i < s.size()) {
        const auto c = uint8_t(s[i]);
        int extra;
        char32_t cp;
        if (c < 0x80) {
            extra = 0, cp = c;
        } else if ((c >> 5) == 6) {
            extra = 1, cp = c & 0x1F;
        } else if ((c >> 4) == 14) {
            extra = 2, cp = c & 0x0F;
        } else if ((c >> 3) == 30) {
            extra = 3, cp = c & 0x07;
        } else {
            out.push_back(U'\uFFFD');
            ++i;
            continue;
        }
        bool ok = i + size_t(extra) < s.size();
        for (int k = 1; ok && k <= extra; ++k) {
            const auto d = uint8_t(s[i + size_t(k)]);
            ok = (d >> 6) == 2;
            cp = (cp << 6) | (d & 0x3F);
        }
        if (!ok || cp < kLeast[extra] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) {
            out.push_back(U'\uFFFD');
            ++i;
            continue;
        }
        out.push_back(cp);
        i += size_t(extra) + 1;
    }
}

/// Appends a placed glyph's outline, in the text's user space.
void appendGlyph(const TextGlyph& glyph, dl::PathBuilder& path) {
    const auto outline = glyph.font->outline(glyph.glyph);
    const dl::Affine& m = glyph.toUser;
    const std::vector<float>& pts = outline->points;
    size_t p = 0;
    const auto at = [&](size_t i) { return m.apply({pts[p + 2 * i], pts[p + 2 * i + 1]}); };
    for (const GlyphOutline::Verb verb : outline->verbs) {
        switch (verb) {
        case GlyphOutline::kMove: {
            const dl::Point q = at(0);
            path.moveTo(q.x, q.y);
            p += 2;
            break;
        }
        case GlyphOutline::kLine: {
            const dl::Point q = at(0);
            path.lineTo(q.x, q.y);
            p += 2;
            break;
        }
        case GlyphOutline::kQuad: {
            const dl::Point c = at(0), q = at(1);
            path.quadTo(c.x, c.y, q.x, q.y);
            p += 4;
            break;
        }
        case GlyphOutline::kCubic: {
            const dl::Point c1 = at(0), c2 = at(1), q = at(2);
            path.cubicTo(c1.x, c1.y, c2.x, c2.y, q.x, q.y);
            p += 6;
            break;
        }
        case GlyphOutline::kClose: path.close(); break;
        }
    }
}

/// A per-character attribute value and whether an element set it.
struct Slot {
    float value = 0;
    bool set = false;
};

} // namespace

/// The characters of one text element and where each came from.
struct SvgConverter::TextContent {
    std::vector<char32_t> chars;
    std::vector<uint32_t> span;             ///< per char: index into spans
    std::vector<Slot> x, y, dx, dy, rotate; ///< per char
    std::vector<TextSpan> spans;
    struct Decoration {
        uint32_t span; ///< the decorating element's span (its paint)
        uint32_t begin, end;
        bool underline, overline, lineThrough;
    };
    std::vector<Decoration> decorations;
};

void SvgConverter::collectText(uint32_t element, const Frame& frame, TextContent& content,
                               uint32_t depth) const {
    const Element& e = mDoc.at(element);
    const auto spanIndex = uint32_t(content.spans.size());
    content.spans.push_back({element, frame});
    const auto begin = uint32_t(content.chars.size());
    const auto append = [&](std::string_view run) {
        std::vector<char32_t> cps;
        decodeUtf8(run, cps);
        for (char32_t c : cps) {
            // SVG 1.1 §10.15: default drops newlines, makes tabs spaces, and collapses runs of
            // spaces (leading ones of the element included); preserve makes all three spaces.
            if (frame.style.preserveSpace) {
                if (c == U'\n' || c == U'\r' || c == U'\t') c = U' ';
            } else {
                if (c == U'\n' || c == U'\r') continue;
                if (c == U'\t') c = U' ';
                if (c == U' ' && (content.chars.empty() || content.chars.back() == U' ')) continue;
            }
            content.chars.push_back(c);
            content.span.push_back(spanIndex);
        }
    };
    size_t run = 0;
    for (uint32_t i = 0; i <= e.children.size(); ++i) {
        for (; run < e.textRuns.size() && e.textRuns[run].childrenBefore == i; ++run)
            append(e.textRuns[run].text);
        if (i == e.children.size()) break;
        const uint32_t child = e.children[i];
        const Element& c = mDoc.at(child);
        if (c.foreign || (c.name != "tspan" && c.name != "a")) continue;
        if (c.propertyOr("display", "inline") == "none" || !passesConditions(c)) continue;
        if (depth >= mSvgLimits.maxNestingDepth) continue;
        Frame inner = frame;
        inner.style = computeStyle(frame.style, c, frame.viewport);
        collectText(child, inner, content, depth + 1);
    }
    const auto end = uint32_t(content.chars.size());
    content.x.resize(end);
    content.y.resize(end);
    content.dx.resize(end);
    content.dy.resize(end);
    content.rotate.resize(end);
    // The nearest element that gives a position for a character wins: its descendants have set
    // theirs already, so only the unset ones take this element's values (SVG 1.1 §10.5).
    const auto positions = [&](std::string_view name, Axis axis, std::vector<Slot>& slots) {
        const std::string* text = e.attribute(name);
        const auto list = text ? parseLengthList(*text) : std::nullopt;
        if (!list) return;
        for (size_t k = 0; k < list->size() && begin + k < end; ++k) {
            Slot& s = slots[begin + k];
            if (s.set) continue;
            s = {float(resolveLength((*list)[k], axis, frame.viewport, frame.style.fontSize)),
                 true};
        }
    };
    positions("x", Axis::kX, content.x);
    positions("y", Axis::kY, content.y);
    positions("dx", Axis::kX, content.dx);
    positions("dy", Axis::kY, content.dy);
    if (const std::string* text = e.attribute("rotate")) {
        if (const auto list = parseNumberList(*text); list && !list->empty()) {
            // The last value goes on for the rest of the element's characters.
            for (uint32_t k = begin; k < end; ++k) {
                Slot& s = content.rotate[k];
                if (!s.set)
                    s = {float((*list)[std::min<size_t>(k - begin, list->size() - 1)]), true};
            }
        }
    }
    // text-decoration is not inherited: it draws lines under, over or through all the text of
    // the element that declares it, in that element's paint (CSS Text Decoration §2).
    const std::string_view decoration = e.propertyOr("text-decoration", "none");
    const bool underline = decoration.find("underline") != std::string_view::npos;
    const bool overline = decoration.find("overline") != std::string_view::npos;
    const bool lineThrough = decoration.find("line-through") != std::string_view::npos;
    if ((underline || overline || lineThrough) && end > begin)
        content.decorations.push_back({spanIndex, begin, end, underline, overline, lineThrough});
}

TextLayout SvgConverter::layoutText(uint32_t element, const Frame& frame) const {
    TextLayout layout;
    TextContent content;
    collectText(element, frame, content, 0);
    // Spaces left at the end of the text by the default white-space handling go (§10.15).
    if (!content.chars.empty() && content.chars.back() == U' ' &&
        !content.spans[content.span.back()].frame.style.preserveSpace) {
        content.chars.pop_back();
        content.span.pop_back();
    }
    const size_t n = content.chars.size();
    layout.spans = std::move(content.spans);
    if (n == 0) return layout;
    std::vector<std::shared_ptr<const Font>> fonts(layout.spans.size());
    for (size_t s = 0; s < layout.spans.size(); ++s) {
        const Style& style = layout.spans[s].frame.style;
        FontQuery query;
        query.families = style.fontFamilies;
        query.families.emplace_back("serif"); // SVG's initial font-family (as resvg takes it)
        query.weight = style.fontWeight;
        query.slant = style.fontSlant;
        fonts[s] = FontLibrary::instance().match(query);
    }

    // Per character, once laid out: the pen position before it and its advance, for chunks'
    // anchors and decorations.
    std::vector<float> charX(n, 0), charY(n, 0), charAdvance(n, 0);
    std::vector<uint8_t> placed(n, 0);
    dl::Point pen{0, 0};
    size_t chunkStart = 0;
    size_t chunkGlyphs = 0;
    const auto finishChunk = [&](size_t endChar) {
        // CSS text-anchor of the chunk's first character: shift the chunk by its advance.
        const Style::Anchor anchor = layout.spans[content.span[chunkStart]].frame.style.textAnchor;
        const float width = pen.x - charX[chunkStart];
        const float shift = anchor == Style::Anchor::kMiddle ? -width / 2
                            : anchor == Style::Anchor::kEnd  ? -width
                                                             : 0.0f;
        if (shift != 0) {
            for (size_t g = chunkGlyphs; g < layout.glyphs.size(); ++g)
                layout.glyphs[g].toUser.e += shift;
            for (size_t c = chunkStart; c < endChar; ++c)
                charX[c] += shift;
        }
        chunkGlyphs = layout.glyphs.size();
    };
    for (size_t i = 0; i < n;) {
        // A character with an absolute position starts a new text chunk (SVG 1.1 §10.7.3).
        if (i > 0 && (content.x[i].set || content.y[i].set)) {
            finishChunk(i);
            chunkStart = i;
        }
        if (content.x[i].set) pen.x = content.x[i].value;
        if (content.y[i].set) pen.y = content.y[i].value;
        // A run: the characters up to the next chunk in one font at one size, shaped together
        // across span boundaries (a kerning pair split by a tspan stays kerned).
        const uint32_t spanIndex = content.span[i];
        const Style& style = layout.spans[spanIndex].frame.style;
        const Font* font = fonts[spanIndex].get();
        size_t j = i + 1;
        while (j < n && !content.x[j].set && !content.y[j].set &&
               fonts[content.span[j]].get() == font &&
               layout.spans[content.span[j]].frame.style.fontSize == style.fontSize)
            ++j;
        if (!font) {
            layout.noFont = true;
            i = j;
            continue;
        }
        const float scale = float(style.fontSize) / font->unitsPerEm();
        const std::vector<ShapedGlyph> glyphs =
            font->shape(std::u32string_view(content.chars.data() + i, j - i));
        // The character a glyph starts from: its cluster, an index into the run.
        const auto charOf = [&](const ShapedGlyph& sg) {
            return i + std::min<size_t>(sg.cluster, j - i - 1);
        };
        size_t previous = SIZE_MAX;
        for (size_t g = 0; g < glyphs.size(); ++g) {
            const ShapedGlyph& sg = glyphs[g];
            const size_t c = charOf(sg);
            if (c != previous) {
                // A new character: its dx, dy apply before it (SVG 1.1 §10.5).
                pen.x += content.dx[c].value;
                pen.y += content.dy[c].value;
                if (!placed[c]) {
                    charX[c] = pen.x;
                    charY[c] = pen.y;
                    placed[c] = 1;
                }
                previous = c;
            }
            if (sg.glyph == 0) layout.missingGlyphs = true;
            const float angle = content.rotate[c].value * float(std::numbers::pi / 180);
            const float ca = std::cos(angle), sa = std::sin(angle);
            // font units (y up) → user space (y down), rotated about the glyph's origin.
            const dl::Point origin{pen.x + sg.offsetX * scale, pen.y - sg.offsetY * scale};
            const dl::Affine toUser = dl::Affine::scale(scale, -scale)
                                          .then(dl::Affine{ca, sa, -sa, ca, 0, 0})
                                          .then(dl::Affine::translate(origin.x, origin.y));
            // A position or size past float range (x="1e39", font-size="1e39") leaves the
            // glyph out, not the display list invalid.
            const bool inRange = toUser.isFinite() && inFloatRange({toUser.e, toUser.f});
            if (inRange)
                layout.glyphs.push_back({content.span[c], font, sg.glyph, toUser, sg.advance});
            else
                layout.outOfRange = true;
            pen.x += sg.advance * scale;
            charAdvance[c] += sg.advance * scale;
            // letter-spacing after every character, word-spacing after each space (CSS Text
            // §8): added once the character's last glyph is placed.
            const bool lastOfChar = g + 1 == glyphs.size() || charOf(glyphs[g + 1]) != c;
            if (lastOfChar) {
                const Style& own = layout.spans[content.span[c]].frame.style;
                pen.x += float(own.letterSpacing);
                if (content.chars[c] == U' ') pen.x += float(own.wordSpacing);
            }
        }
        i = j;
    }
    finishChunk(n);

    // The bounding box: each glyph's cell (advance × ascender to descender), as browsers and
    // resvg take a text's box, not its outlines.
    for (const TextGlyph& g : layout.glyphs) {
        const dl::Rect cell =
            g.toUser.mapRect({0, g.font->descender(), g.advance, g.font->ascender()});
        layout.box.include({cell.x0, cell.y0});
        layout.box.include({cell.x1, cell.y1});
    }
    // Decorations: per chunk-long stretch of the decorated characters, a line in the
    // decorating element's paint, with the metrics of the font of the stretch's first glyph.
    for (const TextContent::Decoration& d : content.decorations) {
        size_t c = d.begin;
        while (c < std::min<size_t>(d.end, n)) {
            if (!placed[c] || !fonts[content.span[c]]) {
                ++c;
                continue;
            }
            size_t last = c;
            while (last + 1 < std::min<size_t>(d.end, n) && placed[last + 1] &&
                   !content.x[last + 1].set && !content.y[last + 1].set &&
                   charY[last + 1] == charY[c])
                ++last;
            const Font& font = *fonts[content.span[c]];
            const float scale =
                float(layout.spans[content.span[c]].frame.style.fontSize) / font.unitsPerEm();
            const float x0 = charX[c], x1 = charX[last] + charAdvance[last];
            // Each line is centred on its metric (as FreeType and resvg read the post and
            // OS/2 tables' positions).
            const auto line = [&](float centre, float thickness, uint8_t order) {
                const dl::Rect rect{x0, centre - thickness / 2, x1, centre + thickness / 2};
                if (!inFloatRange({rect.x0, rect.y0, rect.x1, rect.y1})) {
                    layout.outOfRange = true;
                    return;
                }
                layout.lines.push_back({d.span, rect, order});
            };
            const float baseline = charY[c];
            if (d.overline)
                line(baseline - font.ascender() * scale, font.underlineSize() * scale, 0);
            if (d.underline)
                line(baseline - font.underlineOffset() * scale, font.underlineSize() * scale, 0);
            if (d.lineThrough)
                line(baseline - font.strikeoutOffset() * scale, font.strikeoutSize() * scale, 1);
            c = last + 1;
        }
    }
    for (const TextLine& l : layout.lines) {
        layout.box.include({l.rect.x0, l.rect.y0});
        layout.box.include({l.rect.x1, l.rect.y1});
    }
    return layout;
}

/// Calls `run(begin, end)` for each run of layout.glyphs of one span, in order.
template <typename F> void forEachSpanRun(const TextLayout& layout, F&& run) {
    for (size_t g = 0; g < layout.glyphs.size();) {
        size_t end = g + 1;
        while (end < layout.glyphs.size() && layout.glyphs[end].span == layout.glyphs[g].span)
            ++end;
        run(g, end);
        g = end;
    }
}

std::vector<dl::PathBuilder> SvgConverter::textClipPaths(uint32_t element,
                                                         const Frame& frame) const {
    const TextLayout layout = layoutText(element, frame);
    std::vector<dl::PathBuilder> paths;
    forEachSpanRun(layout, [&](size_t begin, size_t end) {
        const uint32_t span = layout.glyphs[begin].span;
        dl::PathBuilder& path = paths.emplace_back();
        if (!layout.spans[span].frame.style.visible) return;
        for (size_t g = begin; g < end; ++g)
            appendGlyph(layout.glyphs[g], path);
        for (const TextLine& l : layout.lines)
            if (l.span == span) path.rect(l.rect.x0, l.rect.y0, l.rect.width(), l.rect.height());
    });
    return paths;
}

void SvgConverter::renderText(uint32_t index, const Frame& frame) {
    const Element& e = mDoc.at(index);
    for (const uint32_t child : e.children) {
        const std::string& name = mDoc.at(child).name;
        if (name == "textPath" || name == "tref") mWarnings.add("svg " + name + " (not drawn)");
    }
    const std::string_view mode = e.propertyOr("writing-mode", "horizontal-tb");
    if (mode.starts_with("tb") || mode.starts_with("vertical"))
        mWarnings.add("svg text: vertical writing-mode (drawn horizontal)");
    const TextLayout layout = layoutText(index, frame);
    if (layout.noFont) mWarnings.add("svg text: no font installed (not drawn)");
    if (layout.missingGlyphs) mWarnings.add("svg text: characters the font has no glyph for");
    if (layout.outOfRange) mWarnings.add("svg text: positions out of range (glyphs not drawn)");
    if (layout.glyphs.empty()) return;

    // Paints one path (text user space) with a span's fill and stroke in its paint order;
    // text-rendering, not shape-rendering, says whether it is antialiased.
    const auto paint = [&](const dl::PathBuilder& path, const Frame& spanFrame) {
        if (path.isEmpty() || !spanFrame.style.visible || !countDrawn()) return;
        Frame span = spanFrame;
        span.style.antialias = span.style.textAntialias;
        const uint32_t pathId = addDrawnPath(path, pathBounds(path));
        if (pathId == dl::kNone) return;
        for (const uint8_t step : span.style.paintOrder) {
            if (step == 0) {
                paintPath(pathId, span, span.style.fill, span.style.fillOpacity, layout.box,
                          nullptr, span.style.fillRule);
            } else if (step == 1) {
                if (const auto stroke = strokeStyle(span))
                    paintPath(pathId, span, span.style.stroke, span.style.strokeOpacity, layout.box,
                              &*stroke, dl::FillRule::kNonZero);
            }
        }
    };
    const auto lines = [&](uint8_t order) {
        for (const TextLine& l : layout.lines) {
            if (l.order != order) continue;
            dl::PathBuilder path;
            path.rect(l.rect.x0, l.rect.y0, l.rect.width(), l.rect.height());
            paint(path, layout.spans[l.span].frame);
        }
    };
    // resvg's and browsers' order: over- and underlines, the glyphs, then line-through.
    lines(0);
    forEachSpanRun(layout, [&](size_t begin, size_t end) {
        dl::PathBuilder path;
        for (size_t g = begin; g < end; ++g)
            appendGlyph(layout.glyphs[g], path);
        paint(path, layout.spans[layout.glyphs[begin].span].frame);
    });
    lines(1);
}

} // namespace tessera::import::svg
