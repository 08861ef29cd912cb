#pragma once
/// \file
/// `tessera render`: load, optionally dump JSON, render in-process through the renderer seam,
/// write the image. The command-line parsing lives in command_line.h.

#include "tessera/cli/render_request.h"

#include <iosfwd>

namespace tessera::cli {

/// Runs a validated request. Prints importer warnings to `err` (one line each) and, on success,
/// `wrote OUTPUT (WxH, backend NAME, N ms)` to `out` (N: render time). Errors: those of
/// loadDocument(), computeOutputGeometry(), createRenderer(), Renderer::render() and
/// imageio::writeImage(); nothing is printed for them here.
Status runRender(const RenderRequest& request, std::ostream& out, std::ostream& err);

} // namespace tessera::cli
