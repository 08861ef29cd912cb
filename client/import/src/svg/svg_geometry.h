#pragma once
/// \file
/// Geometry helpers of the SVG front end: viewBox fitting, rounded rectangles, tight path
/// bounds, path transforms and the vertices markers sit on. Pure functions.

#include "tessera/dl/builder.h"
#include "tessera/dl/geometry.h"

#include <initializer_list>
#include <string_view>
#include <vector>

namespace tessera::import::svg {

/// Whether every value is a finite number a float holds (|v| < 1e30): a rectangle made of them
/// is a valid display-list path.
inline bool inFloatRange(std::initializer_list<double> values) {
    for (const double v : values)
        if (!(v > -1e30 && v < 1e30)) return false;
    return true;
}

/// The viewBox → viewport transform of SVG 1.1 §7.8 for a preserveAspectRatio value ("" =
/// xMidYMid meet; "none" stretches).
dl::Affine fitViewBox(const dl::Rect& viewBox, const dl::Rect& viewport,
                      std::string_view preserveAspectRatio);

/// A rectangle with corner radii rx, ry (already clamped) as SVG 2 §10.2 draws it: clockwise
/// from (x + rx, y), arcs as cubics.
void appendRoundedRect(dl::PathBuilder& path, double x, double y, double w, double h, double rx,
                       double ry);

/// The tight bounds of a path (curve extrema, not control points); empty for an empty path.
/// A straight horizontal line has a zero-height box, which is not "empty" by Rect::isEmpty
/// but has x1 >= x0 and y1 == y0.
dl::Rect pathBounds(const dl::PathBuilder& path);

/// The path with every point mapped by `m`.
dl::PathBuilder transformPath(const dl::PathBuilder& path, const dl::Affine& m);

/// The numbers at the start of a list, up to the first one that does not parse (SVG 1.1 F.2:
/// render up to the error).
std::vector<double> parseLeadingNumbers(std::string_view text);

/// A vertex markers are placed on (SVG 1.1 §11.6.2): its position and the direction (degrees)
/// an `orient="auto"` marker takes there.
struct MarkerVertex {
    dl::Point at;
    double angle = 0;
};

/// The vertices of a path: every segment end, subpath starts included, with angles bisecting
/// the incoming and outgoing directions.
std::vector<MarkerVertex> markerVertices(const dl::PathBuilder& path);

} // namespace tessera::import::svg
