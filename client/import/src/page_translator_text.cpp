// PageTranslator: text as glyph outlines (one path per call) and Type 3 glyphs.
#include "mupdf_calls.h"
#include "page_translator.h"

#include <new>

namespace tessera::import {
namespace {

/// Type 3 glyphs may show text in Type 3 fonts; MuPDF bounds that too, this is our own bound.
constexpr int kMaxType3Depth = 4;

/// The glyph's text-space matrix: the span's a b c d with the item's origin as e f.
fz_matrix glyphMatrix(const fz_text_span& span, const fz_text_item& item) {
    fz_matrix trm = span.trm;
    trm.e = item.x;
    trm.f = item.y;
    return trm;
}

} // namespace

bool PageTranslator::isType3(fz_context* ctx, fz_font* font) {
    return fz_font_t3_procs(ctx, font) != nullptr;
}

bool PageTranslator::appendSpanOutlines(const fz_text_span& span, dl::PathBuilder& path) {
    // Glyph outlines stay in the text's user space (trm only); the command's transform is the
    // ctm, so strokes of stroked text get the ctm's scaling as PDF requires.
    bool any = false;
    for (int i = 0; i < span.len; ++i) {
        const fz_text_item& item = span.items[i];
        if (item.gid < 0) continue; // a placeholder for one-to-many unicode mappings
        fz_path* outline = outlineGlyphNoThrow(mCtx, span.font, item.gid, glyphMatrix(span, item));
        if (!outline) {
            mWarnings.add("glyph without outline");
            continue;
        }
        const bool ok = PathConverter(path).append(mCtx, outline);
        fz_drop_path(mCtx, outline);
        if (!ok) throw std::bad_alloc();
        any = true;
    }
    return any;
}

void PageTranslator::runType3Span(const fz_text_span& span, fz_matrix ctm,
                                  const GlyphColor* color) {
    if (mType3Depth >= kMaxType3Depth) {
        mWarnings.add("type3 glyph nested too deep");
        return;
    }
    const fz_font* font = span.font;
    for (int i = 0; i < span.len; ++i) {
        const fz_text_item& item = span.items[i];
        if (item.gid < 0) continue;
        // t3flags records what the glyph's content left undefined when MuPDF prepared it:
        // FZ_DEVFLAG_MASK marks a d1 (uncolored) glyph, whose colors come from the text.
        const int flags = font->t3flags && item.gid < 256 ? font->t3flags[item.gid] : 0;
        const bool uncolored = (flags & (FZ_DEVFLAG_MASK | FZ_DEVFLAG_FILLCOLOR_UNDEFINED)) != 0;
        const std::optional<GlyphColor> saved = mGlyphColor;
        if (uncolored && color) mGlyphColor = *color;
        ++mType3Depth;
        const bool ok = runType3GlyphNoThrow(mCtx, span.font, item.gid,
                                             fz_concat(glyphMatrix(span, item), ctm), mDevice);
        --mType3Depth;
        mGlyphColor = saved;
        if (!ok) mWarnings.add("undecodable type3 glyph");
        if (mFailed) return;
    }
}

void PageTranslator::fillText(const fz_text* text, fz_matrix ctm, fz_colorspace* cs,
                              const float* color, float alpha, fz_color_params params) {
    settleSoftClip();
    noteColorParams(params);
    // Glyphs of one call are disjoint or overlap with one orientation, so their nonzero union
    // in one path paints what painting them one by one does.
    dl::PathBuilder path;
    const auto flush = [&] {
        if (path.isEmpty()) return;
        const uint32_t paint = solidPaint(cs, color, alpha);
        mBuilder.fillPath(addPath(path), transformId(ctm), dl::FillRule::kNonZero, paint);
        noteCommand();
        path.clear();
    };
    for (const fz_text_span* span = text->head; span && !mFailed; span = span->next) {
        if (!isType3(mCtx, span->font)) {
            appendSpanOutlines(*span, path);
            continue;
        }
        flush(); // keep paint order: earlier glyphs first
        const GlyphColor glyphColor{mColors->resolve(cs, color), alpha};
        runType3Span(*span, ctm, mGlyphColor ? &*mGlyphColor : &glyphColor);
    }
    flush();
}

void PageTranslator::strokeText(const fz_text* text, const fz_stroke_state* stroke, fz_matrix ctm,
                                fz_colorspace* cs, const float* color, float alpha,
                                fz_color_params params) {
    settleSoftClip();
    if (mSvgSource && stroke && stroke->linewidth == 0) return; // see mSvgSource
    noteColorParams(params);
    dl::PathBuilder path;
    for (const fz_text_span* span = text->head; span && !mFailed; span = span->next) {
        if (!isType3(mCtx, span->font)) {
            appendSpanOutlines(*span, path);
            continue;
        }
        // A Type 3 glyph is a content stream, not an outline: paint it with the stroke color.
        mWarnings.add("type3 glyph in stroked text");
        const GlyphColor glyphColor{mColors->resolve(cs, color), alpha};
        runType3Span(*span, ctm, mGlyphColor ? &*mGlyphColor : &glyphColor);
    }
    if (path.isEmpty()) return;
    const uint32_t strokeStyle = strokeId(stroke);
    const uint32_t paint = solidPaint(cs, color, alpha);
    mBuilder.strokePath(addPath(path), transformId(ctm), strokeStyle, paint);
    noteCommand();
}

void PageTranslator::clipText(const fz_text* text, fz_matrix ctm) {
    settleSoftClip();
    // The clip is the union of the glyph outlines (PDF §9.3.6, modes 4–7); no glyphs → no area.
    dl::PathBuilder path;
    for (const fz_text_span* span = text->head; span; span = span->next) {
        if (isType3(mCtx, span->font)) {
            mWarnings.add("type3 glyph in clip text", static_cast<uint32_t>(span->len));
            continue;
        }
        appendSpanOutlines(*span, path);
    }
    mBuilder.pushClipPath(addPath(path), transformId(ctm), dl::FillRule::kNonZero);
    noteCommand();
    push({ContainerKind::kClip});
}

void PageTranslator::clipStrokeText(const fz_text* text, const fz_stroke_state* stroke,
                                    fz_matrix ctm) {
    settleSoftClip();
    dl::PathBuilder path;
    for (const fz_text_span* span = text->head; span; span = span->next) {
        if (isType3(mCtx, span->font)) {
            mWarnings.add("type3 glyph in clip text", static_cast<uint32_t>(span->len));
            continue;
        }
        appendSpanOutlines(*span, path);
    }
    const uint32_t strokeStyle = strokeId(stroke);
    mBuilder.pushClipStroke(addPath(path), transformId(ctm), strokeStyle);
    noteCommand();
    push({ContainerKind::kClip});
}

} // namespace tessera::import
