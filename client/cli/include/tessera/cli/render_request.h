#pragma once
/// \file
/// What `tessera render` was asked to do, and the output size and transform that follow from
/// it. Pure functions: no files, no rendering; thread-safe.

#include "tessera/dl/display_list.h"
#include "tessera/render/renderer.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace tessera::cli {

/// The arguments of one `tessera render` invocation, as parsed from the command line.
struct RenderRequest {
    std::string input;    ///< .json display list, or a document the importer reads (.pdf, .svg)
    std::string output;   ///< image file; empty = do not render (only with dumpJson)
    std::string dumpJson; ///< file for the display list's pretty JSON text form; empty = none
    std::optional<uint32_t> width;  ///< output width, pixels (fit, keeping aspect ratio)
    std::optional<uint32_t> height; ///< output height, pixels
    std::optional<float> dpi;       ///< raster at this resolution, page units being 1/72 inch
    uint32_t page = 1;              ///< 1-based page number
    render::BackendKind backend = render::BackendKind::kAuto;
    uint32_t threads = 0;    ///< worker threads; 0 = one per hardware thread
    uint32_t tileSize = 256; ///< tile side, pixels
    uint32_t samples = 4;    ///< --samples: the GPU backend's MSAA samples (clamped to the device)
    std::string gpuDevice = "auto"; ///< --gpu-device auto|hardware|software
    /// Render on this daemon ("unix:PATH" or "tcp:HOST:PORT") instead of in-process; empty =
    /// local. The image written is the same either way.
    std::string server;
    std::string token;  ///< --token: shared secret for the daemon's hello
    bool batch = false; ///< --priority batch: schedule as print work, not as a preview
    /// --color cmyk: render NChannel (CMYK + `spots`) instead of RGB.
    bool cmyk = false;
    std::vector<std::string> spots; ///< --spots NAME,…: spot channels after CMYK
    bool allSpots = false;          ///< --spots all: every spot the document uses
    uint32_t depth = 8;             ///< --depth 8|16: bits per NChannel sample
    std::string profile;            ///< --profile FILE: CMYK output ICC profile; empty = default
    std::string separations;        ///< --separations PREFIX: one gray TIFF per ink
    std::string displaySpace;       ///< --display-space NAME: RGB output's OCIO space
};

/// Checks combinations the parser cannot: --dpi with --width/--height, zero sizes, no output at
/// all, page 0, NChannel options without --color cmyk, an output extension the color mode has
/// no writer for. Errors: kInvalidArgument (a usage error).
Status validateRequest(const RenderRequest& request);

/// The lower-case extension of `path` with its dot (".tif"), or "" when it has none.
std::string extensionOf(const std::string& path);

/// An output raster: its size in pixels and the page → pixel transform.
struct OutputGeometry {
    uint32_t width = 0, height = 0;
    dl::Affine pageToDevice;
};

/// The output size and transform for `page`:
/// - width and height: the page fitted into width × height, aspect kept, centred;
/// - one of them: the other follows the page's aspect ratio (rounded, at least 1), then fit;
/// - dpi: as `mutool draw -r dpi` sizes it; neither size nor dpi: 72 dpi.
/// Errors: kInvalidArgument (empty page, conflicting or zero sizes), kLimitExceeded (more than
/// `maxOutputPixels` pixels).
Result<OutputGeometry>
computeOutputGeometry(const dl::Rect& page, std::optional<uint32_t> width,
                      std::optional<uint32_t> height, std::optional<float> dpi,
                      uint64_t maxOutputPixels = dl::Limits{}.maxOutputPixels);

} // namespace tessera::cli
