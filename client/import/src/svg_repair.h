#pragma once
/// \file
/// Repairs of SVG text that MuPDF 1.21's SVG reader cannot survive, applied before it parses.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace tessera::import {

/// Cuts every `points` attribute (polyline, polygon) at its first token that is not a number,
/// as SVG 1.1 §9.7.1 / SVG 2 "error handling" prescribe: the shape is drawn with the points
/// before the error. MuPDF 1.21 instead loops forever on such a token (its lexer neither reads
/// nor skips it). A value holding an entity reference (`&#10;`) is cut at the `&` too: the
/// points before it still draw. Returns the repaired text, or nullopt when nothing needs repair.
std::optional<std::vector<uint8_t>> repairSvgPoints(std::span<const uint8_t> svg);

} // namespace tessera::import
