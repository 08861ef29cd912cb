#pragma once
/// \file
/// Points, rectangles and 2D affine transforms shared by every module.

#include <glm/vec2.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace tessera::dl {

/// A point or vector in whatever space the owner states (user space, device pixels, ...).
using Point = glm::vec2;

/// Axis-aligned rectangle, [x0, x1) × [y0, y1). Empty when x1 <= x0 or y1 <= y0.
struct Rect {
    float x0 = 0, y0 = 0, x1 = 0, y1 = 0;

    static Rect empty() {
        constexpr float inf = std::numeric_limits<float>::infinity();
        return {inf, inf, -inf, -inf};
    }
    bool isEmpty() const { return !(x1 > x0 && y1 > y0); }
    float width() const { return x1 - x0; }
    float height() const { return y1 - y0; }
    void include(Point p) {
        x0 = std::min(x0, p.x);
        y0 = std::min(y0, p.y);
        x1 = std::max(x1, p.x);
        y1 = std::max(y1, p.y);
    }
    Rect intersect(const Rect& o) const {
        return {std::max(x0, o.x0), std::max(y0, o.y0), std::min(x1, o.x1), std::min(y1, o.y1)};
    }
    bool intersects(const Rect& o) const { return !intersect(o).isEmpty(); }
    bool operator==(const Rect&) const = default;
};

/// 2D affine transform in PDF order [a b c d e f]:
///   x' = a·x + c·y + e,   y' = b·x + d·y + f.
/// Composition follows PDF's row-vector convention: `m.then(n)` applies m first, then n.
struct Affine {
    float a = 1, b = 0, c = 0, d = 1, e = 0, f = 0;

    static Affine identity() { return {}; }
    static Affine translate(float tx, float ty) { return {1, 0, 0, 1, tx, ty}; }
    static Affine scale(float sx, float sy) { return {sx, 0, 0, sy, 0, 0}; }

    Point apply(Point p) const { return {a * p.x + c * p.y + e, b * p.x + d * p.y + f}; }
    /// Applies only the linear part (for vectors).
    Point applyLinear(Point v) const { return {a * v.x + c * v.y, b * v.x + d * v.y}; }

    /// This transform followed by `n`.
    Affine then(const Affine& n) const {
        return {a * n.a + b * n.c,       a * n.b + b * n.d,       c * n.a + d * n.c,
                c * n.b + d * n.d,       e * n.a + f * n.c + n.e, e * n.b + f * n.d + n.f};
    }
    float determinant() const { return a * d - b * c; }
    bool isFinite() const {
        return std::isfinite(a) && std::isfinite(b) && std::isfinite(c) && std::isfinite(d) &&
               std::isfinite(e) && std::isfinite(f);
    }
    /// Largest factor by which the transform stretches any vector (the top singular value).
    float maxScale() const {
        const float p = a * a + b * b, q = c * c + d * d, r = a * c + b * d;
        const float h = 0.5f * (p + q), k = std::sqrt(0.25f * (p - q) * (p - q) + r * r);
        return std::sqrt(h + k);
    }
    /// Inverse; precondition: determinant() != 0.
    Affine inverse() const {
        const float det = determinant(), inv = 1.0f / det;
        return {d * inv, -b * inv, -c * inv, a * inv, (c * f - d * e) * inv, (b * e - a * f) * inv};
    }
    /// Bounding box of a rectangle after this transform.
    Rect mapRect(const Rect& r) const {
        Rect out = Rect::empty();
        out.include(apply({r.x0, r.y0}));
        out.include(apply({r.x1, r.y0}));
        out.include(apply({r.x0, r.y1}));
        out.include(apply({r.x1, r.y1}));
        return out;
    }
    bool operator==(const Affine&) const = default;
};

} // namespace tessera::dl
