#pragma once
/// \file
/// Test-only geometry: building paths, and measuring outlines (signed area, nonzero area by
/// point sampling, winding numbers, bounds, distances).

#include "tessera/dl/geometry.h"
#include "tessera/dl/types.h"
#include "tessera/render/flatten.h"

#include <cmath>
#include <vector>

namespace tessera::render::test {

/// A path as verbs + points, in user space.
struct TestPath {
    std::vector<dl::Verb> verbs;
    std::vector<dl::Point> points;

    TestPath& moveTo(float x, float y) { return add(dl::Verb::kMoveTo, {{x, y}}); }
    TestPath& lineTo(float x, float y) { return add(dl::Verb::kLineTo, {{x, y}}); }
    TestPath& quadTo(float x1, float y1, float x2, float y2) {
        return add(dl::Verb::kQuadTo, {{x1, y1}, {x2, y2}});
    }
    TestPath& cubicTo(float x1, float y1, float x2, float y2, float x3, float y3) {
        return add(dl::Verb::kCubicTo, {{x1, y1}, {x2, y2}, {x3, y3}});
    }
    TestPath& close() { return add(dl::Verb::kClose, {}); }
    /// A circle of four cubics, counter-clockwise (y-up), closed.
    TestPath& circle(float cx, float cy, float r) {
        const float k = 0.5522847498f * r;
        moveTo(cx + r, cy);
        cubicTo(cx + r, cy + k, cx + k, cy + r, cx, cy + r);
        cubicTo(cx - k, cy + r, cx - r, cy + k, cx - r, cy);
        cubicTo(cx - r, cy - k, cx - k, cy - r, cx, cy - r);
        cubicTo(cx + k, cy - r, cx + r, cy - k, cx + r, cy);
        return close();
    }

private:
    TestPath& add(dl::Verb v, std::initializer_list<dl::Point> pts) {
        verbs.push_back(v);
        points.insert(points.end(), pts.begin(), pts.end());
        return *this;
    }
};

/// Sum over contours of the shoelace area (each implicitly closed). Counter-clockwise in y-up
/// is positive.
inline double signedArea(const FlatPath& path) {
    double area = 0;
    for (size_t c = 0; c < path.contourCount(); ++c) {
        const auto pts = path.contour(c);
        for (size_t i = 0; i < pts.size(); ++i) {
            const dl::Point a = pts[i], b = pts[(i + 1) % pts.size()];
            area += (static_cast<double>(a.x) * b.y - static_cast<double>(b.x) * a.y) * 0.5;
        }
    }
    return area;
}

inline double contourSignedArea(const FlatPath& path, size_t c) {
    FlatPath one;
    const auto pts = path.contour(c);
    one.points.assign(pts.begin(), pts.end());
    one.contourEnds.push_back(static_cast<uint32_t>(pts.size()));
    one.contourClosed.push_back(1);
    return signedArea(one);
}

/// Winding number of all contours (implicitly closed) around p.
inline int windingNumber(const FlatPath& path, dl::Point p) {
    int w = 0;
    for (size_t c = 0; c < path.contourCount(); ++c) {
        const auto pts = path.contour(c);
        for (size_t i = 0; i < pts.size(); ++i) {
            const dl::Point a = pts[i], b = pts[(i + 1) % pts.size()];
            const double side = (static_cast<double>(b.x) - a.x) * (static_cast<double>(p.y) - a.y) -
                                (static_cast<double>(p.x) - a.x) * (static_cast<double>(b.y) - a.y);
            if (a.y <= p.y && p.y < b.y && side > 0) ++w;
            else if (b.y <= p.y && p.y < a.y && side < 0) --w;
        }
    }
    return w;
}

inline dl::Rect bounds(const FlatPath& path) {
    dl::Rect r = dl::Rect::empty();
    for (const dl::Point p : path.points) r.include(p);
    return r;
}

/// Area of the nonzero region, by sampling cell centres of a grid of pitch `step` over `box`.
inline double nonzeroArea(const FlatPath& path, const dl::Rect& box, double step) {
    long inside = 0;
    for (double y = box.y0 + step / 2; y < box.y1; y += step) {
        for (double x = box.x0 + step / 2; x < box.x1; x += step) {
            if (windingNumber(path, {static_cast<float>(x), static_cast<float>(y)}) != 0) ++inside;
        }
    }
    return static_cast<double>(inside) * step * step;
}

/// Largest |winding number| seen on the sample grid: 1 means the outline never overlaps itself.
inline int maxAbsWinding(const FlatPath& path, const dl::Rect& box, double step) {
    int most = 0;
    for (double y = box.y0 + step / 2; y < box.y1; y += step) {
        for (double x = box.x0 + step / 2; x < box.x1; x += step) {
            most = std::max(most, std::abs(windingNumber(path, {static_cast<float>(x),
                                                                static_cast<float>(y)})));
        }
    }
    return most;
}

inline double distanceToSegment(dl::Point p, dl::Point a, dl::Point b) {
    const double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
    double t = len2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / len2 : 0;
    t = std::clamp(t, 0.0, 1.0);
    const double ex = a.x + t * dx - p.x, ey = a.y + t * dy - p.y;
    return std::sqrt(ex * ex + ey * ey);
}

inline bool allFinite(const FlatPath& path) {
    for (const dl::Point p : path.points) {
        if (!std::isfinite(p.x) || !std::isfinite(p.y)) return false;
    }
    return true;
}

} // namespace tessera::render::test
