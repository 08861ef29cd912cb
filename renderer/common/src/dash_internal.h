#pragma once
/// \file
/// Dashing with the stroker's per-point side data (internal).

#include "tessera/render/dash.h"

#include <vector>

namespace tessera::render::detail {

/// dashPath, and optionally: `smoothIn` (one flag per point of `path`, or empty) is carried to
/// `smoothOut` (one flag per output point; dash ends get 0), and `startDirections` receives one
/// unit vector per output contour, the direction of the path where that dash starts ((1, 0)
/// for a copied zero-length contour). Null outputs are skipped.
[[nodiscard]] bool dashPolyline(const FlatPath& path, std::span<const uint8_t> smoothIn,
                                std::span<const float> dashes, float phase, FlatPath& out,
                                std::vector<uint8_t>* smoothOut,
                                std::vector<dl::Point>* startDirections);

} // namespace tessera::render::detail
