#pragma once
/// \file
/// The SVG document tree (styled by the cascade) to a display list: shapes and paths with fill
/// and stroke, structure (svg, g, use/symbol, switch, a), paint servers, clip paths, masks,
/// markers, images, text, group opacity, mix-blend-mode and isolation. Page space is the root
/// viewport in CSS pixels (the outermost svg's width × height), y down.
///
/// One converter per import, single-threaded. Its member functions live in several files by
/// topic: structure and shapes in svg_converter.cpp, paint servers in svg_paint.cpp, clipping,
/// masking and markers in svg_masking.cpp, images in svg_image.cpp, text in svg_text.cpp (its
/// fonts in svg_font.h, shared by all imports).

#include "../warnings.h"
#include "svg_dom.h"
#include "svg_style.h"
#include "svg_values.h"
#include "tessera/dl/builder.h"
#include "tessera/import/importer.h"

#include <array>
#include <initializer_list>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

namespace tessera::import::svg {

/// What converting one element needs from its ancestors.
struct Frame {
    dl::Affine ctm;    ///< user space → the space of the list being written
    Style style;       ///< inherited (computed) style
    Viewport viewport; ///< the nearest viewport, for percentages
    /// context-fill / context-stroke (SVG 2 §13.3): the paints of the element a marker or use
    /// is drawn for, with currentColor resolved; kNone outside one.
    PaintSpec contextFill, contextStroke;
    /// The context element's object bounding box and user space, which a context paint's
    /// objectBoundingBox gradient or pattern is laid out in.
    dl::Rect contextBox;
    dl::Affine contextCtm;
    /// A use's context box is found only when a paint needs it (it walks all the use draws):
    /// then the use, and the viewport and font size its lengths resolve against.
    uint32_t contextUse = kNoElement;
    Viewport contextViewport;
};

/// A stroke's style and its dash array (resolved to user units, doubled when odd).
struct StrokeSpec {
    dl::StrokeStyle style;
    std::vector<float> dashes;
};

/// One child of a clip path, resolved through <use>: the shape element, and the frame (user
/// space → page, computed style) it is drawn in.
struct ClipChild {
    uint32_t shape;
    Frame frame;
    /// A text element's: the outlines of one of its runs of glyphs of one span (each filled on
    /// its own, so that the clip is their union and clip-rule acts within each); laid out
    /// once, when the children are listed. Null for a shape.
    std::shared_ptr<const dl::PathBuilder> textPath;
};

/// Clips and groups opened around one element, closed in reverse order.
struct Opened {
    enum Item : uint8_t { kClip, kGroup };
    std::vector<Item> items;
};

/// A text element's span: an element holding some of its characters (text, tspan, a), in
/// the frame its style computes.
struct TextSpan {
    uint32_t element;
    Frame frame;
};
/// A glyph placed: its outline (font units, y up) maps to the text's user space by
/// `toUser`. Fonts are never released by the FontLibrary, so the pointer stays valid.
struct TextGlyph {
    uint32_t span;
    const Font* font;
    uint32_t glyph;
    dl::Affine toUser;
    float advance; ///< font units
};
/// A decoration line: a rectangle in user space, drawn before the glyphs (order 0: under-
/// and overlines) or after them (1: line-through).
struct TextLine {
    uint32_t span;
    dl::Rect rect;
    uint8_t order;
};
struct TextLayout {
    std::vector<TextSpan> spans;
    std::vector<TextGlyph> glyphs;
    std::vector<TextLine> lines;
    dl::Rect box = dl::Rect::empty(); ///< the glyph cells and lines (the bounding box)
    bool noFont = false;              ///< a span found no font at all
    bool missingGlyphs = false;       ///< a character without a glyph in its font
    bool outOfRange = false;          ///< glyphs left out: positioned past float range
};

class SvgConverter {
  public:
    /// A converter that builds its own display list, of the document's page.
    SvgConverter(const Document& document, const SvgLimits& svgLimits, const dl::Limits& limits);
    /// A converter that draws into `builder` (an SVG document drawn as an image of another);
    /// `nestingLevel` counts the documents around it.
    SvgConverter(const Document& document, const SvgLimits& svgLimits, const dl::Limits& limits,
                 dl::DisplayListBuilder& builder, uint32_t nestingLevel);

    /// Converts the whole document. Errors: kLimitExceeded (a limit, named), kInvalidArgument
    /// and others from the final validation.
    [[nodiscard]] Result<ImportResult> convert();

    /// The page of a document: its outermost svg's width × height (SVG 2 §8.2: auto is 100%,
    /// which for a standalone document is the viewBox's size, as resvg takes it; 100 × 100
    /// without either).
    /// nullopt when the svg has neither a size nor a viewBox (the drawing's extent is used).
    static std::optional<Viewport> pageSize(const Document& document);

  private:
    /// Draws the document with page space mapped by `ctm`.
    void renderDocument(const dl::Affine& ctm);

    // --- structure (svg_converter.cpp)
    void renderChildren(uint32_t element, const Frame& frame);
    /// Draws a rendering element, unless display:none or a failed conditional attribute.
    void renderElement(uint32_t element, const Frame& parent);
    /// Style, transform, clip-path, mask, opacity, blend, isolation around renderContent.
    void renderWithEffects(uint32_t element, const Frame& parent);
    void renderWithEffectsAt(uint32_t element, const Frame& parent); ///< under the depth guard
    void renderContent(uint32_t element, const Frame& frame);
    void renderUse(uint32_t element, const Frame& frame);
    /// A new viewport (svg, or symbol through use): viewBox mapping and clip.
    void renderViewport(uint32_t element, const Frame& frame);
    void renderSwitch(uint32_t element, const Frame& frame);
    bool isRecursiveUse(uint32_t use, uint32_t target) const;
    void renderShape(uint32_t element, const Frame& frame);
    /// Adds a path to draw (user space, bounds `box`) to the list; kNone, with a warning, when
    /// its coordinates are past float range.
    uint32_t addDrawnPath(const dl::PathBuilder& path, const dl::Rect& box);
    bool passesConditions(const Element& e) const;
    /// The element's own transform (CSS transform property or the attribute, about
    /// transform-origin); one that does not parse is the identity, as resvg draws it.
    dl::Affine localTransform(const Element& e, const Frame& frame) const;
    dl::Point transformOrigin(std::string_view text, const Frame& frame) const;
    /// `m` applied about e's transform-origin (CSS Transforms §6), if it has one.
    dl::Affine aboutOrigin(const dl::Affine& m, const Element& e, const Frame& frame) const;
    /// viewBox + preserveAspectRatio mapping onto the viewport (x, y, w, h); a translation to
    /// (x, y) without a valid viewBox.
    dl::Affine viewBoxTransform(const Element& e, double x, double y, double w, double h) const;
    /// A length attribute (or property) of `e` in user units; `fallback` when absent or invalid.
    double length(const Element& e, std::string_view name, Axis axis, const Frame& frame,
                  double fallback) const;
    /// The computed style of `element` from the root down its ancestors (for elements drawn
    /// out of tree order: gradient stops, pattern, mask, marker and clip contents).
    Style styleOf(uint32_t element) const;

    // --- geometry
    /// The shape's path in user space; false when the shape draws nothing (zero size).
    bool shapePath(const Element& e, const Frame& frame, dl::PathBuilder& path) const;
    /// The object bounding box (SVG 1.1 §7.11) of `element` in its own user space; empty when
    /// it draws no geometry.
    dl::Rect objectBoundingBox(uint32_t element, const Frame& frame) const;
    void unionBoundingBox(uint32_t element, const Frame& frame, const dl::Affine& m, dl::Rect& box,
                          uint32_t depth, bool withStroke = false) const;
    /// Counts an element a bounding-box walk visits (all walks of the import together, up to
    /// maxUseExpansions); false past it, and the walk stops: its caller then fails the import
    /// through checkBoxBudget.
    bool countBoxStep() const;
    /// False (and the failure set) once bounding-box walks went past their budget.
    bool checkBoxBudget();
    /// A context paint's object bounding box (SVG 2 §13.3).
    dl::Rect contextBoundingBox(const Frame& frame) const;
    /// unionBoundingBox of what a use draws, its own transform being `m`.
    void unionUseBoundingBox(uint32_t use, const Frame& frame, const dl::Affine& m, dl::Rect& box,
                             uint32_t depth, bool withStroke) const;

    // --- painting (svg_paint.cpp)
    /// Fills (stroke null) or strokes path `pathId` (user space) with `paint`; `box` is the
    /// object bounding box.
    void paintPath(uint32_t pathId, const Frame& frame, const PaintSpec& paint, float opacity,
                   const dl::Rect& box, const StrokeSpec* stroke, dl::FillRule rule);
    /// A paint server as display-list paints.
    struct ServerPaint {
        uint32_t paint = dl::kNone;
        /// A gradient's stops' opacity as a DeviceGray shading paint, or kNone when opaque.
        uint32_t opacityPaint = dl::kNone;
    };
    /// nullopt when the server paints nothing (no stops, zero-size box with
    /// objectBoundingBox units, a zero-size pattern tile).
    std::optional<ServerPaint> serverPaint(uint32_t server, const Frame& frame, const dl::Rect& box,
                                           float alpha);
    std::optional<ServerPaint> gradientPaint(uint32_t gradient, const Frame& frame,
                                             const dl::Rect& box, float alpha);
    std::optional<ServerPaint> patternPaint(uint32_t pattern, const Frame& frame,
                                            const dl::Rect& box, float alpha);
    /// The value of a gradient or pattern attribute, following href (SVG 1.1 §13.2.2).
    const std::string* serverAttribute(uint32_t server, std::string_view name) const;
    /// The server and the ones its href chain inherits from, in order, without cycles.
    std::vector<uint32_t> hrefChain(uint32_t server) const;
    /// The first element of the href chain with children of its own (stops for a gradient,
    /// content for a pattern).
    uint32_t serverWithChildren(uint32_t server) const;
    /// A DeviceRGB paint of `color` at alpha × its alpha, shared with an equal one added before.
    uint32_t solidPaint(const Color& color, float alpha, bool antialias = true);
    /// The display list's stroke for `stroke`, shared with an equal one added before.
    uint32_t strokeId(const StrokeSpec& stroke);
    std::optional<StrokeSpec> strokeStyle(const Frame& frame);
    /// Resolves currentColor and context paints.
    PaintSpec resolvePaint(const PaintSpec& paint, const Frame& frame) const;

    // --- clipping, masking, markers (svg_masking.cpp)
    /// Opens what clip path `clipPath` asks for (a clip push, or a group masked by the union
    /// of its children) into `opened`; false when nothing may be drawn.
    bool openClipPath(uint32_t clipPath, const Frame& frame, const dl::Rect& box, Opened& opened);
    /// The soft mask of `mask` over an element with bounding box `box`; nullopt when the
    /// element must not be drawn (an empty mask region).
    std::optional<uint32_t> maskSoftMask(uint32_t mask, const Frame& frame, const dl::Rect& box);
    /// Whether following `mask` properties from `mask` reaches a mask being drawn.
    bool maskChainReturns(uint32_t mask) const;
    void renderMarkers(const dl::PathBuilder& path, const Frame& frame);
    /// A marker at `at`; `start`: the path's first vertex (orient="auto-start-reverse").
    void renderMarker(uint32_t marker, const Frame& frame, dl::Point at, double angleDeg,
                      double strokeWidth, bool start);
    /// The shapes a clip path is made of (SVG 1.1 §14.3.5: shapes, and uses of shapes), each in
    /// its frame; `content` is the clip path's content frame.
    std::vector<ClipChild> clipChildren(uint32_t clipPath, const Frame& content) const;
    /// A text element's clip children: one per run of glyphs of one span (textClipPaths).
    void appendTextChildren(uint32_t text, const Frame& frame, std::vector<ClipChild>& out) const;
    /// The path of a clip path's child; false when it draws nothing (invisible, zero-size).
    bool clipChildPath(const ClipChild& child, dl::PathBuilder& path) const;
    /// Fills a clip path's child opaque (the content of a clip path's alpha mask), under the
    /// child's own clip-path.
    void drawClipChild(const ClipChild& child);

    // --- text (svg_text.cpp)
    struct TextContent;
    /// Appends the characters of `element` (text, tspan or a, drawn in `frame`) and their
    /// positions, spans and decorations.
    void collectText(uint32_t element, const Frame& frame, TextContent& content,
                     uint32_t depth) const;
    /// Lays out text element `element` whose style `frame` computes.
    TextLayout layoutText(uint32_t element, const Frame& frame) const;
    void renderText(uint32_t element, const Frame& frame);
    /// Per run of a text element's glyphs of one span, their outlines with that span's
    /// decorations, or nothing where the span is invisible (a clip path's children).
    std::vector<dl::PathBuilder> textClipPaths(uint32_t element, const Frame& frame) const;

    // --- images (svg_image.cpp)
    void renderImage(uint32_t element, const Frame& frame);
    dl::Rect imageViewportRect(const Element& e, const Frame& frame) const;

    // --- references
    /// The element e's href (a local IRI) names, or kNoElement.
    uint32_t hrefTarget(const Element& e) const;
    /// The non-foreign element `id` names if its name is one of `names`; else kNoElement.
    uint32_t referenced(std::string_view id, std::initializer_list<std::string_view> names) const;
    /// Enters a reference (use, clip, mask, pattern, marker): false when it recurses (the
    /// recursive link is ignored) or goes deeper than maxReferenceDepth (a failure). A use's
    /// target (`useTarget`) recurses only when it is entered again through uses alone: a use
    /// draws a copy of its target, so the same path drawn again inside a marker (or pattern,
    /// clip, mask) that it or a copy of it references is no cycle. That marker is on the stack,
    /// and entering it again is one, so every recursion still ends.
    bool enterReference(uint32_t element, bool useTarget = false);
    void leaveReference(uint32_t element);
    /// Whether `element` is being drawn through a reference now.
    bool onReferenceStack(uint32_t element) const;
    /// Counts an element drawn through a reference; false (and the failure set) past the limit.
    bool countExpansion();
    /// Counts a shape or image drawn; false (and the failure set) past the display list's
    /// maxCommands.
    bool countDrawn();
    void close(Opened& opened);

    uint32_t transformId(const dl::Affine& m) { return mBuilder.addTransform(m); }
    void fail(Status status) {
        if (mFailure.isOk()) mFailure = std::move(status);
    }

    const Document& mDoc;
    const SvgLimits mSvgLimits;
    const dl::Limits mLimits;
    dl::DisplayListBuilder mOwnBuilder; ///< unused when drawing into another's
    dl::DisplayListBuilder& mBuilder;
    uint32_t mNestingLevel = 0;
    Warnings mWarnings;
    Viewport mRootSize;
    std::optional<Length> mUseWidth, mUseHeight;           ///< a <use>'s size for the svg it draws
    std::map<std::array<float, 5>, uint32_t> mSolidPaints; ///< r, g, b, alpha, aa → paint
    std::vector<std::pair<StrokeSpec, uint32_t>> mStrokes; ///< strokes added, up to 64
    struct Reference {
        uint32_t element;
        bool useTarget;
    };
    std::vector<Reference> mReferenceStack;
    uint64_t mExpansions = 0;
    mutable uint64_t mBoxSteps = 0; ///< elements visited by bounding-box walks
    uint64_t mDrawn = 0;            ///< shapes and images drawn
    uint32_t mDrawDepth = 0;        ///< renderWithEffects calls open
    /// isRecursiveUse: per use target, the elements its expansion reaches (sorted), and a
    /// marker per element for the search, left all zero between searches.
    mutable std::unordered_map<uint32_t, std::vector<uint32_t>> mReach;
    mutable std::vector<uint8_t> mReachSeen;
    Status mFailure;
};

} // namespace tessera::import::svg
