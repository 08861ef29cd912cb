#pragma once
// Private to client/imageio: what the NChannel writers share (limits check, sample access,
// error messages).

#include "tessera/imageio/nchannel_io.h"

#include <cstring>
#include <string>

namespace tessera::imageio::detail {

/// "what 'path': detail" as a kIo Status.
Status nchannelIoError(const std::string& what, const std::string& path, const std::string& detail);

/// Checks `image` against the writers' limits (empty, kMaxNChannelSide, kMaxNChannelInks).
Status checkNChannelImage(const render::NChannelImage& image, const std::string& path);

/// The text of errno value `error`, thread-safe (std::strerror is not).
std::string errnoText(int error);

/// Sample `index` (pixel × channels + channel) of an NChannel buffer of T (uint8_t or uint16_t,
/// native-endian); memcpy keeps the 16-bit read free of aliasing and alignment assumptions.
template <typename T> inline T loadSample(const uint8_t* data, size_t index) {
    T value;
    std::memcpy(&value, data + index * sizeof(T), sizeof(T));
    return value;
}

/// The resolution written into files: the image's, or 72 dpi when unknown (Ghostscript's
/// default, so viewers size an unknown page as gs's separations).
inline float resolutionOf(const render::NChannelImage& image) {
    return image.resolution() > 0 ? image.resolution() : 72.0f;
}

} // namespace tessera::imageio::detail
