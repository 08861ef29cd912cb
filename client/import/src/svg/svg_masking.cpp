// Clipping paths (SVG 1.1 §14.3), masks (§14.4) and markers (§11.6).
//
// A clip path with one plain child is a clip push of that child's path; any other (several
// children, a child with its own clip-path) becomes a group under an alpha soft mask whose
// content draws the children opaque, which is their union (§14.3.5). A clip path's own
// clip-path intersects, as an enclosing push or group. Masks are soft masks whose content is
// the mask's children under the mask region; mask-type alpha or luminance (SVG 2 / CSS Masking).
#include "svg_converter.h"
#include "svg_geometry.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace tessera::import::svg {
namespace {

dl::Affine rotation(double degrees) {
    const double r = degrees * std::numbers::pi / 180.0;
    const float c = float(std::cos(r)), s = float(std::sin(r));
    return {c, s, -s, c, 0, 0};
}

} // namespace

void SvgConverter::appendTextChildren(uint32_t text, const Frame& frame,
                                      std::vector<ClipChild>& out) const {
    for (dl::PathBuilder& path : textClipPaths(text, frame))
        out.push_back({text, frame, std::make_shared<const dl::PathBuilder>(std::move(path))});
}

std::vector<ClipChild> SvgConverter::clipChildren(uint32_t clip, const Frame& content) const {
    std::vector<ClipChild> out;
    const Style clipStyle = styleOf(clip);
    for (const uint32_t c : mDoc.at(clip).children) {
        const Element& e = mDoc.at(c);
        if (e.foreign || e.propertyOr("display", "inline") == "none") continue;
        Frame f = content;
        f.style = computeStyle(clipStyle, e, content.viewport);
        f.ctm = localTransform(e, content).then(content.ctm);
        if (isShapeElement(e.name)) {
            out.push_back({c, f});
        } else if (e.name == "text") {
            appendTextChildren(c, f, out);
        } else if (e.name == "use") {
            // SVG 1.1 §14.3.5: a use may only reference a shape (or text) directly.
            const uint32_t target = hrefTarget(e);
            if (target == kNoElement ||
                !(isShapeElement(mDoc.at(target).name) || mDoc.at(target).name == "text"))
                continue;
            const Element& t = mDoc.at(target);
            if (t.propertyOr("display", "inline") == "none") continue;
            Frame tf = f;
            tf.style = computeStyle(f.style, t, content.viewport);
            tf.ctm = localTransform(t, f)
                         .then(dl::Affine::translate(float(length(e, "x", Axis::kX, f, 0)),
                                                     float(length(e, "y", Axis::kY, f, 0))))
                         .then(f.ctm);
            if (t.name == "text")
                appendTextChildren(target, tf, out);
            else
                out.push_back({target, tf});
        }
    }
    return out;
}

bool SvgConverter::openClipPath(uint32_t clip, const Frame& frame, const dl::Rect& box,
                                Opened& opened) {
    if (!enterReference(clip)) return mFailure.isOk(); // a cycle: the link is ignored
    const Element& c = mDoc.at(clip);
    bool drawable = true;
    // §14.3.5: clipPathUnits=objectBoundingBox maps the unit square onto the box.
    dl::Affine units;
    if (const std::string* u = c.attribute("clipPathUnits"); u && trim(*u) == "objectBoundingBox") {
        if (!(box.width() > 0 && box.height() > 0)) drawable = false;
        units = {box.width(), 0, 0, box.height(), box.x0, box.y0};
    }
    dl::Affine own;
    if (const std::string* t = c.attribute("transform")) {
        own = aboutOrigin(parseTransform(*t).value_or(dl::Affine{}), c, frame);
        // A clip path mapped out of range clips everything away.
        if (!own.isFinite() || own.determinant() == 0) drawable = false;
    }
    if (drawable) {
        if (const auto selfId = parseFuncIri(c.propertyOr("clip-path", "none"))) {
            const uint32_t self = referenced(*selfId, {"clipPath"});
            if (self != kNoElement)
                drawable = openClipPath(self, frame, box, opened);
            else if (mDoc.find(*selfId) != kNoElement)
                drawable = false;
        }
    }
    if (drawable) {
        Frame content;
        content.ctm = units.then(own).then(frame.ctm);
        content.viewport = frame.viewport;
        const std::vector<ClipChild> children = clipChildren(clip, content);
        const auto plain = [&](const ClipChild& child) {
            const Element& e = mDoc.at(child.shape);
            return !e.property("clip-path") || e.propertyOr("clip-path", "none") == "none";
        };
        dl::PathBuilder path;
        if (children.size() == 1 && plain(children[0])) {
            if (!clipChildPath(children[0], path)) path.rect(0, 0, 0, 0);
            mBuilder.pushClipPath(mBuilder.addPath(path), transformId(children[0].frame.ctm),
                                  children[0].frame.style.clipRule);
            opened.items.push_back(Opened::kClip);
        } else if (children.empty()) {
            path.moveTo(0, 0);
            path.lineTo(0, 0); // nothing is inside an empty clip path
            mBuilder.pushClipPath(mBuilder.addPath(path), 0, dl::FillRule::kNonZero);
            opened.items.push_back(Opened::kClip);
        } else {
            dl::SoftMask mask;
            mask.kind = dl::SoftMaskKind::kAlpha;
            mask.content = mBuilder.beginSubList();
            for (const ClipChild& child : children)
                drawClipChild(child);
            mBuilder.endSubList();
            dl::Group group;
            group.isolated = true;
            group.softMask = mBuilder.addSoftMask(std::move(mask));
            mBuilder.beginGroup(mBuilder.addGroup(group));
            opened.items.push_back(Opened::kGroup);
        }
    }
    leaveReference(clip);
    return drawable && mFailure.isOk();
}

bool SvgConverter::clipChildPath(const ClipChild& child, dl::PathBuilder& path) const {
    const Element& e = mDoc.at(child.shape);
    if (child.textPath) {
        path = *child.textPath;
        return !path.isEmpty();
    }
    if (!child.frame.style.visible) return false;
    return shapePath(e, child.frame, path) && !path.isEmpty();
}

void SvgConverter::drawClipChild(const ClipChild& child) {
    dl::PathBuilder path;
    if (!clipChildPath(child, path)) return;
    Opened opened;
    const Element& e = mDoc.at(child.shape);
    if (const auto id = parseFuncIri(e.propertyOr("clip-path", "none"))) {
        const uint32_t clip = referenced(*id, {"clipPath"});
        if (clip != kNoElement && !openClipPath(clip, child.frame, pathBounds(path), opened)) {
            close(opened);
            return;
        }
    }
    mBuilder.fillPath(mBuilder.addPath(path), transformId(child.frame.ctm),
                      child.frame.style.clipRule, solidPaint(Color{0, 0, 0, 1}, 1));
    close(opened);
}

std::optional<uint32_t> SvgConverter::maskSoftMask(uint32_t mask, const Frame& frame,
                                                   const dl::Rect& box) {
    if (!enterReference(mask)) return dl::kNone; // a cycle: the link is ignored
    const Element& m = mDoc.at(mask);
    const auto attr = [&](std::string_view name) {
        const std::string* v = m.attribute(name);
        return v ? trim(*v) : std::string_view{};
    };
    const bool userSpace = attr("maskUnits") == "userSpaceOnUse";
    const bool contentBox = attr("maskContentUnits") == "objectBoundingBox";
    const bool hasBox = box.width() > 0 && box.height() > 0;
    std::optional<uint32_t> result;
    if ((!userSpace || contentBox) && !hasBox) {
        leaveReference(mask);
        return std::nullopt; // §7.11: nothing to measure against: the element is not drawn
    }
    const Viewport unitViewport = userSpace ? frame.viewport : Viewport{1, 1};
    const auto coordinate = [&](std::string_view name, Axis axis, double fallbackPercent) {
        const auto l = parseLength(attr(name));
        const Length value = l ? *l : Length{fallbackPercent, LengthUnit::kPercent};
        return resolveLength(value, axis, unitViewport, frame.style.fontSize);
    };
    double x = coordinate("x", Axis::kX, -10), y = coordinate("y", Axis::kY, -10);
    double w = coordinate("width", Axis::kX, 120), h = coordinate("height", Axis::kY, 120);
    if (!userSpace) {
        x = box.x0 + x * box.width();
        y = box.y0 + y * box.height();
        w *= box.width();
        h *= box.height();
    }
    if (w > 0 && h > 0 && inFloatRange({x, y, x + w, y + h})) {
        dl::SoftMask soft;
        soft.kind = m.propertyOr("mask-type", "luminance") == "alpha"
                        ? dl::SoftMaskKind::kAlpha
                        : dl::SoftMaskKind::kLuminance;
        soft.content = mBuilder.beginSubList();
        // A mask on the mask element masks its content (CSS Masking §7.1).
        std::optional<uint32_t> inner = dl::kNone;
        if (const auto id = parseFuncIri(m.propertyOr("mask", "none"))) {
            const uint32_t other = referenced(*id, {"mask"});
            // A chain of masks on masks that comes back to one being drawn is ignored as a
            // whole, as resvg does (masking/mask/recursive-on-self).
            if (other != kNoElement && !maskChainReturns(other))
                inner = maskSoftMask(other, frame, box);
        }
        if (inner) {
            if (*inner != dl::kNone) {
                dl::Group group;
                group.isolated = true;
                group.softMask = *inner;
                mBuilder.beginGroup(mBuilder.addGroup(group));
            }
            dl::PathBuilder region;
            region.rect(float(x), float(y), float(w), float(h));
            mBuilder.pushClipPath(mBuilder.addPath(region), transformId(frame.ctm),
                                  dl::FillRule::kNonZero);
            Frame content;
            content.ctm = frame.ctm;
            if (contentBox)
                content.ctm =
                    dl::Affine{box.width(), 0, 0, box.height(), box.x0, box.y0}.then(frame.ctm);
            content.style = styleOf(mask);
            content.viewport = frame.viewport;
            renderChildren(mask, content);
            mBuilder.popClip();
            if (*inner != dl::kNone) mBuilder.endGroup();
        }
        mBuilder.endSubList();
        result = mBuilder.addSoftMask(std::move(soft));
    }
    leaveReference(mask);
    return result;
}

bool SvgConverter::maskChainReturns(uint32_t mask) const {
    for (uint32_t i = mask, steps = 0; i != kNoElement && steps <= mSvgLimits.maxReferenceDepth;
         ++steps) {
        if (onReferenceStack(i)) return true;
        const auto id = parseFuncIri(mDoc.at(i).propertyOr("mask", "none"));
        i = id ? referenced(*id, {"mask"}) : kNoElement;
    }
    return false;
}

void SvgConverter::renderMarkers(const dl::PathBuilder& path, const Frame& frame) {
    const Style& s = frame.style;
    if (s.markerStart.empty() && s.markerMid.empty() && s.markerEnd.empty()) return;
    const std::vector<MarkerVertex> vertices = markerVertices(path);
    if (vertices.empty()) return;
    const double strokeWidth =
        resolveLength(s.strokeWidth, Axis::kOther, frame.viewport, s.fontSize);
    Frame context = frame;
    context.contextFill = resolvePaint(s.fill, frame);
    context.contextStroke = resolvePaint(s.stroke, frame);
    context.contextBox = pathBounds(path);
    context.contextUse = kNoElement;
    context.contextCtm = frame.ctm;
    const auto place = [&](const std::string& id, const MarkerVertex& v, bool start) {
        if (id.empty()) return;
        const uint32_t marker = referenced(id, {"marker"});
        if (marker == kNoElement) return;
        renderMarker(marker, context, v.at, v.angle, strokeWidth, start);
    };
    place(s.markerStart, vertices.front(), true);
    for (size_t i = 1; i + 1 < vertices.size(); ++i)
        place(s.markerMid, vertices[i], false);
    place(s.markerEnd, vertices.back(), false);
}

void SvgConverter::renderMarker(uint32_t marker, const Frame& frame, dl::Point at, double angle,
                                double strokeWidth, bool start) {
    const Element& m = mDoc.at(marker);
    if (!enterReference(marker)) return;
    if (!countExpansion()) {
        leaveReference(marker);
        return;
    }
    const auto attr = [&](std::string_view name) {
        const std::string* v = m.attribute(name);
        return v ? trim(*v) : std::string_view{};
    };
    const double scale = attr("markerUnits") == "userSpaceOnUse" ? 1.0 : strokeWidth;
    const double mw = length(m, "markerWidth", Axis::kX, frame, 3);
    const double mh = length(m, "markerHeight", Axis::kY, frame, 3);
    if (mw > 0 && mh > 0 && scale > 0 && inFloatRange({mw, mh, scale})) {
        double rotate = 0;
        const std::string_view orient = attr("orient");
        if (orient == "auto") {
            rotate = angle;
        } else if (orient == "auto-start-reverse") {
            rotate = start ? angle + 180 : angle;
        } else if (!orient.empty()) {
            rotate = parseAngle(orient).value_or(0);
        }
        const dl::Affine viewBox = viewBoxTransform(m, 0, 0, mw, mh);
        const dl::Point ref = viewBox.apply({float(length(m, "refX", Axis::kX, frame, 0)),
                                             float(length(m, "refY", Axis::kY, frame, 0))});
        const dl::Affine placement = dl::Affine::translate(-ref.x, -ref.y)
                                         .then(dl::Affine::scale(float(scale), float(scale)))
                                         .then(rotation(rotate))
                                         .then(dl::Affine::translate(at.x, at.y))
                                         .then(frame.ctm);
        // overflow: inherit takes the parent's specified value
        // (painting/overflow/inherit-on-marker).
        std::string_view overflow = m.propertyOr("overflow", "hidden");
        for (uint32_t p = m.parent; overflow == "inherit" && p != kNoElement; p = mDoc.at(p).parent)
            overflow = mDoc.at(p).propertyOr("overflow", "visible");
        const bool clip = overflow != "visible" && overflow != "auto";
        if (clip) {
            dl::PathBuilder rect;
            rect.rect(0, 0, float(mw), float(mh));
            mBuilder.pushClipPath(mBuilder.addPath(rect), transformId(placement),
                                  dl::FillRule::kNonZero);
        }
        Frame content;
        content.ctm = viewBox.then(placement);
        content.style = styleOf(marker);
        content.viewport = {mw, mh};
        content.contextFill = frame.contextFill;
        content.contextStroke = frame.contextStroke;
        content.contextBox = frame.contextBox;
        content.contextUse = frame.contextUse;
        content.contextViewport = frame.contextViewport;
        content.contextCtm = frame.contextCtm;
        renderChildren(marker, content);
        if (clip) mBuilder.popClip();
    }
    leaveReference(marker);
}

} // namespace tessera::import::svg
