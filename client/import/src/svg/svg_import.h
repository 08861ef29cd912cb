#pragma once
/// \file
/// Tessera's SVG front end: SVG (or .svgz) bytes → display list, through libxml2, the CSS
/// cascade and the converter. importer.cpp sends SVG input here.

#include "tessera/import/importer.h"

#include <span>
#include <string>

namespace tessera::import::svg {

/// Imports an SVG document. `baseDirectory`: the directory of the file it came from, against
/// which relative image references resolve; empty (documents from memory, e.g. a server's)
/// allows no file access. Errors: kParse, kLimitExceeded (naming the limit), kNotFound (a
/// page other than 0), and the display list validator's.
[[nodiscard]] Result<ImportResult> importSvg(std::span<const uint8_t> bytes,
                                             const std::string& baseDirectory,
                                             const ImportOptions& options);

} // namespace tessera::import::svg
