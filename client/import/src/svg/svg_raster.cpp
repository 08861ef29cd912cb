#include "svg_raster.h"

#include "tessera/dl/limits.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <exception>
#include <memory>
#include <string>

namespace tessera::import::svg {
namespace {

Result<dl::Image> decode(std::span<const uint8_t> bytes, const char* format,
                         const dl::Limits& limits) {
    OIIO::Filesystem::IOMemReader reader(const_cast<uint8_t*>(bytes.data()), bytes.size());
    OIIO::Filesystem::IOProxy* proxy = &reader;
    OIIO::ImageSpec config;
    config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
    config.attribute("oiio:UnassociatedAlpha", 1);
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::create(format, false, &config);
    if (!in) return Status(ErrorCode::kInvalidArgument, std::string("no ") + format + " reader");
    OIIO::ImageSpec spec;
    if (!in->open(std::string("memory.") + format, spec, config))
        return Status(ErrorCode::kInvalidArgument,
                      std::string("not a readable ") + format + " file: " + in->geterror());
    if (spec.width < 1 || spec.height < 1 || spec.nchannels < 1)
        return Status(ErrorCode::kInvalidArgument, "an image without pixels");
    const uint64_t w = uint64_t(spec.width), h = uint64_t(spec.height);
    if (w > limits.maxImageDimension || h > limits.maxImageDimension ||
        w * h > limits.maxImagePixels)
        return Status(ErrorCode::kLimitExceeded,
                      "image " + std::to_string(w) + "x" + std::to_string(h) +
                          " over the limits maxImageDimension / maxImagePixels");
    // Gray, gray + alpha, RGB or RGBA: read as four channels, alpha opaque where missing.
    const int n = spec.nchannels;
    std::vector<uint8_t> samples(size_t(w * h) * size_t(n));
    if (!in->read_image(0, 0, 0, n, OIIO::TypeDesc::UINT8, samples.data()))
        return Status(ErrorCode::kInvalidArgument, "cannot decode: " + in->geterror());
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
