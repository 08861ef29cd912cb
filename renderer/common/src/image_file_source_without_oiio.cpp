// openImageFile in a build without OpenImageIO (TESSERA_DEVICE_CHECK): CMYK JPEGs still decode
// through libjpeg; other encoded images are kUnsupported (the validator already refuses them).
#include "image_sample_source.h"

namespace tessera::render::detail {

Result<std::unique_ptr<SampleSource>> openImageFile(const dl::Image& image,
                                                    const dl::EncodedImageHeader& header) {
    if (header.cmykJpeg) return openCmykJpeg(image.pixels, header.width, header.height);
    return Status(ErrorCode::kUnsupported,
                  "encoded (PNG, JPEG, TIFF) images are not decoded by this build (built "
                  "without OpenImageIO: TESSERA_DEVICE_CHECK)");
}

} // namespace tessera::render::detail
