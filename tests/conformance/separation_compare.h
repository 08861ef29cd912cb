#pragma once
/// \file
/// The pure parts of `tessera-separations` (CMYK + spot separations against Ghostscript's
/// tiffsep): the case list, the names of the inks gs wrote, and the plane-by-plane comparison.
/// Everything here is deterministic and touches no process; separation_run.h runs gs and the
/// renderer.

#include "tessera/dl/status.h"
#include "tessera/imageio/nchannel_io.h"
#include "tessera/render/render_target.h"

#include <cstdint>
#include <string>
#include <vector>

namespace tessera::conformance {

/// One row of separation_cases.tsv: a document page rendered by both gs and Tessera.
struct SeparationCase {
    std::string id;       ///< "<corpus folder>/<name>", e.g. "pdfjs/devicen": the known-failure key
    std::string document; ///< relative to the corpus: "pdfjs/pdfs/devicen.pdf"
    uint32_t page = 1;    ///< 1-based
    std::string note;     ///< what the file exercises (FEATURES.tsv's column, or a description)
};

/// Parses rows `case_id  document  page  note` (runs of tabs or spaces between fields, the note
/// takes the rest of the line; `#` lines and blank lines are skipped). Errors: kParse (missing
/// field, page not a positive number, a duplicate id), with origin:line.
Result<std::vector<SeparationCase>> parseSeparationCases(const std::string& text,
                                                         const std::string& origin);
/// parseSeparationCases() of a file. Errors: kIo, kParse.
Result<std::vector<SeparationCase>> loadSeparationCases(const std::string& path);

/// The documents (relative to the corpus) the case list is meant to hold: every `.pdf` in
/// `ghostscript-examples/`, then every file that `pdfjs/FEATURES.tsv` (columns name, size, pages,
/// features) tags Separation, DeviceN or DeviceCMYK and that exists in `pdfjs/pdfs/`, each once,
/// each group sorted. Lets a test check that separation_cases.tsv stays the set the issue asks
/// for. Errors: kNotFound (no such folder or FEATURES.tsv).
Result<std::vector<std::string>> expectedSeparationDocuments(const std::string& corpusDir);

/// Undoes imageio::separationFileName()'s %XX escaping of an ink name. Errors: kParse for a '%'
/// not followed by two hex digits.
Result<std::string> unescapeInkName(const std::string& escaped);

/// The inks gs wrote as `<dir>/<stem>(<ink>).tif`, names unescaped and checked to map back to the
/// same file through imageio::separationFileName(). Sorted by name. The composite `<stem>.tif` is
/// not an ink. Errors: kIo (unreadable folder), kParse (a name that does not map back).
Result<std::vector<std::string>> listSeparationInks(const std::string& dir,
                                                    const std::string& stem);

/// The spot names in the order gs lists them with -dPrintSpotCMYK: lines
/// `%%SeparationColor: "NAME" 100% ink = C M Y K CMYK` of its stderr, in order, each once.
std::vector<std::string> spotOrderFromGsLog(const std::string& log);

/// The spots of `inks` (process inks removed), in `order` first, then the rest by name.
std::vector<std::string> orderSpots(const std::vector<std::string>& inks,
                                    const std::vector<std::string>& order);

/// The top-left width × height of an image (the common area when rasterAtDpi and gs size a page
/// differently by a pixel: both put the page's top-left corner at pixel (0, 0)). Preconditions:
/// width and height within the image's.
render::NChannelImage cropTopLeft(const render::NChannelImage& image, uint32_t width,
                                  uint32_t height);
imageio::GrayPlane cropTopLeft(const imageio::GrayPlane& plane, uint32_t width, uint32_t height);
render::RgbaImage cropTopLeft(const render::RgbaImage& image, uint32_t width, uint32_t height);

/// What the issue asks of a plane (all deltas in 1/255 units).
struct PlaneTarget {
    double maxMeanAbs = 2.0; ///< mean |Δ| over the whole plane
    uint32_t overDelta = 32; ///< a pixel "differs" when |Δ| > this
    /// A pixel is an edge pixel when its 3×3 neighbourhood in the gs plane spans more than this
    /// (max − min). 8 rather than 0: a smooth shading at 72 dpi steps by a level or two from
    /// pixel to pixel, and its pixels are interior, so that a wrong shading color is caught.
    uint32_t edgeStep = 8;
    /// "Differences confined to edges": at most this share of the plane's pixels (%) may be
    /// interior pixels with |Δ| > overDelta.
    double maxInteriorOverPercent = 0.05;
};

/// One ink plane: Tessera's premultiplied ink vs 1 − gs's stored value.
struct PlaneStats {
    std::string ink;
    uint64_t pixels = 0;
    double meanAbs = 0;         ///< mean |Δ| × 255
    uint32_t maxDelta = 0;      ///< largest |Δ| × 255, rounded
    uint64_t pixelsOver = 0;    ///< |Δ| > overDelta
    uint64_t edgePixels = 0;    ///< pixels the target's edge rule calls edges
    double interiorMeanAbs = 0; ///< mean |Δ| × 255 over the other pixels
    uint64_t interiorOver = 0;  ///< interior pixels with |Δ| > overDelta
    double tesseraInk = 0;      ///< mean Tessera ink × 255 (how much the plane carries)
    double gsInk = 0;           ///< mean gs ink × 255

    double percentOver() const { return pixels ? 100.0 * double(pixelsOver) / double(pixels) : 0; }
    double percentInteriorOver() const {
        return pixels ? 100.0 * double(interiorOver) / double(pixels) : 0;
    }
};

/// Compares channel `channel` of `tessera` with the gs separation `gs` (stored values, 1 = no
/// ink). Precondition: equal sizes, channel < tessera.inks().
PlaneStats comparePlane(const render::NChannelImage& tessera, uint32_t channel,
                        const imageio::GrayPlane& gs, const PlaneTarget& target);

/// A picture of one plane's comparison for a person (tessera-separations --keep): three panels
/// side by side, gs's ink, Tessera's ink (both as gray, white = no ink) and the difference (red:
/// interior pixel with |Δ| > overDelta, orange: edge pixel with |Δ| > overDelta, light gray:
/// gs's ink where they agree). Same preconditions as comparePlane().
render::RgbaImage planeDiffImage(const render::NChannelImage& tessera, uint32_t channel,
                                 const imageio::GrayPlane& gs, const PlaneTarget& target);

/// True when the plane meets the target: mean |Δ| <= maxMeanAbs and interior pixels over
/// overDelta <= maxInteriorOverPercent of the plane.
bool meetsTarget(const PlaneStats& plane, const PlaneTarget& target);

/// "Cyan 0.41 (interior 0.02), 0.3% > 32 (0.00% interior)" — one plane for a report line.
std::string describePlane(const PlaneStats& plane, const PlaneTarget& target);

} // namespace tessera::conformance
