// Paint: solid colors, strokes, linear and radial gradients (SVG 1.1 §13.2) as axial and radial
// shadings with a sampled function of the stops, spread methods by extending the function's
// domain over the painted area, stop opacity as a luminosity soft mask, and patterns (§13.3) as
// tiling patterns.
#include "svg_converter.h"
#include "svg_geometry.h"

#include <algorithm>
#include <cmath>

namespace tessera::import::svg {
namespace {

/// One gradient stop (SVG 1.1 §13.2.4), offsets made monotonic.
struct Stop {
    double offset;
    Color color; ///< alpha = stop-opacity × the color's alpha
};

Color colorAt(const std::vector<Stop>& stops, double t) {
    if (t <= stops.front().offset) return stops.front().color;
    if (t >= stops.back().offset) return stops.back().color;
    for (size_t i = 1; i < stops.size(); ++i) {
        if (t > stops[i].offset) continue;
        const Stop& a = stops[i - 1];
        const Stop& b = stops[i];
        const double span = b.offset - a.offset;
        const float u = span > 0 ? float((t - a.offset) / span) : 1.0f;
        return {a.color.r + (b.color.r - a.color.r) * u, a.color.g + (b.color.g - a.color.g) * u,
                a.color.b + (b.color.b - a.color.b) * u, a.color.a + (b.color.a - a.color.a) * u};
    }
    return stops.back().color;
}

enum class Spread : uint8_t { kPad, kReflect, kRepeat };

/// The gradient parameter after the spread method (SVG 1.1 §13.2.3 spreadMethod).
double spreadT(double t, Spread spread) {
    if (spread == Spread::kRepeat) return t - std::floor(t);
    if (spread == Spread::kReflect) {
        const double m = std::fmod(std::fabs(t), 2.0);
        return m > 1 ? 2 - m : m;
    }
    return t;
}

} // namespace

PaintSpec SvgConverter::resolvePaint(const PaintSpec& paint, const Frame& frame) const {
    using Kind = PaintSpec::Kind;
    PaintSpec p = paint;
    if (p.kind == Kind::kContextFill) p = frame.contextFill;
    if (p.kind == Kind::kContextStroke) p = frame.contextStroke;
    if (p.kind == Kind::kCurrentColor) {
        p.kind = Kind::kColor;
        p.color = frame.style.color;
    }
    if (p.fallbackKind == Kind::kCurrentColor) {
        p.fallbackKind = Kind::kColor;
        p.fallbackColor = frame.style.color;
    }
    return p;
}

uint32_t SvgConverter::solidPaint(const Color& color, float alpha, bool antialias) {
    // One paint per color, alpha and antialiasing: documents repeat a few colors many times.
    const std::array<float, 5> key{color.r, color.g, color.b,
                                   std::clamp(alpha * color.a, 0.0f, 1.0f),
                                   antialias ? 1.0f : 0.0f};
    const auto it = mSolidPaints.find(key);
    if (it != mSolidPaints.end()) return it->second;
    const float rgb[3] = {color.r, color.g, color.b};
    const uint32_t id = mBuilder.addSolidPaint(dl::kDeviceRGB, rgb, key[3]);
    mBuilder.data().paints[id].antialias = antialias;
    mSolidPaints.emplace(key, id);
    return id;
}

uint32_t SvgConverter::strokeId(const StrokeSpec& stroke) {
    for (const auto& [spec, id] : mStrokes)
        if (spec.dashes == stroke.dashes && spec.style.width == stroke.style.width &&
            spec.style.join == stroke.style.join && spec.style.cap == stroke.style.cap &&
            spec.style.miterLimit == stroke.style.miterLimit &&
            spec.style.dashPhase == stroke.style.dashPhase)
            return id;
    const uint32_t id = mBuilder.addStroke(stroke.style, stroke.dashes);
    if (mStrokes.size() < 64) mStrokes.emplace_back(stroke, id); // a short list of recent ones
    return id;
}

std::optional<StrokeSpec> SvgConverter::strokeStyle(const Frame& frame) {
    const Style& s = frame.style;
    if (s.stroke.kind == PaintSpec::Kind::kNone) return std::nullopt;
    const double width = resolveLength(s.strokeWidth, Axis::kOther, frame.viewport, s.fontSize);
    if (!(width > 0) || !inFloatRange({width})) return std::nullopt;
    dl::StrokeStyle style;
    style.width = float(width);
    style.cap = s.lineCap;
    style.join = s.lineJoin;
    style.miterLimit = s.miterLimit;
    std::vector<float> dashes;
    double sum = 0;
    bool valid = true;
    for (const Length& l : s.dashArray) {
        const double d = resolveLength(l, Axis::kOther, frame.viewport, s.fontSize);
        if (d < 0 || !inFloatRange({d})) valid = false;
        sum += d;
        dashes.push_back(float(d));
    }
    // SVG 1.1 §11.4: a negative entry is an error and a zero sum draws a solid line.
    const double offset = resolveLength(s.dashOffset, Axis::kOther, frame.viewport, s.fontSize);
    if (!valid || !(sum > 0) || !inFloatRange({sum, offset}) || dashes.size() > mLimits.maxDashes)
        dashes.clear();
    style.dashPhase = dashes.empty() ? 0 : float(offset);
    if (dashes.size() % 2 == 1 && dashes.size() * 2 <= mLimits.maxDashes) {
        const size_t n = dashes.size();
        for (size_t i = 0; i < n; ++i)
            dashes.push_back(dashes[i]);
    }
    return StrokeSpec{style, std::move(dashes)};
}

void SvgConverter::paintPath(uint32_t pathId, const Frame& frame, const PaintSpec& spec,
                             float opacity, const dl::Rect& box, const StrokeSpec* stroke,
                             dl::FillRule rule) {
    using Kind = PaintSpec::Kind;
    const PaintSpec paint = resolvePaint(spec, frame);
    const uint32_t transform = transformId(frame.ctm);
    const uint32_t strokeIndex = stroke ? strokeId(*stroke) : dl::kNone;
    const auto emit = [&](uint32_t paintId) {
        if (stroke)
            mBuilder.strokePath(pathId, transform, strokeIndex, paintId);
        else
            mBuilder.fillPath(pathId, transform, rule, paintId);
    };
    const bool antialias = frame.style.antialias;
    if (paint.kind == Kind::kColor) {
        emit(solidPaint(paint.color, opacity, antialias));
        return;
    }
    if (paint.kind != Kind::kServer) return;
    const uint32_t server =
        referenced(paint.server, {"linearGradient", "radialGradient", "pattern"});
    if (server == kNoElement) {
        // SVG 1.1 §11.2: the fallback, else nothing (resvg draws nothing, as we do).
        if (paint.fallbackKind == Kind::kColor)
            emit(solidPaint(paint.fallbackColor, opacity, antialias));
        return;
    }
    // A context paint's server is laid out on the context element (SVG 2 §13.3).
    const bool fromContext = spec.kind == Kind::kContextFill || spec.kind == Kind::kContextStroke;
    Frame serverFrame = frame;
    if (fromContext) serverFrame.ctm = frame.contextCtm;
    const dl::Rect serverBox = fromContext ? contextBoundingBox(frame) : box;
    if (!checkBoxBudget()) return;
    const auto sp = serverPaint(server, serverFrame, serverBox, opacity);
    if (!sp) {
        // A server that paints nothing (no stops, a zero-size box): the fallback, if any, as
        // resvg does (painting/fill/invalid-FuncIRI-with-a-fallback-color).
        if (paint.fallbackKind == Kind::kColor)
            emit(solidPaint(paint.fallbackColor, opacity, antialias));
        return;
    }
    if (sp->opacityPaint == dl::kNone) {
        emit(sp->paint);
        return;
    }
    // Stop opacity: the gradient drawn through a luminosity mask of the same gradient's
    // opacities (PDF 32000-1:2008 §11.6.5.2), which covers the area once, so edge coverage is
    // applied by the fill alone.
    dl::SoftMask mask;
    mask.kind = dl::SoftMaskKind::kLuminosity;
    mask.content = mBuilder.beginSubList();
    mBuilder.fillShading(sp->opacityPaint);
    mBuilder.endSubList();
    dl::Group group;
    group.isolated = true;
    group.softMask = mBuilder.addSoftMask(std::move(mask));
    mBuilder.beginGroup(mBuilder.addGroup(group));
    emit(sp->paint);
    mBuilder.endGroup();
}

std::optional<SvgConverter::ServerPaint>
SvgConverter::serverPaint(uint32_t server, const Frame& frame, const dl::Rect& box, float alpha) {
    if (mDoc.at(server).name == "pattern") return patternPaint(server, frame, box, alpha);
    return gradientPaint(server, frame, box, alpha);
}

std::vector<uint32_t> SvgConverter::hrefChain(uint32_t server) const {
    // SVG 1.1 §13.2.2, §13.3: a gradient inherits from gradients, a pattern from patterns;
    // a cycle (or a chain over 64) ends the chain.
    const bool pattern = mDoc.at(server).name == "pattern";
    std::vector<uint32_t> chain;
    for (uint32_t i = server; i != kNoElement && chain.size() <= 64;) {
        if (std::find(chain.begin(), chain.end(), i) != chain.end()) break;
        chain.push_back(i);
        const std::string* href = mDoc.at(i).attribute("href");
        const auto id = href ? parseLocalIri(*href) : std::nullopt;
        i = !id       ? kNoElement
            : pattern ? referenced(*id, {"pattern"})
                      : referenced(*id, {"linearGradient", "radialGradient"});
    }
    return chain;
}

const std::string* SvgConverter::serverAttribute(uint32_t server, std::string_view name) const {
    // Geometry comes only from gradients of the same kind (SVG 1.1 §13.2.2: a linear gradient
    // has no r); units, transform and spread from any (linearGradient/attributes-via-xlink-href-
    // from-radialGradient).
    static constexpr std::string_view kShared[] = {"gradientUnits", "gradientTransform",
                                                   "spreadMethod", "transform-origin"};
    const bool shared =
        std::find(std::begin(kShared), std::end(kShared), name) != std::end(kShared);
    const std::string& kind = mDoc.at(server).name;
    for (const uint32_t i : hrefChain(server)) {
        const Element& e = mDoc.at(i);
        if (const std::string* v = e.attribute(name); v && (shared || e.name == kind)) return v;
    }
    return nullptr;
}

uint32_t SvgConverter::serverWithChildren(uint32_t server) const {
    // A gradient's stops, a pattern's content (any non-foreign child).
    const bool stops = mDoc.at(server).name != "pattern";
    for (const uint32_t i : hrefChain(server))
        for (const uint32_t c : mDoc.at(i).children)
            if (!mDoc.at(c).foreign && (!stops || mDoc.at(c).name == "stop")) return i;
    return kNoElement;
}

std::optional<SvgConverter::ServerPaint> SvgConverter::gradientPaint(uint32_t gradient,
                                                                     const Frame& frame,
                                                                     const dl::Rect& box,
                                                                     float alpha) {
    const Element& g = mDoc.at(gradient);
    const bool radial = g.name == "radialGradient";
    // Stops (SVG 1.1 §13.2.4): offsets clamped to [0, 1] and to at least the previous one.
    std::vector<Stop> stops;
    const uint32_t owner = serverWithChildren(gradient);
    if (owner == kNoElement) return std::nullopt;
    const Style ownerStyle = styleOf(owner);
    for (const uint32_t c : mDoc.at(owner).children) {
        const Element& s = mDoc.at(c);
        if (s.foreign || s.name != "stop") continue;
        const Style style = computeStyle(ownerStyle, s, frame.viewport);
        // A number or a percentage, clamped to [0, 1]: opacity's grammar.
        const std::string* o = s.attribute("offset");
        double offset = o ? parseOpacity(*o).value_or(0) : 0;
        if (!stops.empty()) offset = std::max(offset, stops.back().offset);
        Color color{0, 0, 0, 1};
        const std::string* sc = s.property("stop-color");
        // stop-color is not inherited, but `inherit` takes the parent's (stop/stop-color-with-
        // inherit-1).
        for (uint32_t p = s.parent; sc && trim(*sc) == "inherit" && p != kNoElement;
             p = mDoc.at(p).parent)
            sc = mDoc.at(p).property("stop-color");
        if (sc) {
            const std::string_view t = trim(*sc);
            if (t == "currentColor")
                color = style.color;
            else if (const auto parsed = parseColor(t))
                color = *parsed;
        }
        if (const std::string* so = s.property("stop-opacity"))
            color.a *= parseOpacity(*so).value_or(1);
        stops.push_back({offset, color});
    }
    if (stops.empty()) return std::nullopt;
    if (stops.size() == 1)
        return ServerPaint{solidPaint(stops[0].color, alpha, frame.style.antialias), dl::kNone};

    const std::string* unitsText = serverAttribute(gradient, "gradientUnits");
    const bool userSpace = unitsText && trim(*unitsText) == "userSpaceOnUse";
    dl::Affine units;
    if (!userSpace) {
        // SVG 1.1 §7.11: objectBoundingBox on a box without width or height paints nothing.
        if (!(box.width() > 0 && box.height() > 0)) return std::nullopt;
        units = {box.width(), 0, 0, box.height(), box.x0, box.y0};
    }
    const std::string* transformText = serverAttribute(gradient, "gradientTransform");
    dl::Affine gradientTransform;
    if (transformText)
        gradientTransform =
            aboutOrigin(parseTransform(*transformText).value_or(dl::Affine{}), g, frame);
    // A transform that cannot be inverted is ignored, as resvg does
    // (radialGradient/invalid-gradientTransform).
    if (!gradientTransform.isFinite() || gradientTransform.determinant() == 0)
        gradientTransform = dl::Affine::identity();
    const dl::Affine toUser = gradientTransform.then(units);
    if (toUser.determinant() == 0) return std::nullopt;
    const Viewport unitViewport = userSpace ? frame.viewport : Viewport{1, 1};
    const auto coordinate = [&](std::string_view name, Axis axis, double fallbackPercent) {
        const std::string* t = serverAttribute(gradient, name);
        const auto l = t ? parseLength(*t) : std::nullopt;
        const Length value = l ? *l : Length{fallbackPercent, LengthUnit::kPercent};
        return resolveLength(value, axis, unitViewport, frame.style.fontSize);
    };
    const std::string* spreadText = serverAttribute(gradient, "spreadMethod");
    const Spread spread = !spreadText                      ? Spread::kPad
                          : trim(*spreadText) == "reflect" ? Spread::kReflect
                          : trim(*spreadText) == "repeat"  ? Spread::kRepeat
                                                           : Spread::kPad;

    dl::Shading shading;
    shading.space = dl::kDeviceRGB;
    shading.extend = {true, true};
    if (radial) {
        const double cx = coordinate("cx", Axis::kX, 50), cy = coordinate("cy", Axis::kY, 50);
        const double r = coordinate("r", Axis::kOther, 50);
        const double fx = serverAttribute(gradient, "fx") ? coordinate("fx", Axis::kX, 50) : cx;
        const double fy = serverAttribute(gradient, "fy") ? coordinate("fy", Axis::kY, 50) : cy;
        double fr = std::max(0.0, coordinate("fr", Axis::kOther, 0));
        if (!(r > 0))
            return ServerPaint{solidPaint(stops.back().color, alpha, frame.style.antialias),
                               dl::kNone};
        // A focal circle as large as the end circle leaves no ramp between them: the first stop
        // inside, the last outside (radialGradient/fr=0.5).
        if (fr >= r) fr = r * (1 - 1.0 / 1024);
        shading.kind = dl::ShadingKind::kRadial;
        shading.coords = {float(fx), float(fy), float(fr), float(cx), float(cy), float(r)};
    } else {
        const double x1 = coordinate("x1", Axis::kX, 0), y1 = coordinate("y1", Axis::kY, 0);
        const double x2 = coordinate("x2", Axis::kX, 100), y2 = coordinate("y2", Axis::kY, 0);
        // SVG 1.1 §13.2.2: coincident ends paint the last stop's color.
        if (x1 == x2 && y1 == y2)
            return ServerPaint{solidPaint(stops.back().color, alpha, frame.style.antialias),
                               dl::kNone};
        shading.kind = dl::ShadingKind::kAxial;
        shading.coords = {float(x1), float(y1), float(x2), float(y2), 0, 0};
    }
    // Coordinates past the float range paint nothing (the fallback, if any).
    for (const float c : shading.coords)
        if (!inFloatRange({double(c)})) return std::nullopt;
    // Reflect and repeat: extend the domain over the box (in gradient space), so the sampled
    // function carries every period the painted area reaches.
    double t0 = 0, t1 = 1;
    if (spread != Spread::kPad) {
        const dl::Affine toGradient = toUser.inverse();
        const float grow = std::max(box.width(), box.height());
        const dl::Rect area{box.x0 - grow, box.y0 - grow, box.x1 + grow, box.y1 + grow};
        const dl::Point corners[4] = {
            {area.x0, area.y0}, {area.x1, area.y0}, {area.x0, area.y1}, {area.x1, area.y1}};
        double tMax = 1, tMin = 0;
        const auto& c = shading.coords;
        for (const dl::Point corner : corners) {
            const dl::Point p = toGradient.apply(corner);
            double t;
            if (!radial) {
                const double dx = c[2] - c[0], dy = c[3] - c[1];
                t = ((p.x - c[0]) * dx + (p.y - c[1]) * dy) / (dx * dx + dy * dy);
            } else {
                // the largest t whose circle passes through p bounds the periods needed
                const double dist = std::hypot(p.x - c[0], p.y - c[1]);
                const double grow1 = c[5] - c[2] - std::hypot(c[3] - c[0], c[4] - c[1]);
                t = grow1 > 1e-6 ? (dist - c[2]) / grow1 + 1 : 64;
            }
            tMax = std::max(tMax, t);
            tMin = std::min(tMin, t);
        }
        t1 = std::min(std::ceil(tMax), 64.0);
        t0 = radial ? 0 : std::max(std::floor(tMin), -64.0);
        if (radial) {
            // circle at t: centre f + t (c − f), radius fr + t (r − fr)
            const float k = float(t1);
            auto& cc = shading.coords;
            cc = {cc[0],
                  cc[1],
                  cc[2],
                  cc[0] + (cc[3] - cc[0]) * k,
                  cc[1] + (cc[4] - cc[1]) * k,
                  cc[2] + (cc[5] - cc[2]) * k};
        } else {
            auto& cc = shading.coords;
            const float dx = cc[2] - cc[0], dy = cc[3] - cc[1];
            cc = {cc[0] + dx * float(t0),
                  cc[1] + dy * float(t0),
                  cc[0] + dx * float(t1),
                  cc[1] + dy * float(t1),
                  0,
                  0};
        }
    }
    shading.domain = {float(t0), float(t1), 0, 1};
    // The stops as a sampled function of t: 1024 samples per period keep a hard stop (and a
    // repeat's wrap) within 1/1024 of the gradient's length, under a pixel for gradients up to
    // a thousand pixels long.
    const uint32_t periods = uint32_t(std::max(1.0, t1 - t0));
    const uint32_t n = std::min<uint32_t>(1024 * periods + 1, 1u << 16);
    dl::SampledFunction color{1, 3, {float(t0), float(t1)}, {n}, {}};
    dl::SampledFunction opacity{1, 1, {float(t0), float(t1)}, {n}, {}};
    bool translucent = false;
    for (uint32_t i = 0; i < n; ++i) {
        const double t = t0 + (t1 - t0) * double(i) / double(n - 1);
        const Color c = colorAt(stops, spreadT(t, spread));
        color.samples.insert(color.samples.end(), {c.r, c.g, c.b});
        opacity.samples.push_back(c.a);
        translucent = translucent || c.a < 1;
    }
    shading.function = mBuilder.addFunction(std::move(color));
    dl::Paint paint;
    paint.kind = dl::PaintKind::kShading;
    paint.alpha = std::clamp(alpha, 0.0f, 1.0f);
    paint.antialias = frame.style.antialias;
    paint.transform = transformId(toUser.then(frame.ctm));
    dl::Shading gray = shading;
    paint.shading = mBuilder.addShading(std::move(shading));
    ServerPaint out{mBuilder.addPaint(paint), dl::kNone};
    if (translucent) {
        gray.space = dl::kDeviceGray;
        gray.function = mBuilder.addFunction(std::move(opacity));
        dl::Paint grayPaint = paint;
        grayPaint.alpha = 1;
        grayPaint.space = dl::kDeviceGray;
        grayPaint.shading = mBuilder.addShading(std::move(gray));
        out.opacityPaint = mBuilder.addPaint(grayPaint);
    }
    return out;
}

std::optional<SvgConverter::ServerPaint>
SvgConverter::patternPaint(uint32_t pattern, const Frame& frame, const dl::Rect& box, float alpha) {
    const auto attribute = [&](std::string_view name) { return serverAttribute(pattern, name); };
    const std::string* unitsText = attribute("patternUnits");
    const bool userSpace = unitsText && trim(*unitsText) == "userSpaceOnUse";
    const std::string* contentText = attribute("patternContentUnits");
    const bool contentBox = contentText && trim(*contentText) == "objectBoundingBox";
    if ((!userSpace || contentBox) && !(box.width() > 0 && box.height() > 0)) return std::nullopt;
    const Viewport unitViewport = userSpace ? frame.viewport : Viewport{1, 1};
    const auto coordinate = [&](std::string_view name, Axis axis) {
        const std::string* t = attribute(name);
        const auto l = t ? parseLength(*t) : std::nullopt;
        return l ? resolveLength(*l, axis, unitViewport, frame.style.fontSize) : 0.0;
    };
    double x = coordinate("x", Axis::kX), y = coordinate("y", Axis::kY);
    double w = coordinate("width", Axis::kX), h = coordinate("height", Axis::kY);
    if (!userSpace) {
        x = box.x0 + x * box.width();
        y = box.y0 + y * box.height();
        w *= box.width();
        h *= box.height();
    }
    if (!(w > 0 && h > 0) || !inFloatRange({x, y, w, h})) return std::nullopt;
    dl::Affine patternTransform;
    if (const std::string* t = attribute("patternTransform"))
        patternTransform =
            aboutOrigin(parseTransform(*t).value_or(dl::Affine{}), mDoc.at(pattern), frame);
    if (!patternTransform.isFinite() || patternTransform.determinant() == 0)
        patternTransform = dl::Affine::identity();

    // Cell space: the tile's top-left at the origin. Its content: a viewBox mapped onto the
    // tile, else user units or bounding-box units (patternContentUnits) from that origin.
    dl::Affine content;
    const uint32_t owner = serverWithChildren(pattern);
    const std::string* viewBoxText = attribute("viewBox");
    const auto vb = viewBoxText ? parseNumberList(*viewBoxText) : std::nullopt;
    if (vb && vb->size() == 4 && (*vb)[2] > 0 && (*vb)[3] > 0) {
        const std::string* par = attribute("preserveAspectRatio");
        content = fitViewBox({float((*vb)[0]), float((*vb)[1]), float((*vb)[0] + (*vb)[2]),
                              float((*vb)[1] + (*vb)[3])},
                             {0, 0, float(w), float(h)}, par ? *par : "");
    } else if (contentBox) {
        // SVG 1.1 §13.3: content coordinates start at the tile's origin in both unit systems.
        content = dl::Affine::scale(box.width(), box.height());
    }
    if (owner == kNoElement) return std::nullopt; // no content: a transparent tile
    if (!enterReference(pattern)) return std::nullopt;
    Frame cell;
    cell.ctm = content;
    cell.style = styleOf(pattern);
    cell.viewport = frame.viewport;
    dl::TilingPattern tiling;
    tiling.cell = mBuilder.beginSubList();
    renderChildren(owner, cell);
    mBuilder.endSubList();
    leaveReference(pattern);
    tiling.bbox = {0, 0, float(w), float(h)};
    tiling.xStep = float(w);
    tiling.yStep = float(h);
    tiling.matrix =
        dl::Affine::translate(float(x), float(y)).then(patternTransform).then(frame.ctm);
    dl::Paint paint;
    paint.kind = dl::PaintKind::kPattern;
    paint.alpha = std::clamp(alpha, 0.0f, 1.0f);
    paint.antialias = frame.style.antialias;
    paint.pattern = mBuilder.addPattern(std::move(tiling));
    return ServerPaint{mBuilder.addPaint(paint), dl::kNone};
}

} // namespace tessera::import::svg
