// Computed style. Each inherited property: absent or `inherit` keeps the parent's value; a
// value that parses replaces it; one that does not is ignored.
#include "svg_style.h"

#include <cmath>

namespace tessera::import::svg {
namespace {

using Kind = PaintSpec::Kind;

std::optional<Kind> keywordPaint(std::string_view text) {
    if (text == "none") return Kind::kNone;
    if (text == "currentColor" || text == "currentcolor") return Kind::kCurrentColor;
    if (text == "context-fill") return Kind::kContextFill;
    if (text == "context-stroke") return Kind::kContextStroke;
    return std::nullopt;
}

template <class Parse> void apply(const Element& e, std::string_view name, Parse parse) {
    const std::string* value = e.property(name);
    if (!value) return;
    const std::string_view text = trim(*value);
    if (text == "inherit" || text.empty()) return;
    parse(text);
}

std::optional<dl::LineCap> parseCap(std::string_view t) {
    if (t == "butt") return dl::LineCap::kButt;
    if (t == "round") return dl::LineCap::kRound;
    if (t == "square") return dl::LineCap::kSquare;
    return std::nullopt;
}

std::optional<dl::LineJoin> parseJoin(std::string_view t) {
    if (t == "miter" || t == "miter-clip" || t == "arcs") return dl::LineJoin::kMiter;
    if (t == "round") return dl::LineJoin::kRound;
    if (t == "bevel") return dl::LineJoin::kBevel;
    return std::nullopt;
}

std::optional<dl::FillRule> parseRule(std::string_view t) {
    if (t == "nonzero") return dl::FillRule::kNonZero;
    if (t == "evenodd") return dl::FillRule::kEvenOdd;
    return std::nullopt;
}

/// A marker property: `none` or a FuncIRI; nullopt when invalid.
std::optional<std::string> parseMarker(std::string_view t) {
    if (t == "none") return std::string();
    const auto id = parseFuncIri(t);
    if (!id) return std::nullopt;
    return std::string(*id);
}

std::optional<std::array<uint8_t, 3>> parsePaintOrder(std::string_view t) {
    if (t == "normal") return std::array<uint8_t, 3>{0, 1, 2};
    std::array<uint8_t, 3> order{};
    size_t count = 0;
    bool seen[3] = {};
    while (!(t = trim(t)).empty()) {
        const size_t end = std::min(t.find_first_of(" \t\n\r"), t.size());
        const std::string_view word = t.substr(0, end);
        t.remove_prefix(end);
        const int which = word == "fill" ? 0 : word == "stroke" ? 1 : word == "markers" ? 2 : -1;
        if (which < 0 || seen[which]) return std::nullopt;
        seen[which] = true;
        order[count++] = uint8_t(which);
    }
    if (count == 0) return std::nullopt;
    for (uint8_t k = 0; k < 3; ++k) // the omitted ones follow in their default order
        if (!seen[k]) order[count++] = k;
    return order;
}

} // namespace

std::optional<PaintSpec> parsePaint(std::string_view text) {
    text = trim(text);
    PaintSpec paint;
    if (const auto keyword = keywordPaint(text)) {
        paint.kind = *keyword;
        return paint;
    }
    std::string_view rest;
    if (const auto id = parseFuncIri(text, &rest)) {
        paint.kind = Kind::kServer;
        paint.server = std::string(*id);
        if (!rest.empty()) {
            if (const auto keyword = keywordPaint(rest)) {
                paint.fallbackKind = *keyword;
            } else if (const auto color = parseColor(rest)) {
                paint.fallbackKind = Kind::kColor;
                paint.fallbackColor = *color;
            }
        }
        return paint;
    }
    const auto color = parseColor(text);
    if (!color) return std::nullopt;
    paint.kind = Kind::kColor;
    paint.color = *color;
    return paint;
}

double resolveLength(const Length& length, Axis axis, const Viewport& viewport, double fontSize) {
    switch (length.unit) {
    case LengthUnit::kNone:
    case LengthUnit::kPx: return length.value;
    case LengthUnit::kPt: return length.value * 4.0 / 3.0;
    case LengthUnit::kPc: return length.value * 16.0;
    case LengthUnit::kMm: return length.value * 96.0 / 25.4;
    case LengthUnit::kCm: return length.value * 96.0 / 2.54;
    case LengthUnit::kIn: return length.value * 96.0;
    case LengthUnit::kEm: return length.value * fontSize;
    case LengthUnit::kEx: return length.value * fontSize / 2.0;
    case LengthUnit::kPercent: {
        const double base =
            axis == Axis::kX ? viewport.width
            : axis == Axis::kY
                ? viewport.height
                : std::sqrt((viewport.width * viewport.width + viewport.height * viewport.height) /
                            2.0);
        return length.value / 100.0 * base;
    }
    }
    return length.value;
}

std::optional<float> parseOpacity(std::string_view text) {
    text = trim(text);
    double scale = 1;
    if (!text.empty() && text.back() == '%') {
        text.remove_suffix(1);
        scale = 0.01;
    }
    const auto value = parseNumber(text);
    if (!value) return std::nullopt;
    return float(std::clamp(*value * scale, 0.0, 1.0));
}

Style computeStyle(const Style& parent, const Element& e, const Viewport& viewport) {
    Style s = parent;
    apply(e, "font-size", [&](std::string_view t) {
        if (const auto l = parseLength(t); l && l->value >= 0)
            s.fontSize = l->unit == LengthUnit::kPercent
                             ? parent.fontSize * l->value / 100.0
                             : resolveLength(*l, Axis::kOther, viewport, parent.fontSize);
    });
    apply(e, "color", [&](std::string_view t) {
        if (t == "currentColor") return;
        if (const auto c = parseColor(t)) s.color = *c;
    });
    apply(e, "fill", [&](std::string_view t) {
        if (const auto p = parsePaint(t)) s.fill = *p;
    });
    apply(e, "stroke", [&](std::string_view t) {
        if (const auto p = parsePaint(t)) s.stroke = *p;
    });
    apply(e, "fill-opacity", [&](std::string_view t) {
        if (const auto v = parseOpacity(t)) s.fillOpacity = *v;
    });
    apply(e, "stroke-opacity", [&](std::string_view t) {
        if (const auto v = parseOpacity(t)) s.strokeOpacity = *v;
    });
    apply(e, "fill-rule", [&](std::string_view t) {
        if (const auto v = parseRule(t)) s.fillRule = *v;
    });
    apply(e, "clip-rule", [&](std::string_view t) {
        if (const auto v = parseRule(t)) s.clipRule = *v;
    });
    apply(e, "stroke-width", [&](std::string_view t) {
        if (const auto l = parseLength(t); l && l->value >= 0) s.strokeWidth = *l;
    });
    apply(e, "stroke-linecap", [&](std::string_view t) {
        if (const auto v = parseCap(t)) s.lineCap = *v;
    });
    apply(e, "stroke-linejoin", [&](std::string_view t) {
        if (const auto v = parseJoin(t)) s.lineJoin = *v;
    });
    apply(e, "stroke-miterlimit", [&](std::string_view t) {
        if (const auto v = parseNumber(t); v && *v >= 1 && *v < 1e30) s.miterLimit = float(*v);
    });
    apply(e, "stroke-dasharray", [&](std::string_view t) {
        if (t == "none") {
            s.dashArray.clear();
        } else if (const auto list = parseLengthList(t)) {
            s.dashArray = *list;
        }
    });
    apply(e, "stroke-dashoffset", [&](std::string_view t) {
        if (const auto l = parseLength(t)) s.dashOffset = *l;
    });
    apply(e, "visibility", [&](std::string_view t) {
        if (t == "visible") s.visible = true;
        if (t == "hidden" || t == "collapse") s.visible = false;
    });
    apply(e, "marker-start", [&](std::string_view t) {
        if (const auto m = parseMarker(t)) s.markerStart = *m;
    });
    apply(e, "marker-mid", [&](std::string_view t) {
        if (const auto m = parseMarker(t)) s.markerMid = *m;
    });
    apply(e, "marker-end", [&](std::string_view t) {
        if (const auto m = parseMarker(t)) s.markerEnd = *m;
    });
    apply(e, "paint-order", [&](std::string_view t) {
        if (const auto v = parsePaintOrder(t)) s.paintOrder = *v;
    });
    apply(e, "shape-rendering", [&](std::string_view t) {
        // SVG 1.1 §15.7: crispEdges and optimizeSpeed may turn antialiasing off (resvg does).
        if (t == "crispEdges" || t == "optimizeSpeed") s.antialias = false;
        if (t == "auto" || t == "geometricPrecision" || t == "optimizeQuality") s.antialias = true;
    });
    apply(e, "font-family", [&](std::string_view t) {
        if (auto families = parseFontFamilies(t); !families.empty())
            s.fontFamilies = std::move(families);
    });
    apply(e, "font-weight", [&](std::string_view t) {
        // CSS Fonts §3.2, bolder and lighter by its table of relative weights.
        const int p = parent.fontWeight;
        if (t == "normal")
            s.fontWeight = 400;
        else if (t == "bold")
            s.fontWeight = 700;
        else if (t == "bolder")
            s.fontWeight = p < 350 ? 400 : p < 550 ? 700 : 900;
        else if (t == "lighter")
            s.fontWeight = p < 550 ? 100 : p < 750 ? 400 : 700;
        else if (const auto v = parseNumber(t); v && *v >= 1 && *v <= 1000)
            s.fontWeight = int(*v);
    });
    apply(e, "font-style", [&](std::string_view t) {
        if (t == "normal") s.fontSlant = FontSlant::kNormal;
        if (t == "italic") s.fontSlant = FontSlant::kItalic;
        if (t.starts_with("oblique")) s.fontSlant = FontSlant::kOblique;
    });
    apply(e, "text-anchor", [&](std::string_view t) {
        if (t == "start") s.textAnchor = Style::Anchor::kStart;
        if (t == "middle") s.textAnchor = Style::Anchor::kMiddle;
        if (t == "end") s.textAnchor = Style::Anchor::kEnd;
    });
    const auto spacing = [&](std::string_view t, double& out) {
        if (t == "normal")
            out = 0;
        else if (const auto l = parseLength(t); l && l->unit != LengthUnit::kPercent)
            out = resolveLength(*l, Axis::kOther, viewport, s.fontSize);
    };
    apply(e, "letter-spacing", [&](std::string_view t) { spacing(t, s.letterSpacing); });
    apply(e, "word-spacing", [&](std::string_view t) { spacing(t, s.wordSpacing); });
    if (const std::string* space = e.attribute("xml:space")) {
        if (*space == "preserve") s.preserveSpace = true;
        if (*space == "default") s.preserveSpace = false;
    }
    apply(e, "text-rendering", [&](std::string_view t) {
        // SVG 1.1 §15.7: optimizeSpeed may turn antialiasing off (resvg does).
        s.textAntialias = t != "optimizeSpeed";
    });
    apply(e, "image-rendering", [&](std::string_view t) {
        s.smoothImages = !(t == "optimizeSpeed" || t == "pixelated" || t == "crisp-edges");
    });
    return s;
}

} // namespace tessera::import::svg
