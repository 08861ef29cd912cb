#pragma once
/// \file
/// Dashing of flattened polylines (PDF 32000-1 §8.4.3.6, SVG stroke-dasharray).

#include "tessera/render/flatten.h"

#include <span>

namespace tessera::render {

/// Most dashes one call may produce; a pattern that would make more is drawn solid (as Skia does),
/// so a tiny period on a long path cannot exhaust memory.
inline constexpr size_t kMaxDashes = size_t{1} << 20;

/// Whether `dashes` is a usable pattern: non-empty, every length finite and >= 0, sum > 0.
/// Other patterns mean "solid" (SVG 2 §13.5.5; PDF makes them an error, we draw solid).
bool isDashPatternUsable(std::span<const float> dashes);

/// Cuts each contour of `path` (a polyline; lengths are measured in its space, user space for
/// strokes) into dashes and appends them to `out` as open contours (contourClosed = 0).
///
/// `dashes` alternates on and off lengths; an odd count repeats the array, so [3] is 3 on, 3 off
/// (§8.4.3.6). `phase` is the distance into the pattern at which every contour starts (dashes
/// restart at each subpath); negative phases wrap (SVG stroke-dashoffset). Zero-length "on"
/// dashes are kept as 2-point degenerate contours (round/square caps make them dots). On a closed
/// contour (contourClosed = 1) the closing segment is dashed too, and a dash running through the
/// closing point continues across it as one contour; a closed contour that one dash covers
/// entirely is appended unchanged and stays closed. A zero-length contour is copied when the
/// pattern is "on" at its start, dropped otherwise.
///
/// Returns false and appends nothing when the pattern is not usable or would exceed kMaxDashes:
/// the caller then strokes `path` solid.
[[nodiscard]] bool dashPath(const FlatPath& path, std::span<const float> dashes, float phase,
                            FlatPath& out);

} // namespace tessera::render
