#pragma once
/// \file
/// `tessera render --color cmyk`: the NChannel result written as the request asks — a CMYK +
/// spots TIFF, a PAM, an sRGB proof PNG, and/or one separation TIFF per ink.

#include "tessera/cli/render_request.h"
#include "tessera/render/render_target.h"

#include <memory>
#include <string>
#include <vector>

namespace tessera::cli {

/// The spot channels of `request` for `list`: --spots as given, or for --spots all every spot
/// the document uses (render::collectSpots). Errors: kInvalidArgument for an empty, repeated or
/// process-ink name, kLimitExceeded over render::kMaxTargetSpots.
Result<std::vector<std::string>> resolveSpots(const RenderRequest& request,
                                              const dl::DisplayList& list);

/// The bytes of --profile, or null for the default profile. Errors: kIo naming the file.
Result<std::shared_ptr<const std::vector<uint8_t>>> loadOutputProfile(const RenderRequest& request);

/// Writes `image` to request.output (.tif, .pam, or .png as an sRGB proof through `profile`)
/// and to request.separations when set. Returns the files written, for the summary line.
Result<std::vector<std::string>>
writeNChannelOutputs(const RenderRequest& request, const dl::DisplayList& list,
                     const render::NChannelImage& image,
                     const std::shared_ptr<const std::vector<uint8_t>>& profile);

} // namespace tessera::cli
