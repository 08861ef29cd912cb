#pragma once
/// \file
/// `tessera render --server`: the same page rendered by a tesserad, tile by tile, assembled
/// into the image the local path would have written.

#include "tessera/cli/render_request.h"
#include "tessera/render/render_target.h"
#include "tessera/wire/job_params.h"

#include <iosfwd>
#include <string>

namespace tessera::cli {

/// A page rendered remotely.
struct RemoteRenderedPage {
    render::RgbaImage image;        ///< RGB jobs
    render::NChannelImage nchannel; ///< --color cmyk jobs
    std::string backendNames;       ///< the tiles' backends, comma-separated ("cpu", "cpu,gpu")
    double milliseconds = 0;        ///< submit → JobDone
};

/// Job parameters equivalent to the request's local options for `list`'s page: an explicit
/// size is sent fitted exactly as computeOutputGeometry() fits it, a dpi (or none: 72) as dpi,
/// so the daemon uses the same page → pixel transform. Errors: computeOutputGeometry()'s.
/// `spots` are the NChannel job's spot channels (resolveSpots()), sent as an explicit list.
Result<wire::JobParams> jobParamsFor(const RenderRequest& request, const dl::DisplayList& list,
                                     const std::vector<std::string>& spots = {});

/// Submits `list` to `request.server` and assembles the tiles. With `progress` non-null, a
/// progress bar is drawn on it (the caller passes stderr only when it is a terminal).
/// Errors: Connection::connect()'s (kIo, kUnauthenticated, kProtocol), the job's refusal or
/// failure status (kBusy, validation codes naming the command, kUnavailable when draining),
/// kProtocol when the tiles do not cover the output exactly.
/// `outputProfile`: the index of `list`'s ICC profile that NChannel output converts into, or
/// dl::kNone for the daemon's default.
Result<RemoteRenderedPage> renderRemotely(const RenderRequest& request, const dl::DisplayList& list,
                                          const std::vector<std::string>& spots,
                                          uint32_t outputProfile, std::ostream* progress);

} // namespace tessera::cli
