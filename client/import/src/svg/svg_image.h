#pragma once
/// \file
/// The bytes an SVG <image> refers to: a data: URL (base64 or percent-encoded) or, only when the
/// document came from a file, a file relative to that document. Never the network.

#include "svg_dom.h"
#include "tessera/dl/status.h"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace tessera::import::svg {

/// What an image reference holds.
struct ImageData {
    std::vector<uint8_t> bytes;
    std::string mediaType; ///< from a data URL ("image/png"), else empty
    std::string directory; ///< a file's directory (for the references of an SVG image), else empty
};

/// Loads the bytes of `href`. Errors: kUnsupported (a remote URL or a file reference while
/// `baseDirectory` is empty), kIo (the file cannot be read), kInvalidArgument (bad base64),
/// kLimitExceeded (over `maxBytes`).
[[nodiscard]] Result<ImageData> loadImageData(std::string_view href,
                                              const std::string& baseDirectory, uint64_t maxBytes);

enum class ImageKind : uint8_t { kUnknown, kPng, kJpeg, kGif, kWebp, kSvg, kSvgz };

/// The kind of image file `bytes` hold, by their signature (SVG by its text).
ImageKind sniffImage(const std::vector<uint8_t>& bytes);

} // namespace tessera::import::svg
