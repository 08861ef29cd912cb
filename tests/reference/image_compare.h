#pragma once
/// \file
/// Pixel comparison of two RGBA8 premultiplied images: the math behind `tessera-imgdiff`, the
/// librsvg acceptance tests and the conformance runner, kept in one place so that every test
/// measures "close enough" the same way.

#include "tessera/render/render_target.h"

#include <cstdint>

namespace tessera::test {

/// How far apart two images are. Channel deltas are in 1/255 units.
struct DiffStats {
    /// Mean of |a − b| over every channel (R, G, B, A) of every pixel.
    double meanAbs = 0;
    /// Largest |a − b| of any channel of any pixel (0..255).
    uint32_t maxDelta = 0;
    /// Pixels whose largest channel delta is strictly greater than the threshold.
    uint64_t pixelsOver = 0;
    /// Pixels compared (width × height).
    uint64_t pixels = 0;

    /// pixelsOver / pixels, 0 for an empty image.
    double fractionOver() const { return pixels == 0 ? 0.0 : double(pixelsOver) / double(pixels); }
};

/// Compares `a` with `b`. Preconditions: equal sizes (checked: aborts otherwise; callers check
/// sizes first and report a mismatch as an error). With `overWhite`, both images are first
/// composited over opaque white (premultiplied: c' = c + (255 − a), alpha' = 255), which is what
/// a viewer shows and makes differences in fully transparent pixels vanish.
DiffStats compare(const render::RgbaImage& a, const render::RgbaImage& b, uint32_t threshold,
                  bool overWhite);

/// A picture of where `a` and `b` differ, same size as they are: opaque red where a pixel's
/// largest channel delta exceeds `threshold`, elsewhere `a` (over white when `overWhite`) faded
/// to a light gray so that the shapes stay recognisable. Same preconditions as compare().
render::RgbaImage diffImage(const render::RgbaImage& a, const render::RgbaImage& b,
                            uint32_t threshold, bool overWhite);

/// `image` composited over opaque white: every pixel becomes (c + 255 − a, 255).
render::RgbaImage flattenOverWhite(const render::RgbaImage& image);

} // namespace tessera::test
