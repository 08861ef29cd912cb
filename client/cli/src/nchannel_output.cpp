#include "tessera/cli/nchannel_output.h"

#include "tessera/imageio/image_io.h"
#include "tessera/imageio/nchannel_io.h"
#include "tessera/render/color_manager.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <future>
#include <iterator>
#include <set>
#include <system_error>

namespace tessera::cli {
namespace {

Status usage(std::string message) { return {ErrorCode::kInvalidArgument, std::move(message)}; }

/// The profile embedded in a TIFF: --profile's bytes, else the default CMYK profile's.
std::vector<uint8_t> embeddedProfile(const std::shared_ptr<const std::vector<uint8_t>>& profile) {
    if (profile) return *profile;
    std::ifstream in(render::defaultCmykProfilePath(), std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

} // namespace

Result<std::vector<std::string>> resolveSpots(const RenderRequest& request,
                                              const dl::DisplayList& list) {
    std::vector<std::string> spots = request.allSpots ? render::collectSpots(list) : request.spots;
    if (spots.size() > render::kMaxTargetSpots)
        return Status(ErrorCode::kLimitExceeded,
                      std::to_string(spots.size()) + " spots" +
                          (request.allSpots ? " used by the document" : "") + " exceed the " +
                          std::to_string(render::kMaxTargetSpots) + " an output can hold");
    std::set<std::string> seen;
    for (const std::string& spot : spots) {
        if (spot.empty()) return usage("--spots: a name is empty");
        if (!seen.insert(spot).second) return usage("--spots: '" + spot + "' is given twice");
        for (const char* process : render::kProcessInkNames)
            if (spot == process)
                return usage("--spots: '" + spot + "' is a process ink, always in the output");
    }
    return spots;
}

Result<std::shared_ptr<const std::vector<uint8_t>>>
loadOutputProfile(const RenderRequest& request) {
    if (request.profile.empty()) return std::shared_ptr<const std::vector<uint8_t>>();
    std::ifstream in(request.profile, std::ios::binary);
    if (!in) return Status(ErrorCode::kIo, "cannot read --profile " + request.profile);
    auto bytes = std::make_shared<std::vector<uint8_t>>(std::istreambuf_iterator<char>(in),
                                                        std::istreambuf_iterator<char>());
    if (bytes->empty()) return Status(ErrorCode::kIo, "--profile " + request.profile + " is empty");
    return std::shared_ptr<const std::vector<uint8_t>>(std::move(bytes));
}

Result<std::vector<std::string>>
writeNChannelOutputs(const RenderRequest& request, const dl::DisplayList& list,
                     const render::NChannelImage& image,
                     const std::shared_ptr<const std::vector<uint8_t>>& profile) {
    std::vector<std::string> written;
    std::function<Status()> writeOutput;
    if (!request.output.empty()) {
        const std::string ext = extensionOf(request.output);
        if (ext == ".png")
            writeOutput = [&] {
                auto proof = render::proofImage(list, image, profile);
                if (!proof) return proof.status();
                return imageio::writeImage(request.output, *proof);
            };
        else if (ext == ".pam")
            writeOutput = [&] { return imageio::writeNChannelPam(request.output, image); };
        else if (ext == ".tif" || ext == ".tiff")
            writeOutput = [&] {
                return imageio::writeNChannelTiff(request.output, image, embeddedProfile(profile));
            };
        else
            return usage("--color cmyk writes .tif, .pam or .png, not '" + request.output + "'");
        written.push_back(request.output);
    }
    if (request.separations.empty()) {
        if (writeOutput) TESSERA_RETURN_IF_ERROR(writeOutput());
        return written;
    }
    // The output file and the plates at once: each is its own compressor (a print page's CMYK
    // TIFF is as much LZW as its four plates together), so neither waits for the other.
    std::future<Status> output;
    if (writeOutput) {
        try {
            output = std::async(std::launch::async, writeOutput);
        } catch (const std::system_error&) {
            TESSERA_RETURN_IF_ERROR(writeOutput()); // no thread to spare: one after the other
        }
    }
    const Status plates = imageio::writeSeparations(request.separations, image);
    if (output.valid()) TESSERA_RETURN_IF_ERROR(output.get());
    TESSERA_RETURN_IF_ERROR(plates);
    written.push_back(request.separations + "(…).tif × " + std::to_string(image.inks()));
    return written;
}

} // namespace tessera::cli
