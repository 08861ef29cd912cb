#pragma once
/// \file
/// Job planning: turns a job's parameters and its display list into the output geometry the
/// scheduler renders — page box, output size, page → device transform, the region to render and
/// the grid of tiles over it. Pure values and pure functions; no threads, no rendering.

#include "tessera/dl/display_list.h"
#include "tessera/render/renderer.h"
#include "tessera/wire/job_params.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace tessera::server {

/// The geometry of one job, fixed when the job is accepted. Invariants (planJob() establishes
/// them): width, height, tileColumns, tileRows ≥ 1; `region` is non-empty and lies inside the
/// output; the tiles partition the region. Immutable once made; safe to read from many threads.
struct JobPlan {
    dl::Rect pageBox;         ///< page space; the part of the page mapped onto the output
    uint32_t width = 0;       ///< whole output, pixels
    uint32_t height = 0;      ///< whole output, pixels
    dl::Affine pageToDevice;  ///< page space → output pixels (y down, origin top-left)
    render::PixelRect region; ///< output pixels that are rendered; never empty
    uint32_t tileSize = 0;    ///< side of the square tiles; edge tiles are clipped to the region
    uint32_t tileColumns = 0; ///< tiles across the region
    uint32_t tileRows = 0;    ///< tiles down the region
    render::PixelFormat format = render::PixelFormat::kRgba8Premultiplied;
    std::vector<std::string> spots; ///< NChannel only: the spot channels after CMYK
    /// NChannel: the output-intent profile; null = the default CMYK profile.
    std::shared_ptr<const std::vector<uint8_t>> outputProfile;
    std::string displaySpace; ///< RGB: the tiles' display space; empty = sRGB
    bool antialias = true;

    /// Tiles in the job, tileColumns × tileRows.
    uint32_t tileCount() const { return tileColumns * tileRows; }
    /// Output pixels of tile `index` (row-major over the region, 0 = top-left). Precondition:
    /// index < tileCount().
    render::PixelRect tileRect(uint32_t index) const;
    /// Options that render exactly tile `index` of this job (cancel and threads left unset).
    render::RenderOptions tileOptions(uint32_t index) const;
    /// Bytes per pixel of `format`.
    uint32_t bytesPerPixel() const;
};

/// Plans a job. The page box is `params.pageBox`, or the list's page when that is all zero.
/// Output size: width × height with the page box fitted and centred (render::fitPageTransform),
/// or, when both are 0, the page box at `params.dpi` (render::rasterAtDpi). The region is
/// `params.region`, or the whole output when that is all zero; it must lie inside the output.
/// Also checks the scheduling fields (priority, backend, deadline, idempotency key) so that a
/// planned job needs no further validation.
/// Errors, each naming the field: kInvalidArgument (malformed: "pageBox", "width", "height",
/// "dpi", "region", "spots", "colorMode", "priority", "backend"), kLimitExceeded (over a
/// JobLimits field: "width", "height", "maxOutputPixels", "tileSize", "spots", "deadlineMs",
/// "idempotencyKey"), kUnsupported for NChannel output (issue #4).
/// Thread-safety: a pure function.
[[nodiscard]] Result<JobPlan> planJob(const wire::JobParams& params, const dl::DisplayList& list,
                                      const wire::JobLimits& limits = {});

} // namespace tessera::server
