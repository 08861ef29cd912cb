// Structure and shapes: the walk over the tree, group effects (opacity, mix-blend-mode,
// isolation, clip-path, mask), viewports (svg, symbol), use, switch, basic shapes and images.
#include "svg_converter.h"

#include "svg_geometry.h"
#include "svg_image.h"
#include "tessera/dl/assert.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace tessera::import::svg {
namespace {

bool isNonRendering(std::string_view name) {
    static constexpr std::string_view kNames[] = {"defs",
                                                  "clipPath",
                                                  "mask",
                                                  "marker",
                                                  "pattern",
                                                  "linearGradient",
                                                  "radialGradient",
                                                  "symbol",
                                                  "style",
                                                  "title",
                                                  "desc",
                                                  "metadata",
                                                  "filter",
                                                  "script",
                                                  "stop",
                                                  "font",
                                                  "font-face",
                                                  "cursor",
                                                  "view",
                                                  "animate",
                                                  "set",
                                                  "animateTransform",
                                                  "animateMotion",
                                                  "animateColor",
                                                  "mpath",
                                                  "foreignObject"};
    return std::find(std::begin(kNames), std::end(kNames), name) != std::end(kNames);
}

/// A CSS <blend-mode> ("color-dodge") as the display list's mode, whose names are the same
/// words in camel case ("colorDodge").
std::optional<dl::BlendMode> blendModeNamed(std::string_view css) {
    std::string camel;
    for (size_t i = 0; i < css.size(); ++i)
        camel += css[i] == '-' && i + 1 < css.size() ? char(std::toupper(css[++i])) : css[i];
    for (int m = 0; m < dl::kBlendModeCount; ++m)
        if (camel == dl::blendModeName(dl::BlendMode(m))) return dl::BlendMode(m);
    return std::nullopt;
}

} // namespace

SvgConverter::SvgConverter(const Document& document, const SvgLimits& svgLimits,
                           const dl::Limits& limits)
    : mDoc(document), mSvgLimits(svgLimits), mLimits(limits),
      mOwnBuilder(dl::Rect{0, 0, float(pageSize(document).value_or(Viewport{}).width),
                           float(pageSize(document).value_or(Viewport{}).height)}),
      mBuilder(mOwnBuilder) {}

SvgConverter::SvgConverter(const Document& document, const SvgLimits& svgLimits,
                           const dl::Limits& limits, dl::DisplayListBuilder& builder,
                           uint32_t nestingLevel)
    : mDoc(document), mSvgLimits(svgLimits), mLimits(limits), mBuilder(builder),
      mNestingLevel(nestingLevel) {}

double SvgConverter::length(const Element& e, std::string_view name, Axis axis, const Frame& frame,
                            double fallback) const {
    // Geometry comes from attributes only: SVG 1.1 has no geometry properties (resvg's
    // structure/style/non-presentational-attribute).
    const std::string* text = e.attribute(name);
    if (!text) return fallback;
    const auto l = parseLength(*text);
    if (!l) return fallback;
    return resolveLength(*l, axis, frame.viewport, frame.style.fontSize);
}

std::optional<Viewport> SvgConverter::pageSize(const Document& document) {
    const Element& root = document.at(document.root);
    const std::string* viewBoxText = root.attribute("viewBox");
    const auto viewBox = viewBoxText ? parseNumberList(*viewBoxText) : std::nullopt;
    const bool hasViewBox =
        viewBox && viewBox->size() == 4 && (*viewBox)[2] > 0 && (*viewBox)[3] > 0;
    const auto side = [&](std::string_view name, double fromViewBox) {
        const double fallback = hasViewBox ? fromViewBox : 100.0;
        const std::string* text = root.attribute(name);
        const auto l = text ? parseLength(*text) : std::nullopt;
        if (!l || l->value <= 0) return fallback;
        if (l->unit == LengthUnit::kPercent) return fallback * l->value / 100;
        return resolveLength(*l, Axis::kOther, Viewport{}, 12);
    };
    const auto given = [&](std::string_view name) {
        const std::string* text = root.attribute(name);
        const auto l = text ? parseLength(*text) : std::nullopt;
        return l && l->value > 0;
    };
    if (!hasViewBox && !given("width") && !given("height")) return std::nullopt;
    Viewport size{side("width", hasViewBox ? (*viewBox)[2] : 0),
                  side("height", hasViewBox ? (*viewBox)[3] : 0)};
    // Only one side given: the other follows the viewBox's aspect ratio.
    if (hasViewBox && root.attribute("width") && !root.attribute("height"))
        size.height = size.width * (*viewBox)[3] / (*viewBox)[2];
    if (hasViewBox && root.attribute("height") && !root.attribute("width"))
        size.width = size.height * (*viewBox)[2] / (*viewBox)[3];
    return size;
}

void SvgConverter::renderDocument(const dl::Affine& ctm) {
    // A zero or negative width or height on the outermost svg is an error: nothing is drawn
    // (SVG 1.1 §5.1.2; resvg's structure/svg/negative-size, zero-size).
    const Element& root = mDoc.at(mDoc.root);
    for (const char* side : {"width", "height"}) {
        const std::string* text = root.attribute(side);
        const auto l = text ? parseLength(*text) : std::nullopt;
        if (l && l->value <= 0) {
            mRootSize = pageSize(mDoc).value_or(Viewport{100, 100});
            mWarnings.add("svg: zero or negative size on the outermost svg");
            return;
        }
    }
    if (const auto size = pageSize(mDoc)) {
        mRootSize = *size;
    } else {
        // No size and no viewBox: the page reaches the drawing's far edges, strokes included
        // (resvg's structure/svg/no-size). Without a viewBox the user space is the viewport's
        // (SVG 1.1 §7.2), so its origin stays the page's top-left, as in a browser's viewport.
        Frame probe;
        probe.viewport = {100, 100};
        dl::Rect box = dl::Rect::empty();
        for (const uint32_t child : mDoc.at(mDoc.root).children)
            unionBoundingBox(child, probe, dl::Affine::identity(), box, 0, true);
        if (!checkBoxBudget()) return;
        if (box.width() > 0 && box.height() > 0 && box.x1 > 0 && box.y1 > 0) {
            mRootSize = {box.x1, box.y1};
        } else {
            mRootSize = {100, 100};
        }
        if (&mBuilder == &mOwnBuilder)
            mBuilder.data().page = {0, 0, float(mRootSize.width), float(mRootSize.height)};
    }
    Frame frame;
    frame.ctm = ctm;
    frame.viewport = mRootSize;
    renderElement(mDoc.root, frame);
}

Result<ImportResult> SvgConverter::convert() {
    renderDocument(dl::Affine::identity());
    if (!mFailure.isOk()) return mFailure;
    auto list = mBuilder.build(mLimits);
    if (!list) return list.status();
    return ImportResult{std::move(list.value()), mWarnings.sorted(), 1};
}

void SvgConverter::renderChildren(uint32_t element, const Frame& frame) {
    for (const uint32_t child : mDoc.at(element).children) {
        if (!mFailure.isOk()) return;
        renderElement(child, frame);
    }
}

bool SvgConverter::passesConditions(const Element& e) const {
    // SVG 1.1 §5.8.5: every test attribute present must pass. We render English and support
    // no extensions; requiredFeatures is gone in SVG 2 and passes, as in browsers.
    if (const std::string* langs = e.attribute("systemLanguage")) {
        bool match = false;
        std::string_view rest = *langs;
        while (!rest.empty()) {
            const size_t comma = std::min(rest.find(','), rest.size());
            const std::string_view lang = trim(rest.substr(0, comma));
            if (lang == "en" || lang.starts_with("en-")) match = true;
            rest.remove_prefix(std::min(comma + 1, rest.size()));
        }
        if (!match) return false;
    }
    if (const std::string* ext = e.attribute("requiredExtensions"); ext) return false;
    return true;
}

dl::Affine SvgConverter::localTransform(const Element& e, const Frame& frame) const {
    // SVG 1.1 has no transform on symbol (resvg's structure/symbol/with-transform).
    if (e.name == "symbol") return dl::Affine::identity();
    const std::string* text = e.property("transform");
    if (!text) text = e.attribute("transform");
    if (!text) return dl::Affine::identity();
    return aboutOrigin(parseTransform(*text).value_or(dl::Affine{}), e, frame);
}

dl::Affine SvgConverter::aboutOrigin(const dl::Affine& m, const Element& e,
                                     const Frame& frame) const {
    // CSS Transforms §6: the transform applies about transform-origin.
    const std::string* origin = e.property("transform-origin");
    if (!origin) origin = e.attribute("transform-origin");
    if (!origin) return m;
    const dl::Point o = transformOrigin(*origin, frame);
    return dl::Affine::translate(-o.x, -o.y).then(m).then(dl::Affine::translate(o.x, o.y));
}

dl::Point SvgConverter::transformOrigin(std::string_view text, const Frame& frame) const {
    // CSS Transforms §6.1: one or two of a length, a percentage or a keyword; a missing second
    // value is `center`; `top` / `bottom` first name the vertical one.
    std::vector<std::string_view> words;
    std::string_view rest = trim(text);
    while (!rest.empty() && words.size() < 2) {
        const size_t end = std::min(rest.find_first_of(" \t\n,"), rest.size());
        words.push_back(rest.substr(0, end));
        rest = trim(rest.substr(end));
        if (!rest.empty() && rest.front() == ',') rest = trim(rest.substr(1));
    }
    if (words.empty()) return {0, 0};
    if (words.size() == 1) words.push_back("center");
    if (words[0] == "top" || words[0] == "bottom" || words[1] == "left" || words[1] == "right")
        std::swap(words[0], words[1]);
    const auto value = [&](std::string_view word, Axis axis) {
        double percent = -1;
        if (word == "left" || word == "top") percent = 0;
        if (word == "center") percent = 50;
        if (word == "right" || word == "bottom") percent = 100;
        if (percent >= 0)
            return resolveLength({percent, LengthUnit::kPercent}, axis, frame.viewport, 0);
        const auto l = parseLength(word);
        return l ? resolveLength(*l, axis, frame.viewport, frame.style.fontSize) : 0.0;
    };
    return {float(value(words[0], Axis::kX)), float(value(words[1], Axis::kY))};
}

void SvgConverter::renderElement(uint32_t index, const Frame& parent) {
    const Element& e = mDoc.at(index);
    if (e.foreign || isNonRendering(e.name)) return;
    if (e.propertyOr("display", "inline") == "none") return;
    if (!passesConditions(e)) return;
    renderWithEffects(index, parent);
}

void SvgConverter::renderWithEffects(uint32_t index, const Frame& parent) {
    if (mDrawDepth >= mSvgLimits.maxDrawDepth) {
        fail(Status(ErrorCode::kLimitExceeded,
                    "SVG elements nested while drawing (references included) over the limit "
                    "maxDrawDepth = " +
                        std::to_string(mSvgLimits.maxDrawDepth)));
        return;
    }
    ++mDrawDepth;
    renderWithEffectsAt(index, parent);
    --mDrawDepth;
}

void SvgConverter::renderWithEffectsAt(uint32_t index, const Frame& parent) {
    const Element& e = mDoc.at(index);
    Frame frame = parent;
    frame.style = computeStyle(parent.style, e, parent.viewport);
    const dl::Affine local = localTransform(e, parent);
    if (local.determinant() == 0 || !local.isFinite()) return;
    frame.ctm = local.then(parent.ctm);
    if (!frame.ctm.isFinite() || frame.ctm.determinant() == 0) {
        mWarnings.add("svg: transform out of range (element not drawn)");
        return;
    }

    const float opacity = parseOpacity(e.propertyOr("opacity", "1")).value_or(1);
    const dl::BlendMode blend =
        blendModeNamed(e.propertyOr("mix-blend-mode", "normal")).value_or(dl::BlendMode::kNormal);
    const bool isolate = e.propertyOr("isolation", "auto") == "isolate";
    if (const std::string* filter = e.property("filter"); filter && trim(*filter) != "none")
        mWarnings.add("svg filter (drawn unfiltered)");
    const std::optional<std::string_view> clipId = parseFuncIri(e.propertyOr("clip-path", "none"));
    const std::optional<std::string_view> maskId = parseFuncIri(e.propertyOr("mask", "none"));
    const uint32_t clip = clipId ? referenced(*clipId, {"clipPath"}) : kNoElement;
    const uint32_t mask = maskId ? referenced(*maskId, {"mask"}) : kNoElement;
    // A clip-path or mask naming nothing usable is ignored (resvg); one naming an element that
    // is not a clipPath/mask disables the element (SVG 1.1 §14.3.5 calls it an error).
    if ((clipId && clip == kNoElement && mDoc.find(*clipId) != kNoElement) ||
        (maskId && mask == kNoElement && mDoc.find(*maskId) != kNoElement))
        return;
    dl::Rect box;
    if (clip != kNoElement || mask != kNoElement) {
        box = objectBoundingBox(index, frame);
        if (!checkBoxBudget()) return;
    }

    Opened opened;
    if (clip != kNoElement && !openClipPath(clip, frame, box, opened)) {
        close(opened);
        return;
    }
    uint32_t softMask = dl::kNone;
    if (mask != kNoElement) {
        const auto sm = maskSoftMask(mask, frame, box);
        if (!sm) {
            close(opened);
            return;
        }
        softMask = *sm;
    }
    if (opacity < 1 || softMask != dl::kNone || blend != dl::BlendMode::kNormal || isolate) {
        dl::Group group;
        group.isolated = true; // CSS Compositing §3.3: a stacking context is an isolated group
        group.blend = blend;
        group.opacity = opacity;
        group.softMask = softMask;
        mBuilder.beginGroup(mBuilder.addGroup(group));
        opened.items.push_back(Opened::kGroup);
    }
    renderContent(index, frame);
    close(opened);
}

void SvgConverter::renderContent(uint32_t index, const Frame& frame) {
    const Element& e = mDoc.at(index);
    if (e.name == "g" || e.name == "a") {
        renderChildren(index, frame);
    } else if (e.name == "svg" || e.name == "symbol") {
        renderViewport(index, frame);
    } else if (e.name == "use") {
        renderUse(index, frame);
    } else if (e.name == "switch") {
        renderSwitch(index, frame);
    } else if (isShapeElement(e.name)) {
        renderShape(index, frame);
    } else if (e.name == "image") {
        renderImage(index, frame);
    } else if (e.name == "text") {
        renderText(index, frame);
    } else {
        mWarnings.add("svg element <" + e.name + ">");
    }
}

dl::Affine SvgConverter::viewBoxTransform(const Element& e, double x, double y, double w,
                                          double h) const {
    const std::string* text = e.attribute("viewBox");
    if (!text) return dl::Affine::translate(float(x), float(y));
    const auto vb = parseNumberList(*text);
    if (!vb || vb->size() != 4 || (*vb)[2] <= 0 || (*vb)[3] <= 0)
        return dl::Affine::translate(float(x), float(y));
    return fitViewBox(
        {float((*vb)[0]), float((*vb)[1]), float((*vb)[0] + (*vb)[2]), float((*vb)[1] + (*vb)[3])},
        {float(x), float(y), float(x + w), float(y + h)},
        e.attribute("preserveAspectRatio") ? *e.attribute("preserveAspectRatio") : "");
}

void SvgConverter::renderViewport(uint32_t index, const Frame& frame) {
    const Element& e = mDoc.at(index);
    const bool root = index == mDoc.root;
    double x = 0, y = 0, w = 0, h = 0;
    // A <use> of this svg sets its width and height (SVG 1.1 §5.6); only for this one.
    const std::optional<Length> useWidth = std::exchange(mUseWidth, std::nullopt);
    const std::optional<Length> useHeight = std::exchange(mUseHeight, std::nullopt);
    if (root) {
        w = mRootSize.width;
        h = mRootSize.height;
    } else {
        x = length(e, "x", Axis::kX, frame, 0);
        y = length(e, "y", Axis::kY, frame, 0);
        w = length(e, "width", Axis::kX, frame, frame.viewport.width);
        h = length(e, "height", Axis::kY, frame, frame.viewport.height);
        if (e.name == "symbol" && !e.attribute("width")) w = frame.viewport.width;
        if (e.name == "symbol" && !e.attribute("height")) h = frame.viewport.height;
        if (useWidth) w = resolveLength(*useWidth, Axis::kX, frame.viewport, frame.style.fontSize);
        if (useHeight)
            h = resolveLength(*useHeight, Axis::kY, frame.viewport, frame.style.fontSize);
        if (w <= 0 || h <= 0 || !inFloatRange({x, y, w, h})) return;
    }
    dl::Affine m = viewBoxTransform(e, x, y, w, h);
    Frame inner = frame;
    inner.ctm = m.then(frame.ctm);
    inner.viewport = {w, h};
    if (const std::string* text = e.attribute("viewBox")) {
        if (const auto vb = parseNumberList(*text);
            vb && vb->size() == 4 && (*vb)[2] > 0 && (*vb)[3] > 0)
            inner.viewport = {(*vb)[2], (*vb)[3]};
    }
    // SVG 1.1 §14.3.3: a nested viewport clips unless overflow is visible or auto.
    const std::string_view overflow = e.propertyOr("overflow", "hidden");
    const bool clip = !root && overflow != "visible" && overflow != "auto";
    if (clip) {
        dl::PathBuilder rect;
        rect.rect(float(x), float(y), float(w), float(h));
        mBuilder.pushClipPath(mBuilder.addPath(rect), transformId(frame.ctm),
                              dl::FillRule::kNonZero);
    }
    if (root && &mBuilder == &mOwnBuilder) {
        // resvg paints the root's CSS background-color under the drawing (structure/svg).
        if (const std::string* bg = e.property("background-color")) {
            if (const auto color = parseColor(*bg); color && color->a > 0) {
                dl::PathBuilder page;
                page.rect(0, 0, float(w), float(h));
                mBuilder.fillPath(mBuilder.addPath(page), transformId(frame.ctm),
                                  dl::FillRule::kNonZero, solidPaint(*color, 1));
            }
        }
    }
    renderChildren(index, inner);
    if (clip) mBuilder.popClip();
}

void SvgConverter::renderUse(uint32_t index, const Frame& frame) {
    const Element& e = mDoc.at(index);
    const uint32_t target = hrefTarget(e);
    if (target == kNoElement || mDoc.at(target).foreign || isRecursiveUse(index, target)) return;
    if (!countExpansion() || !enterReference(target, true)) return;
    Frame inner = frame;
    // SVG 2 §13.3: inside a use, context-fill and context-stroke are the use's paints.
    inner.contextFill = resolvePaint(frame.style.fill, frame);
    inner.contextStroke = resolvePaint(frame.style.stroke, frame);
    inner.contextBox = dl::Rect::empty();
    inner.contextUse = index;
    inner.contextViewport = frame.viewport;
    inner.contextCtm = frame.ctm;
    inner.ctm = dl::Affine::translate(float(length(e, "x", Axis::kX, frame, 0)),
                                      float(length(e, "y", Axis::kY, frame, 0)))
                    .then(frame.ctm);
    const Element& t = mDoc.at(target);
    if (t.name == "symbol" || t.name == "svg") {
        // The use's width and height size the viewport (SVG 1.1 §5.6), for this one only.
        mUseWidth = e.attribute("width") ? parseLength(*e.attribute("width")) : std::nullopt;
        mUseHeight = e.attribute("height") ? parseLength(*e.attribute("height")) : std::nullopt;
        if (t.propertyOr("display", "inline") != "none") renderWithEffects(target, inner);
        mUseWidth.reset();
        mUseHeight.reset();
    } else {
        renderElement(target, inner);
    }
    leaveReference(target);
}

void SvgConverter::renderSwitch(uint32_t index, const Frame& frame) {
    // SVG 1.1 §5.8.2: the first direct child that is a graphics element and passes its tests.
    static constexpr std::string_view kCandidates[] = {
        "g",    "svg",    "use",     "switch", "a",        "image",   "text", "foreignObject",
        "rect", "circle", "ellipse", "line",   "polyline", "polygon", "path"};
    for (const uint32_t child : mDoc.at(index).children) {
        const Element& c = mDoc.at(child);
        if (c.foreign || std::find(std::begin(kCandidates), std::end(kCandidates), c.name) ==
                             std::end(kCandidates))
            continue;
        if (!passesConditions(c)) continue;
        renderElement(child, frame);
        return;
    }
}

bool SvgConverter::isRecursiveUse(uint32_t use, uint32_t target) const {
    // A use whose target contains it, or reaches it again through other uses, is an error and
    // draws nothing (SVG 1.1 §5.6; resvg's structure/use/*recursive*). What a target's
    // expansion reaches is found once per target.
    auto [it, inserted] = mReach.try_emplace(target);
    std::vector<uint32_t>& reach = it->second;
    if (inserted) {
        // At most kMaxReach elements: past that the check gives up and the use is drawn
        // (enterReference and maxUseExpansions still stop any recursion).
        constexpr size_t kMaxReach = 1u << 16;
        std::vector<uint32_t> pending{target};
        mReachSeen.resize(mDoc.elements.size(), 0);
        while (!pending.empty() && reach.size() < kMaxReach) {
            const uint32_t i = pending.back();
            pending.pop_back();
            if (mReachSeen[i]) continue;
            mReachSeen[i] = 1;
            reach.push_back(i);
            const Element& e = mDoc.at(i);
            for (const uint32_t c : e.children)
                pending.push_back(c);
            if (e.name == "use")
                if (const uint32_t next = hrefTarget(e); next != kNoElement)
                    pending.push_back(next);
        }
        for (const uint32_t i : reach)
            mReachSeen[i] = 0; // clean for the next target
        std::sort(reach.begin(), reach.end());
    }
    for (uint32_t a = use; a != kNoElement; a = mDoc.at(a).parent)
        if (std::binary_search(reach.begin(), reach.end(), a)) return true;
    return false;
}

void SvgConverter::renderShape(uint32_t index, const Frame& frame) {
    const Element& e = mDoc.at(index);
    dl::PathBuilder path;
    if (!shapePath(e, frame, path) || path.isEmpty()) return;
    if (!frame.style.visible || !countDrawn()) return;
    const dl::Rect box = pathBounds(path);
    const uint32_t pathId = addDrawnPath(path, box);
    if (pathId == dl::kNone) return;
    for (const uint8_t step : frame.style.paintOrder) {
        if (step == 0) {
            if (e.name == "line") continue; // a line encloses no area (SVG 2 §10.5)
            paintPath(pathId, frame, frame.style.fill, frame.style.fillOpacity, box, nullptr,
                      frame.style.fillRule);
        } else if (step == 1) {
            const auto stroke = strokeStyle(frame);
            if (!stroke) continue;
            if (e.propertyOr("vector-effect", "none") == "non-scaling-stroke") {
                // SVG 2 §13.8: the stroke is drawn in the host (page) coordinate system.
                dl::PathBuilder mapped = transformPath(path, frame.ctm);
                Frame page = frame;
                page.ctm = dl::Affine::identity();
                paintPath(mBuilder.addPath(mapped), page, frame.style.stroke,
                          frame.style.strokeOpacity, pathBounds(mapped), &*stroke,
                          dl::FillRule::kNonZero);
            } else {
                paintPath(pathId, frame, frame.style.stroke, frame.style.strokeOpacity, box,
                          &*stroke, dl::FillRule::kNonZero);
            }
        } else { // SVG 2 §13.7: markers apply to every shape
            renderMarkers(path, frame);
        }
    }
}

uint32_t SvgConverter::addDrawnPath(const dl::PathBuilder& path, const dl::Rect& box) {
    // Coordinates past float range (1e39 in the file) leave the shape out rather than the
    // display list invalid.
    if (!inFloatRange({box.x0, box.y0, box.x1, box.y1})) {
        mWarnings.add("svg: coordinates out of range (shape not drawn)");
        return dl::kNone;
    }
    return mBuilder.addPath(path);
}

bool SvgConverter::shapePath(const Element& e, const Frame& frame, dl::PathBuilder& path) const {
    const auto len = [&](std::string_view name, Axis axis, double fallback = 0) {
        return length(e, name, axis, frame, fallback);
    };
    if (e.name == "rect") {
        const double x = len("x", Axis::kX), y = len("y", Axis::kY);
        const double w = len("width", Axis::kX), h = len("height", Axis::kY);
        if (!(w > 0 && h > 0) || !inFloatRange({x, y, x + w, y + h})) return false;
        // SVG 2 §10.2: auto rx/ry take each other's value; both clamp to half the side.
        const auto radius = [&](std::string_view name, Axis axis) -> std::optional<double> {
            const std::string* t = e.attribute(name);
            const auto l = t ? parseLength(*t) : std::nullopt;
            if (!l || l->value < 0) return std::nullopt;
            return resolveLength(*l, axis, frame.viewport, frame.style.fontSize);
        };
        std::optional<double> rx = radius("rx", Axis::kX), ry = radius("ry", Axis::kY);
        if (!rx) rx = ry;
        if (!ry) ry = rx;
        const double cx = std::min(rx.value_or(0), w / 2), cy = std::min(ry.value_or(0), h / 2);
        appendRoundedRect(path, x, y, w, h, cx, cy);
        return true;
    }
    if (e.name == "circle" || e.name == "ellipse") {
        const double cx = len("cx", Axis::kX), cy = len("cy", Axis::kY);
        double rx, ry;
        if (e.name == "circle") {
            rx = ry = len("r", Axis::kOther);
        } else {
            // SVG 2 §10.4: auto (or an invalid, e.g. negative, value) takes the other radius.
            rx = len("rx", Axis::kX, -1);
            ry = len("ry", Axis::kY, -1);
            if (rx < 0 && ry >= 0) rx = ry;
            if (ry < 0 && rx >= 0) ry = rx;
        }
        if (!(rx > 0 && ry > 0)) return false;
        path.ellipse(float(cx), float(cy), float(rx), float(ry));
        return true;
    }
    if (e.name == "line") {
        path.moveTo(float(len("x1", Axis::kX)), float(len("y1", Axis::kY)));
        path.lineTo(float(len("x2", Axis::kX)), float(len("y2", Axis::kY)));
        return true;
    }
    if (e.name == "polyline" || e.name == "polygon") {
        const std::string* pts = e.attribute("points");
        if (!pts) return false;
        std::vector<double> numbers = parseLeadingNumbers(*pts);
        if (numbers.size() % 2) numbers.pop_back(); // an odd coordinate is an error: drop it
        if (numbers.size() < 4) return false;
        path.moveTo(float(numbers[0]), float(numbers[1]));
        for (size_t i = 2; i + 1 < numbers.size(); i += 2)
            path.lineTo(float(numbers[i]), float(numbers[i + 1]));
        if (e.name == "polygon") path.close();
        return true;
    }
    if (e.name == "path") {
        const std::string* d = e.attribute("d");
        if (!d) return false;
        parsePathData(*d, path);
        return !path.isEmpty();
    }
    return false;
}

dl::Rect SvgConverter::objectBoundingBox(uint32_t element, const Frame& frame) const {
    dl::Rect box = dl::Rect::empty();
    const Element& e = mDoc.at(element);
    if (isShapeElement(e.name)) {
        dl::PathBuilder path;
        if (shapePath(e, frame, path)) box = pathBounds(path);
    } else if (e.name == "image") {
        box = imageViewportRect(e, frame);
    } else if (e.name == "text") {
        Frame own = frame;
        own.style = styleOf(element);
        box = layoutText(element, own).box;
    } else if (e.name == "use") {
        // What it draws: its target, moved by x and y (a context paint's box, SVG 2 §13.3).
        unionUseBoundingBox(element, frame, dl::Affine::identity(), box, 0, false);
    } else {
        for (const uint32_t child : e.children)
            unionBoundingBox(child, frame, dl::Affine::identity(), box, 0);
    }
    return box;
}

bool SvgConverter::countBoxStep() const { return ++mBoxSteps <= mSvgLimits.maxUseExpansions; }

bool SvgConverter::checkBoxBudget() {
    if (mBoxSteps <= mSvgLimits.maxUseExpansions) return true;
    fail(Status(ErrorCode::kLimitExceeded,
                "SVG bounding boxes walk elements through references over the limit "
                "maxUseExpansions = " +
                    std::to_string(mSvgLimits.maxUseExpansions)));
    return false;
}

dl::Rect SvgConverter::contextBoundingBox(const Frame& frame) const {
    if (frame.contextUse == kNoElement) return frame.contextBox;
    Frame use;
    use.viewport = frame.contextViewport;
    use.style = styleOf(frame.contextUse);
    return objectBoundingBox(frame.contextUse, use);
}

void SvgConverter::unionBoundingBox(uint32_t element, const Frame& frame, const dl::Affine& m,
                                    dl::Rect& box, uint32_t depth, bool withStroke) const {
    const Element& e = mDoc.at(element);
    if (e.foreign || isNonRendering(e.name) || depth > mSvgLimits.maxReferenceDepth) return;
    // A walk through a billion-laughs use tree stops at the budget (the caller fails).
    if (!countBoxStep()) return;
    if (e.propertyOr("display", "inline") == "none") return;
    const dl::Affine local = localTransform(e, frame).then(m);
    if (isShapeElement(e.name) || e.name == "image" || e.name == "text") {
        dl::Rect own = objectBoundingBox(element, frame);
        if (withStroke && own.x1 >= own.x0 && own.y1 >= own.y0) {
            const Style style = styleOf(element);
            if (style.stroke.kind != PaintSpec::Kind::kNone) {
                const float half = float(
                    resolveLength(style.strokeWidth, Axis::kOther, frame.viewport, style.fontSize) /
                    2);
                own = {own.x0 - half, own.y0 - half, own.x1 + half, own.y1 + half};
            }
        }
        if (own.x1 >= own.x0 && own.y1 >= own.y0) {
            // mapRect of a zero-width box still bounds it
            const dl::Rect mapped = local.mapRect(own);
            box.include({mapped.x0, mapped.y0});
            box.include({mapped.x1, mapped.y1});
        }
    } else if (e.name == "use") {
        unionUseBoundingBox(element, frame, local, box, depth, withStroke);
    } else {
        for (const uint32_t child : e.children)
            unionBoundingBox(child, frame, local, box, depth + 1, withStroke);
    }
}

void SvgConverter::unionUseBoundingBox(uint32_t use, const Frame& frame, const dl::Affine& m,
                                       dl::Rect& box, uint32_t depth, bool withStroke) const {
    const Element& e = mDoc.at(use);
    const uint32_t target = hrefTarget(e);
    if (target == kNoElement) return;
    const dl::Affine shifted = dl::Affine::translate(float(length(e, "x", Axis::kX, frame, 0)),
                                                     float(length(e, "y", Axis::kY, frame, 0)))
                                   .then(m);
    if (mDoc.at(target).name == "symbol") {
        for (const uint32_t child : mDoc.at(target).children)
            unionBoundingBox(child, frame, shifted, box, depth + 1, withStroke);
    } else {
        unionBoundingBox(target, frame, shifted, box, depth + 1, withStroke);
    }
}

uint32_t SvgConverter::hrefTarget(const Element& e) const {
    const std::string* href = e.attribute("href");
    const auto id = href ? parseLocalIri(*href) : std::nullopt;
    return id ? mDoc.find(*id) : kNoElement;
}

uint32_t SvgConverter::referenced(std::string_view id,
                                  std::initializer_list<std::string_view> names) const {
    const uint32_t index = mDoc.find(id);
    if (index == kNoElement || mDoc.at(index).foreign) return kNoElement;
    for (const std::string_view name : names)
        if (mDoc.at(index).name == name) return index;
    return kNoElement;
}

bool SvgConverter::enterReference(uint32_t element, bool useTarget) {
    for (auto r = mReferenceStack.rbegin(); r != mReferenceStack.rend(); ++r) {
        if (r->element == element) return false; // a reference cycle: the link is ignored
        if (useTarget && !r->useTarget) break;   // past the uses that lead here
    }
    if (mReferenceStack.size() >= mSvgLimits.maxReferenceDepth) {
        fail(Status(ErrorCode::kLimitExceeded, "SVG references nested over the limit "
                                               "maxReferenceDepth = " +
                                                   std::to_string(mSvgLimits.maxReferenceDepth)));
        return false;
    }
    mReferenceStack.push_back({element, useTarget});
    return true;
}

void SvgConverter::leaveReference([[maybe_unused]] uint32_t element) {
    TESSERA_ASSERT(!mReferenceStack.empty() && mReferenceStack.back().element == element);
    mReferenceStack.pop_back();
}

bool SvgConverter::onReferenceStack(uint32_t element) const {
    return std::any_of(mReferenceStack.begin(), mReferenceStack.end(),
                       [element](const Reference& r) { return r.element == element; });
}

bool SvgConverter::countDrawn() {
    // Every shape or image becomes at least one command: stop before building more than the
    // display list may hold, instead of at the final validation.
    if (++mDrawn <= mLimits.maxCommands) return true;
    fail(Status(ErrorCode::kLimitExceeded,
                "SVG draws more objects than the display list's limit maxCommands = " +
                    std::to_string(mLimits.maxCommands)));
    return false;
}

bool SvgConverter::countExpansion() {
    if (++mExpansions <= mSvgLimits.maxUseExpansions) return true;
    fail(Status(ErrorCode::kLimitExceeded,
                "SVG elements drawn through references over the limit maxUseExpansions = " +
                    std::to_string(mSvgLimits.maxUseExpansions)));
    return false;
}

void SvgConverter::close(Opened& opened) {
    while (!opened.items.empty()) {
        if (opened.items.back() == Opened::kGroup)
            mBuilder.endGroup();
        else
            mBuilder.popClip();
        opened.items.pop_back();
    }
}

Style SvgConverter::styleOf(uint32_t element) const {
    std::vector<uint32_t> chain;
    for (uint32_t i = element; i != kNoElement; i = mDoc.at(i).parent)
        chain.push_back(i);
    Style style;
    Viewport viewport{mRootSize.width, mRootSize.height};
    for (auto it = chain.rbegin(); it != chain.rend(); ++it)
        style = computeStyle(style, mDoc.at(*it), viewport);
    return style;
}

} // namespace tessera::import::svg
