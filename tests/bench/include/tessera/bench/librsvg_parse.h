#pragma once
/// \file
/// librsvg's parse of an SVG file, the peer of Tessera's import in `tessera-bench --import-only
/// --engine librsvg` (issue #7: import speed against librsvg).

#include "tessera/dl/status.h"

#include <string>

namespace tessera::bench {

/// Loads `path` with rsvg_handle_new_from_file (which parses the whole document into
/// librsvg's tree) and frees it. Errors: kParse (librsvg's message), kUnsupported when the
/// build has no librsvg (librsvg2-dev).
Status parseWithLibrsvg(const std::string& path);

} // namespace tessera::bench
