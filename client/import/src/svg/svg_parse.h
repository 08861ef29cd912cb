#pragma once
/// \file
/// SVG text (or gzip-compressed .svgz) to the document tree, through libxml2: no network, no
/// external entities or DTDs loaded, internal entities expanded under libxml2's amplification
/// checks, and the SVG front end's limits (file size, element count, nesting depth) checked while
/// the tree is built.

#include "svg_dom.h"
#include "tessera/dl/status.h"
#include "tessera/import/importer.h"

#include <cstdint>
#include <span>

namespace tessera::import::svg {

/// Parses `bytes` into a Document. Errors: kLimitExceeded (a limit of `limits`, named),
/// kParse (not well-formed XML, or the root is not an SVG-namespace <svg>).
[[nodiscard]] Result<Document> parseDocument(std::span<const uint8_t> bytes,
                                             const SvgLimits& limits);

} // namespace tessera::import::svg
