#pragma once
/// \file
/// Private to render_common: where an image's samples come from (raw bytes, a file), before the
/// Decode array and the soft mask (image_decode.cpp applies those).

#include "tessera/dl/image_format.h"
#include "tessera/dl/status.h"
#include "tessera/dl/types.h"

#include <cstdint>
#include <memory>

namespace tessera::render::detail {

/// Rows of normalized samples: per pixel `channels` values in [0, 1] (the color components,
/// then straight alpha if the image has it).
class SampleSource {
  public:
    virtual ~SampleSource() = default;
    /// Writes rows [y0, y0 + count) to `out`, count × width × channels floats.
    /// Precondition: in range. Errors: kInvalidArgument for a file that fails to decode.
    [[nodiscard]] virtual Status read(uint32_t y0, uint32_t count, float* out) = 0;
};

/// Raw samples of `image` (validated), `channels` per pixel. Borrows image.pixels.
std::unique_ptr<SampleSource> openRawSamples(const dl::Image& image, uint32_t channels);

/// The file in image.pixels, whose header said `header`. Borrows image.pixels.
/// Errors: kInvalidArgument when it does not open. Never throws.
Result<std::unique_ptr<SampleSource>> openImageFile(const dl::Image& image,
                                                    const dl::EncodedImageHeader& header);

/// A CMYK (or YCCK) JPEG through libjpeg, for OpenImageIO 2.4 gives only RGB for it
/// (cmyk_jpeg_source.cpp). Borrows `bytes`.
Result<std::unique_ptr<SampleSource>> openCmykJpeg(std::span<const uint8_t> bytes, uint32_t width,
                                                   uint32_t height);

} // namespace tessera::render::detail
