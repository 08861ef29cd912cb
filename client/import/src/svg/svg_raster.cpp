#include "svg_raster.h"

#include "tessera/codec/load.h"
#include "tessera/dl/limits.h"

#include <exception>
#include <memory>
#include <string>

namespace tessera::import::svg {
namespace {

Result<dl::Image> decode(std::span<const uint8_t> bytes, const char* format,
                         const dl::Limits& limits) {
    auto codecs = codec::codecs();
    if (!codecs) return codecs.status();
    codec::ReadOptions options;
    options.unassociatedAlpha = true;
    std::string why;
    const std::unique_ptr<codec::ImageReader> in =
        (*codecs)->openMemory(format, bytes, options, why);
    if (!in)
        return Status(ErrorCode::kInvalidArgument,
                      std::string("not a readable ") + format + " file: " + why);
    const codec::ImageSpec& spec = in->spec();
    if (spec.width < 1 || spec.height < 1 || spec.channels < 1)
        return Status(ErrorCode::kInvalidArgument, "an image without pixels");
    const uint64_t w = uint64_t(spec.width), h = uint64_t(spec.height);
    if (w > limits.maxImageDimension || h > limits.maxImageDimension ||
        w * h > limits.maxImagePixels)
        return Status(ErrorCode::kLimitExceeded,
                      "image " + std::to_string(w) + "x" + std::to_string(h) +
                          " over the limits maxImageDimension / maxImagePixels");
    // Gray, gray + alpha, RGB or RGBA: read as four channels, alpha opaque where missing.
    const int n = spec.channels;
    std::vector<uint8_t> samples(size_t(w * h) * size_t(n));
    if (!in->readImage(codec::SampleType::kUInt8, samples.data()))
        return Status(ErrorCode::kInvalidArgument, "cannot decode: " + in->error());
    dl::Image image;
    image.width = uint32_t(w);
    image.height = uint32_t(h);
    image.space = dl::kDeviceRGB;
    image.hasAlpha = true;
    image.pixels.resize(size_t(w * h) * 4);
    for (size_t i = 0; i < size_t(w * h); ++i) {
        const uint8_t* s = samples.data() + i * size_t(n);
        uint8_t* d = image.pixels.data() + i * 4;
        const bool gray = n <= 2;
        d[0] = s[0];
        d[1] = gray ? s[0] : s[1];
        d[2] = gray ? s[0] : s[2];
        d[3] = n == 2 ? s[1] : n >= 4 ? s[3] : 255;
    }
    return image;
}

} // namespace

Result<dl::Image> decodeRaster(std::span<const uint8_t> bytes, const char* format,
                               const dl::Limits& limits) {
    try {
        return decode(bytes, format, limits);
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory, "out of memory decoding an image");
    } catch (const std::exception& e) {
        return Status(ErrorCode::kInternal, std::string("OpenImageIO failed: ") + e.what());
    }
}

} // namespace tessera::import::svg
