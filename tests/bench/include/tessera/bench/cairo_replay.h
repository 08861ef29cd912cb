#pragma once
/// \file
/// Replays a display list into Cairo, the peer renderer of the benchmarks ("tessera ≥ 2× faster
/// than Cairo on the same geometry"). Same paths, transforms, fill rules, strokes, clips and
/// groups; constructs Cairo has no direct equivalent for are skipped and counted, so a report
/// can say how much of the scene the peer did not draw.

#include "tessera/dl/display_list.h"

#include <cstdint>
#include <memory>

typedef struct _cairo_surface cairo_surface_t;

namespace tessera::bench {

/// What one replay left out.
struct CairoReplayStats {
    uint32_t skippedCommands = 0;   ///< commands not drawn (images, shadings, pattern paints, ...)
    uint32_t unsupportedColors = 0; ///< solid colors outside Gray/RGB/CMYK, painted as gray 0.5
};

/// A Cairo ARGB32 image surface (premultiplied, native-endian), owned. Not thread-safe.
class CairoCanvas {
  public:
    /// Errors: kOutOfMemory / kInternal when Cairo cannot make the surface.
    static Result<CairoCanvas> create(uint32_t width, uint32_t height);

    uint32_t width() const { return mWidth; }
    uint32_t height() const { return mHeight; }
    cairo_surface_t* surface() const { return mSurface.get(); }

    /// Draws the main list of `list`, page space mapped by `pageToDevice`, over transparent
    /// (the surface is cleared first, as a Tessera renderer clears its target). Paths are rebuilt
    /// on every call, as a renderer that flattens per render does.
    CairoReplayStats replay(const dl::DisplayList& list, const dl::Affine& pageToDevice);

    /// Reads pixel (x, y) as premultiplied R, G, B, A (for tests).
    void readPixel(uint32_t x, uint32_t y, uint8_t rgba[4]) const;

  private:
    struct SurfaceDeleter {
        void operator()(cairo_surface_t* surface) const;
    };
    CairoCanvas(cairo_surface_t* surface, uint32_t width, uint32_t height)
        : mSurface(surface), mWidth(width), mHeight(height) {}

    std::unique_ptr<cairo_surface_t, SurfaceDeleter> mSurface;
    uint32_t mWidth = 0, mHeight = 0;
};

} // namespace tessera::bench
