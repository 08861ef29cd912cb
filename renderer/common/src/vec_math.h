#pragma once
/// \file
/// Small 2D vector helpers for the flattener, dasher and stroker (internal).

#include "tessera/dl/geometry.h"

#include <cmath>

namespace tessera::render::detail {

inline float dot(dl::Point a, dl::Point b) { return a.x * b.x + a.y * b.y; }
/// z of the 3D cross product: > 0 when b turns counter-clockwise from a (y-up).
inline float cross(dl::Point a, dl::Point b) { return a.x * b.y - a.y * b.x; }
/// `v` rotated by +90° (counter-clockwise, y-up): the left normal of a direction.
inline dl::Point perp(dl::Point v) { return {-v.y, v.x}; }
inline float length(dl::Point v) { return std::sqrt(dot(v, v)); }
inline dl::Point lerp(dl::Point a, dl::Point b, float t) { return a + (b - a) * t; }

} // namespace tessera::render::detail
