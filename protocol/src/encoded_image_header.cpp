// readEncodedImageHeader (image_format.h): the codec module's reader (OpenImageIO's
// ImageInput::open) on the bytes in memory, then its spec. Opening parses headers only
// (png_read_info, jpeg_read_header, the first TIFF directory); no pixel is decoded.
#include "tessera/codec/load.h"
#include "tessera/dl/image_format.h"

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
Status interpret(ImageEncoding encoding, const codec::ImageSpec& spec, EncodedImageHeader& out) {
    const int n = spec.channels;
    if (encoding == ImageEncoding::kJpeg) {
        // OpenImageIO 2.4 turns CMYK JPEGs into RGB itself and says so in jpeg:ColorSpace.
        const std::string space = spec.stringAttribute("jpeg:ColorSpace");
        out.cmykJpeg = space == "CMYK" || space == "YCCK";
        out.colorComponents = out.cmykJpeg ? 4u : uint32_t(n);
        out.hasAlpha = false;
    } else if (encoding == ImageEncoding::kTiff &&
               spec.intAttribute("tiff:PhotometricInterpretation", -1) == 5) {
        // Separated (CMYK) with oiio:RawColor: the inks as stored, then an extra sample. OIIO
        // 2.4 reports K as the alpha channel here, so the channel count decides.
        out.colorComponents = 4;
        out.hasAlpha = n == 5;
        if (n != 4 && n != 5)
            return Status(ErrorCode::kUnsupported,
                          "a separated TIFF of " + std::to_string(n) + " channels (only CMYK)");
    } else {
        out.hasAlpha = spec.alphaChannel >= 0;
        if (out.hasAlpha && spec.alphaChannel != n - 1)
            return Status(ErrorCode::kUnsupported, "an alpha channel that is not the last");
        out.colorComponents = uint32_t(n) - (out.hasAlpha ? 1u : 0u);
    }
    if (out.colorComponents != 1 && out.colorComponents != 3 && out.colorComponents != 4)
        return Status(ErrorCode::kUnsupported, std::to_string(n) + " channels");
    if (spec.format == codec::SampleType::kUInt8)
        out.bitsPerSample = 8;
    else if (spec.format == codec::SampleType::kUInt16)
        out.bitsPerSample = 16;
    else
        return Status(ErrorCode::kUnsupported, "samples of type " + spec.formatName);
    return Status::ok();
}

Result<EncodedImageHeader> readHeader(ImageEncoding encoding, std::span<const uint8_t> bytes) {
    const char* format = formatName(encoding);
    if (format == nullptr)
        return Status(ErrorCode::kInvalidArgument, "raw images have no file header");
    auto codecs = codec::codecs();
    if (!codecs) return codecs.status();
    codec::ReadOptions options;
    options.rawColor = true;
    options.unassociatedAlpha = true;
    std::string why;
    const std::unique_ptr<codec::ImageReader> in =
        (*codecs)->openMemory(format, bytes, options, why);
    if (!in) return invalidFile(format, why);
    const codec::ImageSpec& spec = in->spec();
    EncodedImageHeader header;
    if (spec.width < 1 || spec.height < 1 || spec.depth > 1 || spec.channels < 1)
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
