// The codec module (tessera/codec/codec.h) on OpenImageIO 2.4: the only code that includes or
// links OpenImageIO. Built as its own shared object and loaded on first use.
#include "tessera/codec/codec.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <algorithm>
#include <iterator>
#include <memory>
#include <string>

namespace tessera::codec {
namespace {

OIIO::TypeDesc typeOf(SampleType type) {
    switch (type) {
    case SampleType::kUInt8: return OIIO::TypeDesc::UINT8;
    case SampleType::kUInt16: return OIIO::TypeDesc::UINT16;
    case SampleType::kFloat: return OIIO::TypeDesc::FLOAT;
    case SampleType::kOther: break;
    }
    return OIIO::TypeDesc::UNKNOWN;
}

SampleType sampleTypeOf(OIIO::TypeDesc type) {
    if (type == OIIO::TypeDesc::UINT8) return SampleType::kUInt8;
    if (type == OIIO::TypeDesc::UINT16) return SampleType::kUInt16;
    if (type == OIIO::TypeDesc::FLOAT) return SampleType::kFloat;
    return SampleType::kOther;
}

/// OpenImageIO's spec as ours: the layout and the int, float and string attributes.
ImageSpec specOf(const OIIO::ImageSpec& in) {
    ImageSpec out;
    out.x = in.x;
    out.y = in.y;
    out.width = in.width;
    out.height = in.height;
    out.depth = in.depth;
    out.channels = in.nchannels;
    out.alphaChannel = in.alpha_channel;
    out.format = sampleTypeOf(in.format);
    out.formatName = in.format.c_str();
    for (const OIIO::ParamValue& p : in.extra_attribs) {
        if (p.type().basetype == OIIO::TypeDesc::UINT8 && p.type().aggregate == 1) {
            const auto* data = static_cast<const uint8_t*>(p.data());
            const size_t size = size_t(p.type().numelements()) * size_t(p.nvalues());
            out.set(p.name().string(), std::vector<uint8_t>(data, data + size));
            continue;
        }
        if (p.nvalues() != 1) continue;
        if (p.type() == OIIO::TypeDesc::INT)
            out.set(p.name().string(), p.get_int());
        else if (p.type() == OIIO::TypeDesc::FLOAT)
            out.set(p.name().string(), p.get_float());
        else if (p.type() == OIIO::TypeDesc::STRING)
            out.set(p.name().string(), p.get_string());
    }
    return out;
}

/// Ours as OpenImageIO's, for a writer.
OIIO::ImageSpec oiioSpecOf(const ImageSpec& in) {
    OIIO::ImageSpec out(in.width, in.height, in.channels, typeOf(in.format));
    out.x = in.x;
    out.y = in.y;
    out.alpha_channel = in.alphaChannel;
    if (!in.channelNames.empty()) out.channelnames = in.channelNames;
    for (const Attribute& a : in.attributes) {
        if (const int* i = std::get_if<int>(&a.value))
            out.attribute(a.name, *i);
        else if (const float* f = std::get_if<float>(&a.value))
            out.attribute(a.name, *f);
        else if (const std::string* text = std::get_if<std::string>(&a.value))
            out.attribute(a.name, *text);
        else if (const auto& bytes = std::get<std::vector<uint8_t>>(a.value); !bytes.empty())
            out.attribute(a.name, OIIO::TypeDesc(OIIO::TypeDesc::UINT8, int(bytes.size())),
                          bytes.data());
    }
    return out;
}

/// Big-endian 32 and 16-bit numbers.
uint32_t be32(const uint8_t* p) {
    return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3];
}
uint32_t be16(const uint8_t* p) { return uint32_t(p[0]) << 8 | p[1]; }

/// A PNG without the chunks OpenImageIO 2.4 parses as metadata (iCCP, eXIf, tEXt, zTXt, iTXt,
/// and any other ancillary chunk decoding does not need): its ICC and Exif decoders read past
/// their buffers on malformed profiles (a fuzzed iCCP crashed decode_icc_profile), and nothing
/// here uses what they give. Kept: IHDR, PLTE, IDAT, IEND and the ancillary chunks libpng applies
/// or reports in fixed layouts (tRNS, gAMA, cHRM, sRGB, sBIT, bKGD, pHYs). A malformed chunk
/// list is copied from there on as it is, for libpng to refuse.
std::vector<uint8_t> pngWithoutMetadata(std::span<const uint8_t> in) {
    static constexpr uint8_t kSignature[8] = {137, 'P', 'N', 'G', '\r', '\n', 26, '\n'};
    if (in.size() < 8 || !std::equal(kSignature, kSignature + 8, in.begin()))
        return {in.begin(), in.end()};
    std::vector<uint8_t> out(in.begin(), in.begin() + 8);
    size_t at = 8;
    while (at + 12 <= in.size()) {
        const uint32_t length = be32(&in[at]);
        if (length > in.size() - at - 12) break;
        const std::string_view type(reinterpret_cast<const char*>(&in[at + 4]), 4);
        static constexpr std::string_view kKept[] = {"IHDR", "PLTE", "IDAT", "IEND", "tRNS", "gAMA",
                                                     "cHRM", "sRGB", "sBIT", "bKGD", "pHYs"};
        if (std::find(std::begin(kKept), std::end(kKept), type) != std::end(kKept))
            out.insert(out.end(), in.begin() + at, in.begin() + at + 12 + length);
        at += 12 + size_t(length);
        if (type == "IEND") return out;
    }
    out.insert(out.end(), in.begin() + at, in.end());
    return out;
}

/// A JPEG without the segments OpenImageIO 2.4 parses as metadata (APP1 Exif and XMP, APP2 ICC,
/// APP3..APP13, APP15, COM), for the reason pngWithoutMetadata gives. Kept: APP0 (JFIF) and
/// APP14 (Adobe: whether the samples are YCCK or CMYK), every other marker, and everything from
/// the first scan on. A malformed segment list is copied from there on as it is.
std::vector<uint8_t> jpegWithoutMetadata(std::span<const uint8_t> in) {
    if (in.size() < 4 || in[0] != 0xFF || in[1] != 0xD8) return {in.begin(), in.end()};
    std::vector<uint8_t> out(in.begin(), in.begin() + 2);
    size_t at = 2;
    while (at + 4 <= in.size() && in[at] == 0xFF) {
        const uint8_t marker = in[at + 1];
        if (marker == 0xDA || marker == 0xD9 || marker == 0xFF) break; // scan, end, fill byte
        const size_t length = be16(&in[at + 2]);
        if (length < 2 || length > in.size() - at - 2) break;
        const bool metadata =
            (marker >= 0xE1 && marker <= 0xED) || marker == 0xEF || marker == 0xFE;
        if (!metadata) out.insert(out.end(), in.begin() + at, in.begin() + at + 2 + length);
        at += 2 + length;
    }
    out.insert(out.end(), in.begin() + at, in.end());
    return out;
}

/// A TIFF whose metadata tags (ICC profile, the Exif and GPS directories, XMP, IPTC,
/// Photoshop) OpenImageIO does not read, for the reason pngWithoutMetadata gives. Their entries
/// sit in each directory among those decoding needs, so rather than rewrite the directory, each
/// such entry's field type is set to 0, which is no TIFF type: libtiff ignores the entry (with a
/// warning) and OpenImageIO never sees it. Classic TIFF and BigTIFF, every directory of the
/// chain up to kMaxDirectories; what is malformed is left as it is, for libtiff to refuse.
std::vector<uint8_t> tiffWithoutMetadata(std::span<const uint8_t> in) {
    std::vector<uint8_t> out(in.begin(), in.end());
    if (out.size() < 16 || out[0] != out[1] || (out[0] != 'I' && out[0] != 'M')) return out;
    const bool bigEndian = out[0] == 'M';
    auto number = [&](size_t at, size_t bytes) {
        uint64_t v = 0;
        for (size_t i = 0; i < bytes; ++i)
            v |= uint64_t(out[at + i]) << (8 * (bigEndian ? bytes - 1 - i : i));
        return v;
    };
    const uint64_t version = number(2, 2);
    if (version != 42 && version != 43) return out;
    const bool bigTiff = version == 43;
    const size_t offsetBytes = bigTiff ? 8 : 4, countBytes = bigTiff ? 8 : 2;
    const size_t entryBytes = bigTiff ? 20 : 12;
    static constexpr uint64_t kMetadataTags[] = {700, 33723, 34377, 34665, 34675, 34853};
    constexpr int kMaxDirectories = 64;
    uint64_t ifd = number(bigTiff ? 8 : 4, offsetBytes);
    for (int directory = 0; directory < kMaxDirectories && ifd != 0; ++directory) {
        if (ifd > out.size() || out.size() - ifd < countBytes) break;
        const uint64_t entries = number(size_t(ifd), countBytes);
        const size_t first = size_t(ifd) + countBytes;
        if (entries > (out.size() - first) / entryBytes) break;
        for (size_t e = 0; e < size_t(entries); ++e) {
            const size_t at = first + e * entryBytes;
            if (std::find(std::begin(kMetadataTags), std::end(kMetadataTags), number(at, 2)) !=
                std::end(kMetadataTags))
                out[at + 2] = out[at + 3] = 0;
        }
        const size_t next = first + size_t(entries) * entryBytes;
        if (out.size() - next < offsetBytes) break;
        const uint64_t following = number(next, offsetBytes);
        if (following <= ifd) break; // a loop or a backward chain: stop
        ifd = following;
    }
    return out;
}

/// The bytes OpenImageIO is given for a file of `format` from a client.
std::vector<uint8_t> withoutMetadata(std::string_view format, std::span<const uint8_t> bytes) {
    if (format == "png") return pngWithoutMetadata(bytes);
    if (format == "jpeg") return jpegWithoutMetadata(bytes);
    if (format == "tiff") return tiffWithoutMetadata(bytes);
    return {bytes.begin(), bytes.end()};
}

/// The open options as OpenImageIO's configuration.
OIIO::ImageSpec configOf(const ReadOptions& options) {
    OIIO::ImageSpec config;
    if (options.rawColor) config.attribute("oiio:RawColor", 1);
    if (options.unassociatedAlpha) config.attribute("oiio:UnassociatedAlpha", 1);
    return config;
}

class Reader final : public ImageReader {
  public:
    /// A reader of a file in memory: a copy of `bytes` with its metadata dropped (see
    /// withoutMetadata), or of nothing, for a reader of a file on disk.
    Reader(std::vector<uint8_t> bytes)
        : mBytes(std::move(bytes)), mMemory(mBytes.data(), mBytes.size()) {}

    bool openMemory(std::string_view format, const ReadOptions& options, std::string& error) {
        const std::string name(format);
        OIIO::Filesystem::IOProxy* proxy = &mMemory;
        OIIO::ImageSpec config = configOf(options);
        // OIIO 2.4 ignores open()'s ioproxy argument once a config is given: it goes in the
        // config. Created by format name, so a TIFF labelled PNG is not opened by another plugin.
        config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
        mInput = OIIO::ImageInput::create(name, false, &config);
        if (!mInput) {
            error = OIIO::geterror();
            if (error.empty()) error = "no " + name + " reader";
            return false;
        }
        if (options.oneThread) mInput->threads(1);
        OIIO::ImageSpec spec;
        if (!mInput->open("memory." + name, spec, config)) {
            error = mInput->geterror();
            return false;
        }
        mSpec = specOf(spec);
        return true;
    }

    bool openFile(const std::string& path, const ReadOptions& options, std::string& error) {
        const OIIO::ImageSpec config = configOf(options);
        mInput = OIIO::ImageInput::open(path, &config);
        if (!mInput) {
            error = OIIO::geterror();
            return false;
        }
        if (options.oneThread) mInput->threads(1);
        mSpec = specOf(mInput->spec());
        return true;
    }

    const ImageSpec& spec() const override { return mSpec; }

    bool readScanlines(int y0, int y1, SampleType type, void* out) override {
        return mInput->read_scanlines(0, 0, y0, y1, 0, 0, mSpec.channels, typeOf(type), out);
    }

    bool readImage(SampleType type, void* out) override {
        return mInput->read_image(0, 0, 0, mSpec.channels, typeOf(type), out);
    }

    std::string error() override { return mInput ? mInput->geterror() : OIIO::geterror(); }

  private:
    std::vector<uint8_t> mBytes;           ///< what mMemory reads (declared before it)
    OIIO::Filesystem::IOMemReader mMemory; ///< outlives mInput (declared before it)
    std::unique_ptr<OIIO::ImageInput> mInput;
    ImageSpec mSpec;
};

class Writer final : public ImageWriter {
  public:
    Writer(std::string path, std::unique_ptr<OIIO::ImageOutput> output, bool inMemory)
        : mPath(std::move(path)), mOutput(std::move(output)), mVecOutput(mBytes),
          mInMemory(inMemory) {}

    bool prepare(std::string& error) {
        if (mInMemory && !mOutput->set_ioproxy(&mVecOutput)) {
            error = "no in-memory output for '" + mPath + "': " + mOutput->geterror();
            return false;
        }
        return true;
    }

    std::string formatName() const override { return mOutput->format_name(); }
    bool supportsAlpha() const override { return mOutput->supports("alpha") != 0; }
    bool open(const ImageSpec& spec) override { return mOutput->open(mPath, oiioSpecOf(spec)); }
    bool writeScanline(int y, SampleType type, const void* data) override {
        return mOutput->write_scanline(y, 0, typeOf(type), data);
    }
    bool writeImage(SampleType type, const void* data) override {
        return mOutput->write_image(typeOf(type), data);
    }
    bool close() override { return mOutput->close(); }
    std::vector<uint8_t> takeBytes() override {
        std::vector<uint8_t> bytes(mBytes.begin(), mBytes.end());
        mBytes.clear();
        return bytes;
    }
    std::string error() override { return mOutput->geterror(); }

  private:
    std::string mPath;
    std::unique_ptr<OIIO::ImageOutput> mOutput;
    std::vector<unsigned char> mBytes;
    OIIO::Filesystem::IOVecOutput mVecOutput; ///< over mBytes (declared after it)
    bool mInMemory;
};

class OiioCodecs final : public Codecs {
  public:
    std::unique_ptr<ImageReader> openMemory(std::string_view format, std::span<const uint8_t> bytes,
                                            const ReadOptions& options,
                                            std::string& error) const override {
        auto reader = std::make_unique<Reader>(withoutMetadata(format, bytes));
        if (!reader->openMemory(format, options, error)) return nullptr;
        return reader;
    }

    std::unique_ptr<ImageReader> openFile(const std::string& path, const ReadOptions& options,
                                          std::string& error) const override {
        auto reader = std::make_unique<Reader>(std::vector<uint8_t>());
        if (!reader->openFile(path, options, error)) return nullptr;
        return reader;
    }

    std::unique_ptr<ImageWriter> create(const std::string& path, bool inMemory,
                                        std::string& error) const override {
        auto output = OIIO::ImageOutput::create(path);
        if (!output) {
            error = OIIO::geterror();
            return nullptr;
        }
        auto writer = std::make_unique<Writer>(path, std::move(output), inMemory);
        if (!writer->prepare(error)) return nullptr;
        return writer;
    }
};

} // namespace
} // namespace tessera::codec

extern "C" __attribute__((visibility("default"))) const tessera::codec::Codecs*
tessera_codecs_v1(int abiVersion) {
    static const tessera::codec::OiioCodecs codecs;
    return abiVersion == tessera::codec::kAbiVersion ? &codecs : nullptr;
}
