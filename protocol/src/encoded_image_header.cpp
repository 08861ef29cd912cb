// readEncodedImageHeader (image_format.h): OpenImageIO's ImageInput::open on the bytes in
// memory, then its ImageSpec. open() parses headers only (png_read_info, jpeg_read_header, the
// first TIFF directory); no pixel is decoded.
#include "tessera/dl/image_format.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <exception>
#include <memory>
#include <string>

namespace tessera::dl {
namespace {

const char* formatName(ImageEncoding encoding) {
    switch (encoding) {
    case ImageEncoding::kPng: return "png";
    case ImageEncoding::kJpeg: return "jpeg";
    case ImageEncoding::kTiff: return "tiff";
    case ImageEncoding::kRaw: break;
    }
    return nullptr;
}

Status invalidFile(const char* format, const std::string& why) {
    return Status(ErrorCode::kInvalidArgument, std::string("not a readable ") + format + " file" +
                                                   (why.empty() ? "" : ": ") + why.substr(0, 200));
}

/// Channels → color components and alpha, by format (see EncodedImageHeader).
Status interpret(ImageEncoding encoding, const OIIO::ImageSpec& spec, EncodedImageHeader& out) {
    const int n = spec.nchannels;
    if (encoding == ImageEncoding::kJpeg) {
        // OpenImageIO 2.4 turns CMYK JPEGs into RGB itself and says so in jpeg:ColorSpace.
        const std::string space = spec.get_string_attribute("jpeg:ColorSpace");
        out.cmykJpeg = space == "CMYK" || space == "YCCK";
        out.colorComponents = out.cmykJpeg ? 4u : uint32_t(n);
        out.hasAlpha = false;
    } else if (encoding == ImageEncoding::kTiff &&
               spec.get_int_attribute("tiff:PhotometricInterpretation", -1) == 5) {
        // Separated (CMYK) with oiio:RawColor: the inks as stored, then an extra sample. OIIO
        // 2.4 reports K as the alpha channel here, so the channel count decides.
        out.colorComponents = 4;
        out.hasAlpha = n == 5;
        if (n != 4 && n != 5)
            return Status(ErrorCode::kUnsupported,
                          "a separated TIFF of " + std::to_string(n) + " channels (only CMYK)");
    } else {
        out.hasAlpha = spec.alpha_channel >= 0;
        if (out.hasAlpha && spec.alpha_channel != n - 1)
            return Status(ErrorCode::kUnsupported, "an alpha channel that is not the last");
        out.colorComponents = uint32_t(n) - (out.hasAlpha ? 1u : 0u);
    }
    if (out.colorComponents != 1 && out.colorComponents != 3 && out.colorComponents != 4)
        return Status(ErrorCode::kUnsupported, std::to_string(n) + " channels");
    if (spec.format == OIIO::TypeDesc::UINT8)
        out.bitsPerSample = 8;
    else if (spec.format == OIIO::TypeDesc::UINT16)
        out.bitsPerSample = 16;
    else
        return Status(ErrorCode::kUnsupported,
                      std::string("samples of type ") + spec.format.c_str());
    return Status::ok();
}

Result<EncodedImageHeader> readHeader(ImageEncoding encoding, std::span<const uint8_t> bytes) {
    const char* format = formatName(encoding);
    if (format == nullptr)
        return Status(ErrorCode::kInvalidArgument, "raw images have no file header");
    OIIO::Filesystem::IOMemReader reader(bytes.data(), bytes.size());
    OIIO::Filesystem::IOProxy* proxy = &reader;
    OIIO::ImageSpec config;
    // OIIO 2.4 ignores open()'s ioproxy argument once a config is given: pass it in the config.
    config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
    config.attribute("oiio:RawColor", 1);
    config.attribute("oiio:UnassociatedAlpha", 1);
    // Created by format name, so a TIFF labelled PNG is not opened by another plugin.
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::create(format, false, &config);
    if (!in) return invalidFile(format, OIIO::geterror());
    OIIO::ImageSpec spec;
    const std::string name = std::string("memory.") + format;
    if (!in->open(name, spec, config)) return invalidFile(format, in->geterror());
    EncodedImageHeader header;
    if (spec.width < 1 || spec.height < 1 || spec.depth > 1 || spec.nchannels < 1)
        return invalidFile(format, "no 2D pixels");
    header.width = uint32_t(spec.width);
    header.height = uint32_t(spec.height);
    TESSERA_RETURN_IF_ERROR(interpret(encoding, spec, header));
    return header;
}

} // namespace

Result<EncodedImageHeader> readEncodedImageHeader(ImageEncoding encoding,
                                                  std::span<const uint8_t> bytes) {
    try {
        return readHeader(encoding, bytes);
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory, "out of memory reading an image header");
    } catch (const std::exception& e) {
        return Status(ErrorCode::kInternal, std::string("OpenImageIO failed: ") + e.what());
    } catch (...) {
        return Status(ErrorCode::kInternal, "OpenImageIO failed");
    }
}

} // namespace tessera::dl
