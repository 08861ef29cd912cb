#pragma once
/// \file
/// Computed style: the inherited SVG properties an element paints with (SVG 1.1 §6.14,
/// "Inherited: yes"), resolved from its cascaded properties (svg_css.h) and its parent's
/// computed style; and lengths resolved against a viewport (SVG 1.1 §7.10).

#include "svg_dom.h"
#include "svg_font.h"
#include "svg_values.h"
#include "tessera/dl/types.h"

#include <array>
#include <string>
#include <vector>

namespace tessera::import::svg {

/// A fill or stroke value (SVG 1.1 §11.2 <paint>, SVG 2 context-fill / context-stroke).
struct PaintSpec {
    enum class Kind : uint8_t {
        kNone,
        kColor,
        kCurrentColor,
        kServer,
        kContextFill,
        kContextStroke
    };
    Kind kind = Kind::kNone;
    Color color;        ///< kColor
    std::string server; ///< kServer: the id of a gradient or pattern
    /// kServer: what to paint when the reference is not a paint server (kNone, kColor or
    /// kCurrentColor); without one an invalid reference paints nothing.
    Kind fallbackKind = Kind::kNone;
    Color fallbackColor;
};

/// Parses a <paint>; nullopt when the value is not one (the declaration is then ignored).
std::optional<PaintSpec> parsePaint(std::string_view text);

/// The viewport percentages refer to (SVG 1.1 §7.10): its width and height in user units.
struct Viewport {
    double width = 100, height = 100;
};

enum class Axis : uint8_t { kX, kY, kOther };

/// A length in user units: percentages of the viewport's width, height or normalized diagonal
/// (sqrt((w² + h²) / 2)) by `axis`; em = `fontSize`, ex = fontSize / 2; absolute units at 96
/// CSS px per inch.
double resolveLength(const Length& length, Axis axis, const Viewport& viewport, double fontSize);

/// The inherited properties, computed.
struct Style {
    PaintSpec fill{PaintSpec::Kind::kColor, Color{0, 0, 0, 1}, {}, {}, {}};
    PaintSpec stroke;
    float fillOpacity = 1, strokeOpacity = 1;
    dl::FillRule fillRule = dl::FillRule::kNonZero;
    dl::FillRule clipRule = dl::FillRule::kNonZero;
    Length strokeWidth{1, LengthUnit::kNone};
    dl::LineCap lineCap = dl::LineCap::kButt;
    dl::LineJoin lineJoin = dl::LineJoin::kMiter;
    float miterLimit = 4;
    std::vector<Length> dashArray; ///< empty = solid
    Length dashOffset;
    Color color{0, 0, 0, 1};
    bool visible = true;
    std::string markerStart, markerMid, markerEnd; ///< ids, empty = none
    /// Paint order of fill (0), stroke (1) and markers (2) (SVG 2 paint-order).
    std::array<uint8_t, 3> paintOrder = {0, 1, 2};
    double fontSize = 12; ///< user units (resvg's default medium)
    // Text (SVG 1.1 §10.10, CSS Fonts §3, CSS Text §8): all inherited.
    std::vector<std::string> fontFamilies; ///< font-family in order; empty = the default (serif)
    int fontWeight = 400;
    FontSlant fontSlant = FontSlant::kNormal;
    enum class Anchor : uint8_t { kStart, kMiddle, kEnd };
    Anchor textAnchor = Anchor::kStart;
    double letterSpacing = 0, wordSpacing = 0; ///< user units
    bool preserveSpace = false;                ///< xml:space="preserve"
    bool smoothImages = true;  ///< image-rendering other than optimizeSpeed / pixelated
    bool antialias = true;     ///< shape-rendering other than crispEdges / optimizeSpeed
    bool textAntialias = true; ///< text-rendering other than optimizeSpeed (text ignores the above)
};

/// The computed style of `element` whose parent computed `parent`. Values that do not parse
/// are ignored (the parent's stays), as CSS ignores an invalid declaration.
Style computeStyle(const Style& parent, const Element& element, const Viewport& viewport);

/// A number or percentage in [0, 1] (opacity-like properties); nullopt when it does not parse.
std::optional<float> parseOpacity(std::string_view text);

} // namespace tessera::import::svg
