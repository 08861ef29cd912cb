#pragma once
/// \file
/// Document import: opens a document with MuPDF and translates one page, through MuPDF's device
/// interface, into a validated display list.
///
/// Page space is MuPDF's: the page rectangle from fz_bound_page, in points (1/72 inch), y down,
/// origin top-left (already flipped from PDF's y-up user space). Command transforms are the
/// current transformation matrices MuPDF reports for that space.
///
/// Thread-safety: every call creates and destroys its own MuPDF context, so calls may run
/// concurrently from several threads. No MuPDF error (longjmp) or C++ exception escapes.

#include "tessera/dl/display_list.h"
#include "tessera/dl/limits.h"
#include "tessera/dl/status.h"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace tessera::import {

/// Limits of the SVG front end, each checked while the document is read or converted; going
/// over one is kLimitExceeded naming it. The display list's own limits apply after them.
struct SvgLimits {
    uint64_t maxFileBytes = 64ull << 20; ///< the file, and a .svgz once inflated
    uint32_t maxElements = 1'000'000;    ///< elements in the document
    uint32_t maxNestingDepth = 256;      ///< element nesting in the file
    /// Elements drawn through <use>, patterns, markers and masks together: bounds what a chain
    /// of references multiplies (billion-laughs style documents). The elements that finding
    /// bounding boxes visits (objectBoundingBox clips and masks, context paints) have a budget
    /// of the same size, counted apart.
    uint32_t maxUseExpansions = 1'000'000;
    uint32_t maxReferenceDepth = 32; ///< use → use → … and paint/clip/mask references, nested
    /// Elements nested while drawing, through references included (each reference restarts
    /// the file's nesting): bounds the converter's recursion, and so its stack.
    uint32_t maxDrawDepth = 1024;
};

/// What to import and under which limits.
struct ImportOptions {
    uint32_t page = 0; ///< 0-based page index
    dl::Limits limits; ///< applied by the final validate (and checked early while translating)
    SvgLimits svg;     ///< SVG input only
    /// SVG input: read SVG with MuPDF's reader instead of Tessera's own front end (which draws
    /// gradients, clip paths, masks, patterns and blend modes that MuPDF's drops).
    bool svgThroughMupdf = false;
};

/// A construct the display list can express but the importer did not translate, with a count
/// of how often it was met (e.g. "type3 glyph in clip text").
struct ImportWarning {
    std::string construct;
    uint32_t count = 0;
};

/// One imported page.
struct ImportResult {
    dl::DisplayList list;                ///< page = the MuPDF page bounds
    std::vector<ImportWarning> warnings; ///< sorted by construct name
    uint32_t pageCount = 0;              ///< pages in the document
};

/// Opens `path` (PDF, SVG, XPS, EPUB, CBZ, images: whatever MuPDF opens, chosen by extension,
/// or by content when the extension names no handler) and converts page `options.page`.
/// Errors: kIo (cannot open/read), kParse (MuPDF failed to parse, or unknown type), kNotFound
/// (page out of range), kOutOfMemory, kLimitExceeded/kInvalidArgument from validation.
[[nodiscard]] Result<ImportResult> importDocument(const std::string& path,
                                                  const ImportOptions& options = {});

/// Same from memory; `magic` is a file name, extension or MIME type MuPDF uses to pick the
/// handler ("x.pdf", "svg", "application/pdf"); when it names none, the content decides.
/// `bytes` is only read during the call.
[[nodiscard]] Result<ImportResult> importDocumentFromMemory(std::span<const uint8_t> bytes,
                                                            const std::string& magic,
                                                            const ImportOptions& options = {});

} // namespace tessera::import
