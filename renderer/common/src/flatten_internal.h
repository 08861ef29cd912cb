#pragma once
/// \file
/// Flattening with per-point curve marks, for the stroker (internal).

#include "tessera/render/flatten.h"

#include <vector>

namespace tessera::render::detail {

/// flattenPath, and when `smooth` is non-null also appends one flag per output point: 1 for a
/// point strictly inside a curve (the stroker gives those a round join), 0 for a path vertex.
void flattenPathMarked(std::span<const dl::Verb> verbs, std::span<const dl::Point> points,
                       const dl::Affine& m, float tolerance, FlatPath& out,
                       std::vector<uint8_t>* smooth);

} // namespace tessera::render::detail
