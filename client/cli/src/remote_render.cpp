#include "tessera/cli/remote_render.h"

#include "tessera/client/connection.h"
#include "tessera/client/tile_assembler.h"

#include <ostream>

namespace tessera::cli {
namespace {

/// "[#####     ] 12/40 tiles" redrawn in place with a carriage return.
void drawProgress(std::ostream& out, uint32_t done, uint32_t total) {
    constexpr uint32_t kBarWidth = 30;
    const uint32_t filled = total == 0 ? kBarWidth : uint32_t(uint64_t(done) * kBarWidth / total);
    out << "\r[" << std::string(filled, '#') << std::string(kBarWidth - filled, ' ') << "] " << done
        << '/' << total << " tiles" << std::flush;
}

std::string joinNames(const std::vector<std::string>& names) {
    std::string joined;
    for (const std::string& name : names)
        joined += (joined.empty() ? "" : ",") + name;
    return joined.empty() ? "none" : joined;
}

/// Explains a refused or failed job in one line, keeping its code.
Status jobFailure(const client::JobResult& result) {
    std::string message = result.status.message();
    if (result.commandIndex != dl::kNone && message.find("command") == std::string::npos)
        message += " (command " + std::to_string(result.commandIndex) + ")";
    if (result.retryable) message += "; retryable";
    return {result.status.code(), "server: " + message};
}

} // namespace

Result<wire::JobParams> jobParamsFor(const RenderRequest& request, const dl::DisplayList& list,
                                     const std::vector<std::string>& spots) {
    auto geometry = computeOutputGeometry(list.page(), request.width, request.height, request.dpi);
    if (!geometry) return geometry.status();
    wire::JobParams params;
    if (request.width || request.height) {
        // Both sides, as computed here: the daemon fits the page into them with the same
        // fitPageTransform the local path uses.
        params.width = geometry->width;
        params.height = geometry->height;
    } else {
        params.dpi = request.dpi ? *request.dpi : 72.0f; // the daemon sizes it by rasterAtDpi
    }
    params.tileSize = request.tileSize;
    params.backend = request.backend;
    params.displaySpace = request.displaySpace;
    if (request.cmyk) {
        params.colorMode =
            request.depth == 16 ? wire::ColorMode::kNChannel16 : wire::ColorMode::kNChannel;
        params.spots = spots;
    }
    params.priority =
        request.batch ? wire::PriorityClass::kBatch : wire::PriorityClass::kInteractive;
    return params;
}

Result<RemoteRenderedPage> renderRemotely(const RenderRequest& request, const dl::DisplayList& list,
                                          const std::vector<std::string>& spots,
                                          uint32_t outputProfile, std::ostream* progress) {
    auto geometry = computeOutputGeometry(list.page(), request.width, request.height, request.dpi);
    if (!geometry) return geometry.status();
    auto params = jobParamsFor(request, list, spots);
    if (!params) return params.status();
    params->outputProfile = outputProfile;
    auto connection = client::Connection::connect(request.server, {request.token, "tessera-cli"});
    if (!connection) return connection.status();

    client::TileAssembler assembler =
        request.cmyk
            ? client::TileAssembler(geometry->width, geometry->height, spots, request.depth)
            : client::TileAssembler(geometry->width, geometry->height);
    Status pasteError;
    client::JobHandlers handlers;
    handlers.onTile = [&](const wire::TileView& tile) {
        if (Status pasted = assembler.paste(tile); !pasted && pasteError.isOk())
            pasteError = pasted;
    };
    handlers.onProgress = [&](uint32_t done, uint32_t total) {
        if (progress) drawProgress(*progress, done, total);
        return true;
    };
    auto result = (*connection)->submit(*params, list, std::move(handlers));
    if (progress) *progress << '\n';
    if (!result) return result.status();
    if (!result->status.isOk()) return jobFailure(*result);
    if (!pasteError.isOk())
        return Status(ErrorCode::kProtocol, "server sent " + pasteError.message());
    if (assembler.pixelsCovered() != uint64_t(geometry->width) * geometry->height)
        return Status(ErrorCode::kProtocol,
                      "server's tiles cover " + std::to_string(assembler.pixelsCovered()) + " of " +
                          std::to_string(uint64_t(geometry->width) * geometry->height) + " pixels");
    return RemoteRenderedPage{assembler.takeImage(), assembler.takeNChannelImage(),
                              joinNames(result->backendsUsed), result->totalMs};
}

} // namespace tessera::cli
