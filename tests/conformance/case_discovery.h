#pragma once
/// \file
/// Finding the conformance cases of a suite in the corpus (/work/shared/corpus, read-only).
///
/// Case ids are "<suite>/<path>": `resvg/shapes/rect/simple-case` for
/// resvg/tests/shapes/rect/simple-case.svg (expected: the .png beside it), and `pdfium/NAME` for
/// pdfium-pixel/pdf/NAME.pdf (expected: pixel/NAME_expected.pdf.0.png), and `pdfjs/NAME` for
/// pdfjs/pdfs/NAME.pdf (no expected image: judged by Ghostscript's and MuPDF's renders, see
/// reference_judging.h), and `pdf-differences/DIR/NAME` for pdf-differences/DIR/NAME.pdf (its
/// screenshots of correct and wrong renders are no pixel references: judged as pdfjs).

#include "tessera/dl/status.h"

#include <string>
#include <vector>

namespace tessera::conformance {

enum class Suite { kResvg, kPdfium, kPdfjs, kPdfDifferences };

/// "resvg", "pdfium", "pdfjs" or "pdf-differences".
Result<Suite> parseSuite(const std::string& name);
const char* suiteName(Suite suite);
/// Whether the suite's cases have no expected images and are judged by Ghostscript's and
/// MuPDF's renders where the two agree (pdfjs, pdf-differences).
bool judgedByReferences(Suite suite);

/// One document with its expected image.
struct ConformanceCase {
    std::string id;           ///< "<suite>/<path>", the key of tolerances and known failures
    std::string documentPath; ///< the SVG or PDF
    std::string expectedPath; ///< the expected PNG; empty when excluded, and for pdfjs
    /// Non-empty when the runner cannot run the case (e.g. the corpus lacks the document or its
    /// expected image): the case is reported as skipped with this reason.
    std::string excludedReason;
};

/// The cases of `suite` under `corpusDir` whose id, or id without the "<suite>/" prefix, matches
/// one of `includes` (shell globs; `*` also matches `/`), sorted by id. No includes = all cases.
/// Errors: kNotFound when the suite's folder is missing, or when an include pattern matches no
/// case at all (so that a typo cannot silently shrink a CI run).
Result<std::vector<ConformanceCase>> discoverCases(Suite suite, const std::string& corpusDir,
                                                   const std::vector<std::string>& includes);

/// "resvg/shapes/rect/x" → "resvg_shapes_rect_x": the case's file name stem in --out folders.
std::string caseFileStem(const std::string& id);

/// Reads include patterns from a file, one a line; blank lines and `#` comments are skipped.
/// Errors: kIo.
Result<std::vector<std::string>> readIncludeFile(const std::string& path);

} // namespace tessera::conformance
