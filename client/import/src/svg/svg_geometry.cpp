// Geometry helpers. pathBounds solves the derivative of each curve for its extrema; the marker
// directions follow SVG 1.1 §11.6.2 (the bisector of the incoming and outgoing tangents, with
// closed subpaths joining their first and last segments).
#include "svg_geometry.h"

#include "svg_values.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace tessera::import::svg {

dl::Affine fitViewBox(const dl::Rect& vb, const dl::Rect& vp, std::string_view par) {
    par = trim(par);
    if (par.starts_with("defer")) par = trim(par.substr(5));
    const double sx = vp.width() / vb.width(), sy = vp.height() / vb.height();
    if (par.starts_with("none")) {
        return dl::Affine::translate(-vb.x0, -vb.y0)
            .then(dl::Affine::scale(float(sx), float(sy)))
            .then(dl::Affine::translate(vp.x0, vp.y0));
    }
    const bool slice = par.find("slice") != std::string_view::npos;
    const double s = slice ? std::max(sx, sy) : std::min(sx, sy);
    const std::string_view align = par.substr(0, std::min(par.find(' '), par.size()));
    const auto fraction = [&](std::string_view axisMin, std::string_view axisMid) {
        if (align.find(axisMin) != std::string_view::npos) return 0.0;
        if (align.find(axisMid) != std::string_view::npos || align.empty()) return 0.5;
        return align.size() == 8 ? 1.0 : 0.5;
    };
    const double fx = fraction("xMin", "xMid"), fy = fraction("YMin", "YMid");
    const double tx = vp.x0 + (vp.width() - vb.width() * s) * fx;
    const double ty = vp.y0 + (vp.height() - vb.height() * s) * fy;
    return dl::Affine::translate(-vb.x0, -vb.y0)
        .then(dl::Affine::scale(float(s), float(s)))
        .then(dl::Affine::translate(float(tx), float(ty)));
}

void appendRoundedRect(dl::PathBuilder& path, double x, double y, double w, double h, double rx,
                       double ry) {
    const auto f = [](double v) { return float(v); };
    if (rx <= 0 || ry <= 0) {
        path.rect(f(x), f(y), f(w), f(h));
        return;
    }
    const double k = 0.5522847498307936; // 4/3 (sqrt 2 - 1): a quarter circle as one cubic
    const double kx = rx * k, ky = ry * k;
    const double r = x + w, b = y + h;
    path.moveTo(f(x + rx), f(y));
    path.lineTo(f(r - rx), f(y));
    path.cubicTo(f(r - rx + kx), f(y), f(r), f(y + ry - ky), f(r), f(y + ry));
    path.lineTo(f(r), f(b - ry));
    path.cubicTo(f(r), f(b - ry + ky), f(r - rx + kx), f(b), f(r - rx), f(b));
    path.lineTo(f(x + rx), f(b));
    path.cubicTo(f(x + rx - kx), f(b), f(x), f(b - ry + ky), f(x), f(b - ry));
    path.lineTo(f(x), f(y + ry));
    path.cubicTo(f(x), f(y + ry - ky), f(x + rx - kx), f(y), f(x + rx), f(y));
    path.close();
}

namespace {

/// Roots in (0, 1) of a t² + b t + c.
int quadraticRoots(double a, double b, double c, double roots[2]) {
    int n = 0;
    const auto keep = [&](double t) {
        if (t > 0 && t < 1) roots[n++] = t;
    };
    if (std::fabs(a) < 1e-12) {
        if (std::fabs(b) > 1e-12) keep(-c / b);
        return n;
    }
    const double disc = b * b - 4 * a * c;
    if (disc < 0) return 0;
    const double sq = std::sqrt(disc);
    keep((-b + sq) / (2 * a));
    keep((-b - sq) / (2 * a));
    return n;
}

void includeCubic(dl::Rect& box, dl::Point p0, dl::Point p1, dl::Point p2, dl::Point p3) {
    box.include(p3);
    for (int axis = 0; axis < 2; ++axis) {
        const double a = p0[axis], b = p1[axis], c = p2[axis], d = p3[axis];
        // derivative / 3: (−a + 3b − 3c + d) t² + 2 (a − 2b + c) t + (b − a)
        double roots[2];
        const int n = quadraticRoots(-a + 3 * b - 3 * c + d, 2 * (a - 2 * b + c), b - a, roots);
        for (int i = 0; i < n; ++i) {
            const double t = roots[i], u = 1 - t;
            const auto at = [&](int k) {
                return float(u * u * u * p0[k] + 3 * u * u * t * p1[k] + 3 * u * t * t * p2[k] +
                             t * t * t * p3[k]);
            };
            box.include({at(0), at(1)});
        }
    }
}

} // namespace

dl::Rect pathBounds(const dl::PathBuilder& path) {
    dl::Rect box = dl::Rect::empty();
    const auto verbs = path.verbs();
    const auto pts = path.points();
    size_t p = 0;
    dl::Point current{0, 0};
    for (const dl::Verb v : verbs) {
        switch (v) {
        case dl::Verb::kMoveTo:
        case dl::Verb::kLineTo:
            current = pts[p++];
            box.include(current);
            break;
        case dl::Verb::kQuadTo: {
            const dl::Point c = pts[p], e = pts[p + 1];
            p += 2;
            includeCubic(box, current, current + (c - current) * (2.0f / 3),
                         e + (c - e) * (2.0f / 3), e);
            current = e;
            break;
        }
        case dl::Verb::kCubicTo:
            includeCubic(box, current, pts[p], pts[p + 1], pts[p + 2]);
            current = pts[p + 2];
            p += 3;
            break;
        case dl::Verb::kClose: break;
        }
    }
    return box;
}

dl::PathBuilder transformPath(const dl::PathBuilder& path, const dl::Affine& m) {
    dl::PathBuilder out;
    const auto pts = path.points();
    size_t p = 0;
    for (const dl::Verb v : path.verbs()) {
        const auto q = [&](int k) { return m.apply(pts[p + k]); };
        switch (v) {
        case dl::Verb::kMoveTo: out.moveTo(q(0).x, q(0).y); break;
        case dl::Verb::kLineTo: out.lineTo(q(0).x, q(0).y); break;
        case dl::Verb::kQuadTo: out.quadTo(q(0).x, q(0).y, q(1).x, q(1).y); break;
        case dl::Verb::kCubicTo: out.cubicTo(q(0).x, q(0).y, q(1).x, q(1).y, q(2).x, q(2).y); break;
        case dl::Verb::kClose: out.close(); break;
        }
        p += size_t(dl::verbPointCount(v));
    }
    return out;
}

std::vector<double> parseLeadingNumbers(std::string_view text) {
    std::vector<double> out;
    std::string_view rest = trim(text);
    while (!rest.empty()) {
        size_t end = 0;
        // a number ends at a separator or at a sign that does not follow an exponent
        while (end < rest.size() && rest[end] != ',' && rest[end] != ' ' && rest[end] != '\t' &&
               rest[end] != '\n' && rest[end] != '\r' &&
               !(end > 0 && (rest[end] == '-' || rest[end] == '+') && rest[end - 1] != 'e' &&
                 rest[end - 1] != 'E'))
            ++end;
        const auto value = parseNumber(rest.substr(0, end));
        if (!value) break;
        out.push_back(*value);
        rest = trim(rest.substr(end));
        if (!rest.empty() && rest.front() == ',') rest = trim(rest.substr(1));
    }
    return out;
}

namespace {

double directionDeg(dl::Point from, dl::Point to) {
    return std::atan2(double(to.y - from.y), double(to.x - from.x)) * 180.0 / std::numbers::pi;
}

double bisect(double inDeg, double outDeg) {
    double d = outDeg - inDeg;
    while (d > 180)
        d -= 360;
    while (d < -180)
        d += 360;
    return inDeg + d / 2;
}

/// One segment: its start and end and the tangents there.
struct Segment {
    dl::Point from, to;
    double startDir = 0, endDir = 0;
    bool startsSubpath = false;
};

/// The tangent direction from a to b, or from the next distinct point.
double tangent(dl::Point a, dl::Point b, dl::Point c, dl::Point d) {
    if (a != b) return directionDeg(a, b);
    if (a != c) return directionDeg(a, c);
    return directionDeg(a, d);
}

} // namespace

std::vector<MarkerVertex> markerVertices(const dl::PathBuilder& path) {
    std::vector<Segment> segments;
    const auto pts = path.points();
    size_t p = 0;
    dl::Point current{0, 0}, start{0, 0};
    bool newSubpath = false;
    std::vector<MarkerVertex> out;
    for (const dl::Verb v : path.verbs()) {
        Segment s;
        s.from = current;
        switch (v) {
        case dl::Verb::kMoveTo:
            current = start = pts[p];
            newSubpath = true;
            p += 1;
            continue;
        case dl::Verb::kLineTo:
            s.to = pts[p];
            s.startDir = s.endDir = directionDeg(s.from, s.to);
            p += 1;
            break;
        case dl::Verb::kQuadTo:
            s.to = pts[p + 1];
            s.startDir = tangent(s.from, pts[p], s.to, s.to);
            s.endDir = pts[p] != s.to ? directionDeg(pts[p], s.to) : directionDeg(s.from, s.to);
            p += 2;
            break;
        case dl::Verb::kCubicTo:
            s.to = pts[p + 2];
            s.startDir = tangent(s.from, pts[p], pts[p + 1], s.to);
            s.endDir = pts[p + 1] != s.to ? directionDeg(pts[p + 1], s.to)
                       : pts[p] != s.to   ? directionDeg(pts[p], s.to)
                                          : directionDeg(s.from, s.to);
            p += 3;
            break;
        case dl::Verb::kClose:
            s.to = start;
            s.startDir = s.endDir = directionDeg(s.from, s.to);
            break;
        }
        s.startsSubpath = newSubpath;
        newSubpath = false;
        current = s.to;
        segments.push_back(s);
    }
    // A lone moveTo still gets a vertex.
    if (segments.empty()) {
        if (!path.isEmpty()) out.push_back({pts[0], 0});
        return out;
    }
    for (size_t i = 0; i < segments.size(); ++i) {
        const Segment& s = segments[i];
        if (s.startsSubpath) {
            // a subpath start: the outgoing direction
            out.push_back({s.from, s.startDir});
        }
        const bool last = i + 1 == segments.size() || segments[i + 1].startsSubpath;
        if (last) {
            // The end of a subpath takes its last segment's direction, a closing one included;
            // the start keeps its outgoing direction (as resvg places them:
            // painting/marker/orient=auto-on-M-L-Z).
            out.push_back({s.to, s.endDir});
        } else {
            out.push_back({s.to, bisect(s.endDir, segments[i + 1].startDir)});
        }
    }
    return out;
}

} // namespace tessera::import::svg
