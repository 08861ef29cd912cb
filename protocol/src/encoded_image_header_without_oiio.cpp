// readEncodedImageHeader in a build without OpenImageIO (TESSERA_DEVICE_CHECK, the GPU device
// check's bundle): encoded images are not read, and say so.
#include "tessera/dl/image_format.h"

namespace tessera::dl {

Result<EncodedImageHeader> readEncodedImageHeader(ImageEncoding, std::span<const uint8_t>) {
    return Status(ErrorCode::kUnsupported,
                  "encoded (PNG, JPEG, TIFF) images are not read by this build (built without "
                  "OpenImageIO: TESSERA_DEVICE_CHECK)");
}

} // namespace tessera::dl
