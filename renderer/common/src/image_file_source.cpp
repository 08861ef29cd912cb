// PNG, JPEG and TIFF files through the codec module (OpenImageIO, loaded on first use),
// scanline by scanline from the image's bytes in memory. Its errors become Status here; nothing
// it throws escapes.
#include "image_sample_source.h"
#include "tessera/codec/load.h"

#include <algorithm>
#include <exception>
#include <new>
#include <string>

namespace tessera::render::detail {
namespace {

const char* formatName(dl::ImageEncoding encoding) {
    switch (encoding) {
    case dl::ImageEncoding::kPng: return "png";
    case dl::ImageEncoding::kJpeg: return "jpeg";
    case dl::ImageEncoding::kTiff: return "tiff";
    case dl::ImageEncoding::kRaw: break;
    }
    return "raw";
}

Status decodeError(const char* format, const std::string& why) {
    return Status(ErrorCode::kInvalidArgument,
                  std::string("the ") + format + " file does not decode: " + why.substr(0, 200));
}

uint32_t readTiffNumber(std::span<const uint8_t> b, size_t at, size_t size, bool big) {
    uint32_t v = 0;
    for (size_t i = 0; i < size; ++i)
        v |= uint32_t(b[at + i]) << (8 * (big ? size - 1 - i : i));
    return v;
}

/// The first ExtraSamples value (TIFF 6.0 tag 338: 0 unspecified, 1 associated alpha, 2
/// unassociated) of the first directory of a classic TIFF, or -1 when there is none. OIIO 2.4
/// does not report it for separated (CMYK) files, whose alpha it takes to be K.
int tiffExtraSamples(std::span<const uint8_t> b) {
    if (b.size() < 8 || b[0] != b[1] || (b[0] != 'I' && b[0] != 'M')) return -1;
    const bool big = b[0] == 'M';
    if (readTiffNumber(b, 2, 2, big) != 42) return -1; // BigTIFF: not looked into
    const size_t ifd = readTiffNumber(b, 4, 4, big);
    if (ifd > b.size() - 2) return -1;
    const size_t entries = readTiffNumber(b, ifd, 2, big);
    for (size_t i = 0; i < entries; ++i) {
        const size_t e = ifd + 2 + 12 * i;
        if (e > b.size() - 12) return -1;
        if (readTiffNumber(b, e, 2, big) != 338 || readTiffNumber(b, e + 2, 2, big) != 3) continue;
        const size_t count = readTiffNumber(b, e + 4, 4, big);
        const size_t at = count <= 2 ? e + 8 : readTiffNumber(b, e + 8, 4, big);
        if (count == 0 || at > b.size() - 2) return -1;
        return int(readTiffNumber(b, at, 2, big));
    }
    return -1;
}

class OiioSamples final : public SampleSource {
  public:
    OiioSamples(const dl::Image& image, const dl::EncodedImageHeader& header)
        : mBytes(image.pixels), mFormat(formatName(image.encoding)), mWidth(header.width),
          mChannels(header.channels()), mAlpha(header.hasAlpha) {}

    /// Opens (or reopens, to go back) the file at its first scanline.
    Status open() {
        mInput.reset();
        auto codecs = codec::codecs();
        if (!codecs) return codecs.status();
        // As in readEncodedImageHeader: CMYK TIFF stays CMYK, alpha stays as stored. Our
        // callers already run one image per worker thread.
        codec::ReadOptions options;
        options.rawColor = true;
        options.unassociatedAlpha = true;
        options.oneThread = true;
        std::string why;
        mInput = (*codecs)->openMemory(mFormat, mBytes, options, why);
        if (!mInput) return decodeError(mFormat, why);
        const codec::ImageSpec& spec = mInput->spec();
        if (uint32_t(spec.width) != mWidth || spec.channels != int(mChannels))
            return decodeError(mFormat, "its header changed");
        mFirstScanline = spec.y;
        // Associated (premultiplied) alpha, as TIFF may store it: OIIO marks unassociated
        // alpha with this attribute when asked to keep it (PNG's always is).
        mPremultiplied = mAlpha && spec.intAttribute("oiio:UnassociatedAlpha", 0) != 1;
        if (mAlpha && spec.intAttribute("tiff:PhotometricInterpretation", -1) == 5)
            mPremultiplied = tiffExtraSamples(mBytes) == 1;
        mNextRow = 0;
        return Status::ok();
    }

    Status read(uint32_t y0, uint32_t count, float* out) override {
        if (!mInput || y0 < mNextRow) TESSERA_RETURN_IF_ERROR(open());
        const int first = mFirstScanline + int(y0);
        if (!mInput->readScanlines(first, first + int(count), codec::SampleType::kFloat, out)) {
            const std::string why = mInput->error();
            mInput.reset();
            return decodeError(mFormat, why);
        }
        mNextRow = y0 + count;
        if (mPremultiplied) unpremultiply(out, size_t{count} * mWidth);
        return Status::ok();
    }

  private:
    /// To straight alpha, as dl::Image and DecodedImage carry it.
    void unpremultiply(float* pixels, size_t count) const {
        const uint32_t a = mChannels - 1;
        for (size_t i = 0; i < count; ++i, pixels += mChannels) {
            const float alpha = pixels[a];
            for (uint32_t c = 0; c < a; ++c)
                pixels[c] = alpha > 0 ? std::min(1.0f, pixels[c] / alpha) : 0.0f;
        }
    }

    std::span<const uint8_t> mBytes;
    const char* mFormat;
    uint32_t mWidth, mChannels;
    bool mAlpha; ///< the last channel
    std::unique_ptr<codec::ImageReader> mInput;
    int mFirstScanline = 0;
    uint32_t mNextRow = 0;
    bool mPremultiplied = false;
};

} // namespace

Result<std::unique_ptr<SampleSource>> openImageFile(const dl::Image& image,
                                                    const dl::EncodedImageHeader& header) {
    if (header.cmykJpeg) return openCmykJpeg(image.pixels, header.width, header.height);
    try {
        auto source = std::make_unique<OiioSamples>(image, header);
        TESSERA_RETURN_IF_ERROR(source->open());
        return std::unique_ptr<SampleSource>(std::move(source));
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory, "out of memory opening an image file");
    } catch (const std::exception& e) {
        return Status(ErrorCode::kInternal, std::string("OpenImageIO failed: ") + e.what());
    }
}

} // namespace tessera::render::detail
