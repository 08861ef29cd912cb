// RGBA image files through the codec module (tessera/codec/codec.h: OpenImageIO, loaded on
// first use). OIIO keeps pixels associated (premultiplied) in memory and converts to a file's
// straight alpha itself, with float rounding; for PNG we convert ourselves with exact 8-bit
// rounding (alpha.h) and tell OIIO the data is already unassociated. OIIO may throw
// (std::bad_alloc, fmt errors): every entry point catches, so no exception leaves this module.

#include "tessera/imageio/image_io.h"

#include "tessera/codec/load.h"
#include "tessera/imageio/alpha.h"

#include <algorithm>
#include <filesystem>
#include <new>
#include <system_error>
#include <vector>

namespace tessera::imageio {
namespace {

namespace fs = std::filesystem;
using codec::ImageSpec;
using codec::ImageWriter;
using codec::SampleType;

/// Readers refuse images over this many pixels (4 GiB of RGBA8) before allocating.
constexpr uint64_t kMaxReadPixels = 1ull << 30;

Status ioError(const std::string& what, const std::string& path, const std::string& detail) {
    std::string message = what + " '" + path + "'";
    if (!detail.empty()) message += ": " + detail;
    return {ErrorCode::kIo, std::move(message)};
}

/// RGB8 of a premultiplied image composited over opaque white, for formats without alpha
/// (JPEG, ...): the page as a viewer shows it. Over white, result = c + (255 − a).
std::vector<uint8_t> flattenOverWhite(const render::RgbaImage& image) {
    const uint64_t count = uint64_t(image.width()) * image.height();
    std::vector<uint8_t> rgb(count * 3);
    const uint8_t* src = image.data();
    for (uint64_t i = 0; i < count; ++i, src += 4)
        for (int k = 0; k < 3; ++k)
            rgb[i * 3 + k] = uint8_t(std::min(255, src[k] + (255 - src[3])));
    return rgb;
}

/// The spec and pixels `out` gets for `image`: straight RGBA for PNG (exact 8-bit rounding, see
/// the file comment), RGB over white for formats without alpha, else premultiplied as is.
struct EncodedPixels {
    ImageSpec spec;
    std::vector<uint8_t> converted; ///< empty: write the image's own pixels
};

EncodedPixels pixelsFor(const ImageWriter& out, const render::RgbaImage& image) {
    const bool hasAlpha = out.supportsAlpha();
    const bool straight = hasAlpha && out.formatName() == "png";
    EncodedPixels encoded;
    encoded.spec.width = int(image.width());
    encoded.spec.height = int(image.height());
    encoded.spec.channels = hasAlpha ? 4 : 3;
    encoded.spec.alphaChannel = hasAlpha ? 3 : -1;
    if (!hasAlpha) {
        encoded.converted = flattenOverWhite(image);
    } else if (straight) {
        encoded.converted.assign(image.data(), image.data() + image.sizeBytes());
        unpremultiplyPixels(encoded.converted.data(), uint64_t(image.width()) * image.height());
        encoded.spec.set("oiio:UnassociatedAlpha", 1);
    }
    return encoded;
}

/// A writer of `path` (in memory: of the format its extension names), or its error.
Result<std::unique_ptr<ImageWriter>> createWriter(const std::string& path, bool inMemory) {
    auto codecs = codec::codecs();
    if (!codecs) return codecs.status();
    std::string why;
    std::unique_ptr<ImageWriter> out = (*codecs)->create(path, inMemory, why);
    if (!out) return ioError("no image writer for", path, why);
    return out;
}

/// Opens `out` (made for `path`), writes `image` and closes it.
Status writeThrough(ImageWriter& out, const std::string& path, const render::RgbaImage& image) {
    const EncodedPixels encoded = pixelsFor(out, image);
    const void* data = encoded.converted.empty() ? static_cast<const void*>(image.data())
                                                 : encoded.converted.data();
    if (!out.open(encoded.spec)) return ioError("cannot open for writing", path, out.error());
    const bool written = out.writeImage(SampleType::kUInt8, data);
    const bool closed = out.close();
    if (!written || !closed) return ioError("cannot write", path, out.error());
    return Status::ok();
}

Status writeWithOiio(const std::string& path, const render::RgbaImage& image) {
    auto out = createWriter(path, false);
    if (!out) return out.status();
    return writeThrough(**out, path, image);
}

Result<std::vector<uint8_t>> encodePngWithOiio(const render::RgbaImage& image) {
    const std::string name = "memory.png"; // picks the PNG writer; nothing is written to disk
    auto out = createWriter(name, true);
    if (!out) return out.status();
    TESSERA_RETURN_IF_ERROR(writeThrough(**out, name, image));
    return (*out)->takeBytes();
}

/// Index of the alpha channel of a file, or -1.
int alphaChannelOf(const ImageSpec& spec) {
    if (spec.alphaChannel >= 0) return spec.alphaChannel;
    if (spec.channels == 2 || spec.channels == 4) return spec.channels - 1;
    return -1;
}

/// Maps a file's channels (gray, gray + alpha, RGB, RGBA, more) onto RGBA8.
void expandToRgba(const std::vector<uint8_t>& src, const ImageSpec& spec, render::RgbaImage& dst) {
    const int n = spec.channels, alpha = alphaChannelOf(spec);
    const bool gray = n < 3 || (alpha >= 0 && alpha < 3);
    const uint64_t count = uint64_t(dst.width()) * dst.height();
    uint8_t* out = dst.data();
    for (uint64_t i = 0; i < count; ++i, out += 4) {
        const uint8_t* px = &src[i * uint64_t(n)];
        out[0] = px[0];
        out[1] = gray ? px[0] : px[1];
        out[2] = gray ? px[0] : px[2];
        out[3] = alpha >= 0 ? px[alpha] : 255;
    }
}

Result<render::RgbaImage> readWithOiio(const std::string& path) {
    auto codecs = codec::codecs();
    if (!codecs) return codecs.status();
    codec::ReadOptions options;
    options.unassociatedAlpha = true; // leave straight files straight: see above
    std::string why;
    const std::unique_ptr<codec::ImageReader> in = (*codecs)->openFile(path, options, why);
    if (!in) return ioError("cannot read image", path, why);
    const ImageSpec& spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.channels <= 0 || spec.depth > 1)
        return ioError("unsupported image layout in", path, "");
    if (uint64_t(spec.width) * uint64_t(spec.height) > kMaxReadPixels)
        return Status(ErrorCode::kLimitExceeded, "image '" + path + "' is over 2^30 pixels");
    std::vector<uint8_t> raw(uint64_t(spec.width) * spec.height * spec.channels);
    if (!in->readImage(SampleType::kUInt8, raw.data()))
        return ioError("cannot decode", path, in->error());
    render::RgbaImage image(uint32_t(spec.width), uint32_t(spec.height));
    expandToRgba(raw, spec, image);
    if (alphaChannelOf(spec) >= 0 && spec.intAttribute("oiio:UnassociatedAlpha", 0) != 0)
        premultiplyPixels(image.data(), uint64_t(spec.width) * spec.height);
    return image;
}

} // namespace

Status writeImage(const std::string& path, const render::RgbaImage& premultiplied) {
    if (premultiplied.width() == 0 || premultiplied.height() == 0)
        return {ErrorCode::kIo, "cannot write an empty image to '" + path + "'"};
    try {
        return writeWithOiio(path, premultiplied);
    } catch (const std::bad_alloc&) {
        return {ErrorCode::kOutOfMemory, "out of memory writing '" + path + "'"};
    } catch (const std::exception& e) {
        return ioError("cannot write", path, e.what());
    }
}

Result<std::vector<uint8_t>> encodePng(const render::RgbaImage& premultiplied) {
    if (premultiplied.width() == 0 || premultiplied.height() == 0)
        return Status(ErrorCode::kIo, "cannot encode an empty image as PNG");
    try {
        return encodePngWithOiio(premultiplied);
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory, "out of memory encoding a PNG");
    } catch (const std::exception& e) {
        return ioError("cannot encode", "PNG", e.what());
    }
}

Result<render::RgbaImage> readImage(const std::string& path) {
    std::error_code ec;
    if (!fs::exists(path, ec)) return Status(ErrorCode::kNotFound, "no such file '" + path + "'");
    try {
        return readWithOiio(path);
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory, "out of memory reading '" + path + "'");
    } catch (const std::exception& e) {
        return ioError("cannot read image", path, e.what());
    }
}

} // namespace tessera::imageio
