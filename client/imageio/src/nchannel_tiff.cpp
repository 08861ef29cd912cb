// The separated (CMYK + spot) TIFF writer, on libtiff directly. OpenImageIO 2.4.7 cannot write
// it: with "tiff:ColorSpace" = "CMYK" its TIFF writer tests `format != UINT8 || format != UINT16`
// (always true) and silently converts every image to 8 bits. libtiff is the library OpenImageIO
// itself writes TIFF with; 4.5's per-handle error handlers keep its messages off stderr and out of
// shared state. The tags follow TIFF 6.0 section 16 ("CMYK Images"): InkSet 1 means the four
// process inks in C, M, Y, K order and then has no InkNames; any other ink list is InkSet 2 with
// InkNames and NumberOfInks. LZW without a predictor, as tiffsep writes: MuPDF 1.21 decodes the
// horizontal predictor wrongly for 16-bit samples with more than one sample per pixel.

#include "nchannel_common.h"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <fcntl.h>
#include <filesystem>
#include <new>
#include <system_error>
#include <tiffio.h>
#include <unistd.h>
#include <vector>

namespace tessera::imageio {
namespace {

/// Above this many bytes of samples, write BigTIFF: classic TIFF's offsets are 32-bit (the same
/// threshold as OpenImageIO's TIFF writer; compression rarely helps enough to be sure).
constexpr uint64_t kBigTiffThresholdBytes = 4000ull << 20;

/// libtiff's errors for one handle: the first error (the cause) is kept, warnings are dropped.
struct TiffMessages {
    std::string firstError;
};

int keepTiffError(TIFF*, void* user, const char* module, const char* fmt, va_list args) {
    auto* messages = static_cast<TiffMessages*>(user);
    if (messages->firstError.empty()) {
        char text[512];
        std::vsnprintf(text, sizeof text, fmt, args);
        messages->firstError = std::string(module ? module : "libtiff") + ": " + text;
    }
    return 1; // handled: libtiff does not call its global handler (which prints)
}

int dropTiffWarning(TIFF*, void*, const char*, const char*, va_list) { return 1; }

/// "Cyan\0Magenta\0Yellow\0Black\0spot1\0…\0": the InkNames value, NUL-terminated names.
std::string inkNamesOf(const render::NChannelImage& image) {
    std::string names;
    for (uint32_t c = 0; c < image.inks(); ++c) {
        names += image.channelName(c);
        names += '\0';
    }
    return names;
}

/// The separated-TIFF checks beyond checkNChannelImage: names InkNames can hold.
Status checkInkNames(const render::NChannelImage& image, const std::string& path) {
    for (const std::string& spot : image.spots())
        if (spot.find('\0') != std::string::npos)
            return {ErrorCode::kInvalidArgument,
                    "spot name with a NUL byte cannot be stored in TIFF InkNames ('" + path + "')"};
    if (!image.spots().empty() && inkNamesOf(image).size() > kMaxTiffInkNamesBytes)
        return {ErrorCode::kLimitExceeded, "ink names over " +
                                               std::to_string(kMaxTiffInkNamesBytes) +
                                               " bytes cannot be stored in TIFF ('" + path + "')"};
    return Status::ok();
}

/// Opens `path` for writing as a TIFF whose errors land in `messages`. We open the file ourselves
/// so that a failure reports errno's reason, which libtiff's "Cannot open" does not.
Result<TIFF*> openTiff(const std::string& path, bool bigTiff, TiffMessages& messages) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0)
        return detail::nchannelIoError("cannot open for writing", path, detail::errnoText(errno));
    TIFFOpenOptions* options = TIFFOpenOptionsAlloc();
    if (!options) {
        ::close(fd);
        return Status(ErrorCode::kOutOfMemory, "out of memory opening '" + path + "'");
    }
    TIFFOpenOptionsSetErrorHandlerExtR(options, keepTiffError, &messages);
    TIFFOpenOptionsSetWarningHandlerExtR(options, dropTiffWarning, &messages);
    TIFF* tif = TIFFFdOpenExt(fd, path.c_str(), bigTiff ? "w8" : "w", options);
    TIFFOpenOptionsFree(options);
    if (!tif) {
        ::close(fd);
        return detail::nchannelIoError("cannot open TIFF for writing", path, messages.firstError);
    }
    return tif; // TIFFClose closes fd
}

/// Sets the directory's tags; false (with the reason in the handle's messages) on failure.
bool setSeparatedTags(TIFF* tif, const render::NChannelImage& image,
                      std::span<const uint8_t> iccProfile, const std::string& inkNames) {
    const bool multiInk = !image.spots().empty();
    bool ok = TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, image.width()) &&
              TIFFSetField(tif, TIFFTAG_IMAGELENGTH, image.height()) &&
              TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, int(image.inks())) &&
              TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, int(image.depth())) &&
              TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, int(SAMPLEFORMAT_UINT)) &&
              TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, int(PHOTOMETRIC_SEPARATED)) &&
              TIFFSetField(tif, TIFFTAG_PLANARCONFIG, int(PLANARCONFIG_CONTIG)) &&
              TIFFSetField(tif, TIFFTAG_COMPRESSION, int(COMPRESSION_LZW)) &&
              TIFFSetField(tif, TIFFTAG_TILEWIDTH, kNChannelTiffTile) &&
              TIFFSetField(tif, TIFFTAG_TILELENGTH, kNChannelTiffTile) &&
              TIFFSetField(tif, TIFFTAG_INKSET, int(multiInk ? INKSET_MULTIINK : INKSET_CMYK)) &&
              TIFFSetField(tif, TIFFTAG_XRESOLUTION, detail::resolutionOf(image)) &&
              TIFFSetField(tif, TIFFTAG_YRESOLUTION, detail::resolutionOf(image)) &&
              TIFFSetField(tif, TIFFTAG_RESOLUTIONUNIT, int(RESUNIT_INCH));
    // Setting InkNames also sets NumberOfInks to the number of names (libtiff 4.5).
    if (ok && multiInk)
        ok = TIFFSetField(tif, TIFFTAG_INKNAMES, int(inkNames.size()), inkNames.data());
    if (ok && !iccProfile.empty())
        ok = TIFFSetField(tif, TIFFTAG_ICCPROFILE, uint32_t(iccProfile.size()), iccProfile.data());
    return ok;
}

/// Writes every tile: the inks of each pixel, alpha dropped; tiles past the image edge are padded
/// with no ink.
template <typename T> bool writeTiles(TIFF* tif, const render::NChannelImage& image) {
    const uint32_t tile = kNChannelTiffTile, inks = image.inks(), channels = image.channels();
    std::vector<T> buffer(size_t(tile) * tile * inks);
    for (uint32_t ty = 0; ty < image.height(); ty += tile)
        for (uint32_t tx = 0; tx < image.width(); tx += tile) {
            std::fill(buffer.begin(), buffer.end(), T(0));
            const uint32_t rows = std::min(tile, image.height() - ty);
            const uint32_t cols = std::min(tile, image.width() - tx);
            for (uint32_t y = 0; y < rows; ++y)
                for (uint32_t x = 0; x < cols; ++x) {
                    const size_t src = (size_t(ty + y) * image.width() + tx + x) * channels;
                    T* dst = &buffer[(size_t(y) * tile + x) * inks];
                    for (uint32_t c = 0; c < inks; ++c)
                        dst[c] = detail::loadSample<T>(image.data(), src + c);
                }
            // TIFFWriteTile may apply the predictor in place: the buffer is refilled per tile.
            if (TIFFWriteTile(tif, buffer.data(), tx, ty, 0, 0) < 0) return false;
        }
    return true;
}

Status writeSeparatedTiff(const std::string& path, const render::NChannelImage& image,
                          std::span<const uint8_t> iccProfile) {
    const uint64_t sampleBytes =
        uint64_t(image.width()) * image.height() * image.inks() * image.bytesPerSample();
    TiffMessages messages;
    auto opened = openTiff(path, sampleBytes > kBigTiffThresholdBytes, messages);
    if (!opened) return opened.status();
    TIFF* tif = *opened;
    const std::string inkNames = inkNamesOf(image);
    bool ok = setSeparatedTags(tif, image, iccProfile, inkNames);
    ok = ok &&
         (image.depth() == 16 ? writeTiles<uint16_t>(tif, image) : writeTiles<uint8_t>(tif, image));
    ok = ok && TIFFFlush(tif) == 1; // writes the directory: the last chance to see a full disk
    TIFFClose(tif);
    if (ok) return Status::ok();
    std::error_code ignored;
    std::filesystem::remove(path, ignored);
    return detail::nchannelIoError("cannot write TIFF", path,
                                   messages.firstError.empty() ? "libtiff failed without a message"
                                                               : messages.firstError);
}

} // namespace

Status writeNChannelTiff(const std::string& path, const render::NChannelImage& image,
                         std::span<const uint8_t> iccProfile) {
    TESSERA_RETURN_IF_ERROR(detail::checkNChannelImage(image, path));
    TESSERA_RETURN_IF_ERROR(checkInkNames(image, path));
    try {
        return writeSeparatedTiff(path, image, iccProfile);
    } catch (const std::bad_alloc&) {
        return {ErrorCode::kOutOfMemory, "out of memory writing '" + path + "'"};
    } catch (const std::exception& e) {
        return detail::nchannelIoError("cannot write TIFF", path, e.what());
    }
}

} // namespace tessera::imageio
