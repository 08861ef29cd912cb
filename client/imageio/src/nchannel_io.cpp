// NChannel PAM and tiffsep-style separations, and the gray-plane reader. PAM is written by hand
// (OpenImageIO's PNM writer has no P7 with more than four channels); separations and the reader go
// through the codec module (OpenImageIO, loaded on first use). Every entry point catches, so no
// exception leaves this module, and every OpenImageIO error is retrieved into the Status
// (unretrieved, OpenImageIO may print it).

#include "nchannel_common.h"
#include "tessera/codec/load.h"
#include "tessera/imageio/alpha.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <new>
#include <set>
#include <system_error>
#include <thread>

namespace tessera::imageio {

namespace detail {

Status nchannelIoError(const std::string& what, const std::string& path,
                       const std::string& detail) {
    std::string message = what + " '" + path + "'";
    if (!detail.empty()) message += ": " + detail;
    return {ErrorCode::kIo, std::move(message)};
}

Status checkNChannelImage(const render::NChannelImage& image, const std::string& path) {
    if (image.width() == 0 || image.height() == 0)
        return {ErrorCode::kInvalidArgument, "cannot write an empty image to '" + path + "'"};
    if (image.width() > kMaxNChannelSide || image.height() > kMaxNChannelSide)
        return {ErrorCode::kLimitExceeded, "image " + std::to_string(image.width()) + "x" +
                                               std::to_string(image.height()) + " for '" + path +
                                               "' is over " + std::to_string(kMaxNChannelSide) +
                                               " pixels on a side"};
    if (image.inks() > kMaxNChannelInks)
        return {ErrorCode::kLimitExceeded, std::to_string(image.inks()) + " inks for '" + path +
                                               "' are over the limit of " +
                                               std::to_string(kMaxNChannelInks)};
    return Status::ok();
}

std::string errnoText(int error) {
    return std::error_code(error, std::generic_category()).message();
}

} // namespace detail

namespace {

namespace fs = std::filesystem;
using codec::SampleType;
using detail::loadSample;
using detail::nchannelIoError;

// ---- PAM ---------------------------------------------------------------------------------------

/// Straight ink of premultiplied ink `c` under alpha `a`, both 16-bit: round(c × 65535 / a),
/// clamped (premultiplied ink above its alpha is out of gamut); 0 where alpha is 0.
uint16_t unpremultiply16(uint16_t c, uint16_t a) {
    if (a == 0) return 0;
    const uint64_t s = (uint64_t(c) * 65535u + a / 2u) / a;
    return uint16_t(std::min<uint64_t>(s, 65535u));
}

/// One PAM row: per pixel the straight inks, then alpha; 16-bit samples big-endian.
template <typename T>
void encodePamRow(const render::NChannelImage& image, uint32_t y, std::vector<uint8_t>& row) {
    const uint32_t inks = image.inks(), channels = image.channels();
    size_t at = 0;
    auto put = [&](T value) {
        if constexpr (sizeof(T) == 2) {
            row[at++] = uint8_t(value >> 8);
            row[at++] = uint8_t(value & 0xFF);
        } else {
            row[at++] = value;
        }
    };
    constexpr T kOpaque = T(~T(0));
    for (uint32_t x = 0; x < image.width(); ++x) {
        const size_t base = (size_t(y) * image.width() + x) * channels;
        const T alpha = loadSample<T>(image.data(), base + inks);
        if constexpr (sizeof(T) == 1) {
            if (alpha == kOpaque) { // straight = premultiplied: the common case, copied
                std::memcpy(row.data() + at, image.data() + base, channels);
                at += channels;
                continue;
            }
        }
        for (uint32_t c = 0; c < inks; ++c) {
            const T ink = loadSample<T>(image.data(), base + c);
            if constexpr (sizeof(T) == 2)
                put(unpremultiply16(ink, alpha));
            else
                put(unpremultiply(ink, alpha));
        }
        put(alpha);
    }
}

std::string pamHeader(const render::NChannelImage& image) {
    // mutool 1.21 writes exactly these lines, in this order, for -c cmyka.
    return "P7\nWIDTH " + std::to_string(image.width()) + "\nHEIGHT " +
           std::to_string(image.height()) + "\nDEPTH " + std::to_string(image.channels()) +
           "\nMAXVAL " + (image.depth() == 16 ? "65535" : "255") + "\nTUPLTYPE " +
           (image.spots().empty() ? "CMYK_ALPHA" : "DEVN_ALPHA") + "\nENDHDR\n";
}

Status writePam(const std::string& path, const render::NChannelImage& image) {
    std::FILE* file = std::fopen(path.c_str(), "wb");
    if (!file) return nchannelIoError("cannot open for writing", path, detail::errnoText(errno));
    const std::string header = pamHeader(image);
    bool ok = std::fwrite(header.data(), 1, header.size(), file) == header.size();
    std::vector<uint8_t> row(size_t(image.width()) * image.channels() * image.bytesPerSample());
    for (uint32_t y = 0; ok && y < image.height(); ++y) {
        if (image.depth() == 16)
            encodePamRow<uint16_t>(image, y, row);
        else
            encodePamRow<uint8_t>(image, y, row);
        ok = std::fwrite(row.data(), 1, row.size(), file) == row.size();
    }
    const int writeErrno = ok ? 0 : errno;
    const bool closed = std::fclose(file) == 0;
    if (ok && closed) return Status::ok();
    const int error = ok ? errno : writeErrno;
    std::error_code ignored;
    fs::remove(path, ignored);
    return nchannelIoError("cannot write", path, detail::errnoText(error));
}

// ---- Separations -------------------------------------------------------------------------------

/// True for the bytes separationFileName() writes as %XX: those Ghostscript 10.0 escapes on Unix
/// (copy_separation_name in gdevtsep.c: not gp_file_name_good_char, '%', or >= 0x7F), plus the
/// control bytes, which it keeps.
bool escapedInFileName(unsigned char b) {
    return b < 0x20 || b >= 0x7F || b == '%' || b == '/' || b == '\\' || b == ':';
}

/// The part of `path` after its last '/'.
size_t lastComponentBytes(const std::string& path) {
    const size_t slash = path.rfind('/');
    return slash == std::string::npos ? path.size() : path.size() - slash - 1;
}

/// The checks writeSeparations() makes before it writes anything.
Status checkSeparationNames(const std::string& prefix, const render::NChannelImage& image) {
    std::set<std::string> seen;
    for (uint32_t c = 0; c < image.inks(); ++c) {
        const std::string name = image.channelName(c);
        if (!seen.insert(name).second)
            return {ErrorCode::kInvalidArgument,
                    "ink '" + name + "' appears twice: its separation would be written twice"};
        const std::string path = separationFileName(prefix, name);
        if (lastComponentBytes(path) > kMaxSeparationFileNameBytes)
            return {ErrorCode::kLimitExceeded,
                    "separation file name for ink '" + name + "' is over " +
                        std::to_string(kMaxSeparationFileNameBytes) + " bytes"};
    }
    return Status::ok();
}

/// Writes ink `ink` of `image` to `path` as a min-is-black gray TIFF holding 1 − ink.
template <typename T>
Status writeSeparation(const std::string& path, const render::NChannelImage& image, uint32_t ink) {
    const SampleType type = sizeof(T) == 2 ? SampleType::kUInt16 : SampleType::kUInt8;
    constexpr T kNoInk = sizeof(T) == 2 ? T(65535) : T(255);
    auto codecs = codec::codecs();
    if (!codecs) return codecs.status();
    std::string why;
    const std::unique_ptr<codec::ImageWriter> out = (*codecs)->create(path, false, why);
    if (!out) return nchannelIoError("no image writer for", path, why);
    codec::ImageSpec spec;
    spec.width = int(image.width());
    spec.height = int(image.height());
    spec.channels = 1;
    spec.format = type;
    spec.set("compression", std::string("lzw")); // what tiffsep writes
    spec.set("XResolution", detail::resolutionOf(image));
    spec.set("YResolution", detail::resolutionOf(image));
    spec.set("ResolutionUnit", std::string("in"));
    if (!out->open(spec)) return nchannelIoError("cannot open for writing", path, out->error());
    std::vector<T> row(image.width());
    bool ok = true;
    for (uint32_t y = 0; ok && y < image.height(); ++y) {
        for (uint32_t x = 0; x < image.width(); ++x)
            row[x] =
                T(kNoInk - loadSample<T>(image.data(),
                                         (size_t(y) * image.width() + x) * image.channels() + ink));
        ok = out->writeScanline(int(y), type, row.data());
    }
    ok = out->close() && ok;
    if (ok) return Status::ok();
    why = out->error();
    std::error_code ignored;
    fs::remove(path, ignored);
    return nchannelIoError("cannot write", path, why);
}

/// `write()`, with what it throws as the Status of writing separations `prefix`.
template <typename F> Status catchingSeparationErrors(const std::string& prefix, F&& write) {
    try {
        return write();
    } catch (const std::bad_alloc&) {
        return {ErrorCode::kOutOfMemory, "out of memory writing separations '" + prefix + "'"};
    } catch (const std::exception& e) {
        return nchannelIoError("cannot write separations", prefix, e.what());
    }
}

/// At most this many separation plates are written at once.
constexpr uint32_t kMaxWriterThreads = 8;

/// Writes every plate, several at once: each is its own file and its own compressor, and at
/// print resolution the compression is most of the time (a letter page at 600 dpi: four 34 MB
/// planes through LZW). Returns the first failure in ink order; the plates written before it
/// stay, as a sequential writer would leave them.
Status writeAllSeparations(const std::string& prefix, const render::NChannelImage& image) {
    const uint32_t inks = image.inks();
    std::vector<Status> results(inks);
    std::atomic<uint32_t> next = 0;
    auto work = [&] {
        // A writer thread must not let an exception out: each plate's becomes its Status.
        for (uint32_t c; (c = next.fetch_add(1)) < inks;)
            results[c] = catchingSeparationErrors(prefix, [&]() -> Status {
                const std::string path = separationFileName(prefix, image.channelName(c));
                return image.depth() == 16 ? writeSeparation<uint16_t>(path, image, c)
                                           : writeSeparation<uint8_t>(path, image, c);
            });
    };
    const uint32_t threads =
        std::min(inks, std::clamp(std::thread::hardware_concurrency(), 1u, kMaxWriterThreads));
    std::vector<std::thread> writers;
    for (uint32_t t = 1; t < threads; ++t)
        writers.emplace_back(work);
    work();
    for (std::thread& writer : writers)
        writer.join();
    for (Status& status : results)
        if (!status.isOk()) return status;
    return Status::ok();
}

// ---- Gray planes -------------------------------------------------------------------------------

/// Reads the one channel of `in` as T and stores value / max(T) in `samples`: exactly the
/// float nearest stored / 255 (or / 65535), which OpenImageIO's conversion (a multiply by the
/// reciprocal) misses by an ulp for some values.
template <typename T> bool readScaled(codec::ImageReader& in, std::vector<float>& samples) {
    const SampleType type = sizeof(T) == 2 ? SampleType::kUInt16 : SampleType::kUInt8;
    const float maxValue = sizeof(T) == 2 ? 65535.0f : 255.0f;
    std::vector<T> stored(samples.size());
    if (!in.readImage(type, stored.data())) return false;
    std::transform(stored.begin(), stored.end(), samples.begin(),
                   [maxValue](T v) { return float(v) / maxValue; });
    return true;
}

Result<GrayPlane> readGrayPlaneWithOiio(const std::string& path) {
    auto codecs = codec::codecs();
    if (!codecs) return codecs.status();
    std::string why;
    const std::unique_ptr<codec::ImageReader> in = (*codecs)->openFile(path, {}, why);
    if (!in) return nchannelIoError("cannot read image", path, why);
    const codec::ImageSpec& spec = in->spec();
    if (spec.channels != 1)
        return Status(ErrorCode::kUnsupported, "image '" + path + "' has " +
                                                   std::to_string(spec.channels) +
                                                   " channels; a gray plane has one");
    if (spec.width <= 0 || spec.height <= 0 || spec.depth > 1)
        return nchannelIoError("unsupported image layout in", path, "");
    if (uint64_t(spec.width) * uint64_t(spec.height) > kMaxGrayPlanePixels)
        return Status(ErrorCode::kLimitExceeded, "image '" + path + "' is over " +
                                                     std::to_string(kMaxGrayPlanePixels) +
                                                     " pixels");
    GrayPlane plane;
    plane.width = uint32_t(spec.width);
    plane.height = uint32_t(spec.height);
    plane.samples.resize(size_t(plane.width) * plane.height);
    bool ok;
    if (spec.format == SampleType::kUInt8)
        ok = readScaled<uint8_t>(*in, plane.samples);
    else if (spec.format == SampleType::kUInt16)
        ok = readScaled<uint16_t>(*in, plane.samples);
    else // float or other integer files: OpenImageIO's own conversion to [0, 1]
        ok = in->readImage(SampleType::kFloat, plane.samples.data());
    if (!ok) return nchannelIoError("cannot decode", path, in->error());
    return plane;
}

} // namespace

Status writeNChannelPam(const std::string& path, const render::NChannelImage& image) {
    TESSERA_RETURN_IF_ERROR(detail::checkNChannelImage(image, path));
    try {
        return writePam(path, image);
    } catch (const std::bad_alloc&) {
        return {ErrorCode::kOutOfMemory, "out of memory writing '" + path + "'"};
    } catch (const std::exception& e) {
        return nchannelIoError("cannot write", path, e.what());
    }
}

std::string separationFileName(const std::string& prefix, const std::string& inkName) {
    static constexpr char kHex[] = "0123456789ABCDEF";
    std::string name = prefix + "(";
    for (const char ch : inkName) {
        const auto b = static_cast<unsigned char>(ch);
        if (escapedInFileName(b)) {
            name += '%';
            name += kHex[b >> 4];
            name += kHex[b & 15];
        } else {
            name += ch;
        }
    }
    return name + ").tif";
}

Status writeSeparations(const std::string& prefix, const render::NChannelImage& image) {
    TESSERA_RETURN_IF_ERROR(detail::checkNChannelImage(image, prefix));
    return catchingSeparationErrors(prefix, [&]() -> Status {
        TESSERA_RETURN_IF_ERROR(checkSeparationNames(prefix, image));
        return writeAllSeparations(prefix, image);
    });
}

Result<GrayPlane> readGrayPlane(const std::string& path) {
    std::error_code ec;
    if (!fs::exists(path, ec)) return Status(ErrorCode::kNotFound, "no such file '" + path + "'");
    try {
        return readGrayPlaneWithOiio(path);
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory, "out of memory reading '" + path + "'");
    } catch (const std::exception& e) {
        return nchannelIoError("cannot read image", path, e.what());
    }
}

} // namespace tessera::imageio
