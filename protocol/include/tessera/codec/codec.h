#pragma once
/// \file
/// Image file codecs behind a module loaded on first use. OpenImageIO brings 267 shared
/// libraries that take about 0.3 s to load and relocate, which every `tessera` process and
/// every test process paid at start, image or no image. Its adapter is a separate shared
/// object (`libtessera_codec_oiio.so`, protocol/codec_oiio/), loaded by tessera::codec::codecs()
/// the first time an encoded image is read or written; a process that never touches one never
/// loads OpenImageIO.
///
/// This header is the whole interface between the two sides: standard types only, no
/// OpenImageIO type and no Tessera type, so the module links nothing of Tessera. Both sides
/// are built together from one tree, so the C++ types (std::string, std::vector, virtual
/// calls, exceptions) cross the boundary as they do between two libraries of one program;
/// kAbiVersion names the layout, and the module's entry point carries it.
///
/// Errors are a false or null return with the reason in the reader's or writer's error() (or
/// the `error` argument). The module catches nothing: OpenImageIO's exceptions (bad_alloc,
/// fmt errors) reach the caller as they did when it was linked in, and every caller catches.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace tessera::codec {

/// Bumped whenever anything in this header changes layout or meaning.
inline constexpr int kAbiVersion = 2;

/// The module's entry point: `extern "C" const Codecs* tessera_codecs_v1(int abiVersion)`,
/// null when `abiVersion` is not the module's kAbiVersion.
inline constexpr const char* kEntryPoint = "tessera_codecs_v1";

/// Sample types of pixel data as read or written.
enum class SampleType : uint8_t { kUInt8, kUInt16, kFloat, kOther };

/// A header attribute by OpenImageIO's name ("jpeg:ColorSpace", "tiff:PhotometricInterpretation",
/// "oiio:UnassociatedAlpha", "compression", "XResolution", "ICCProfile" (bytes), ...).
struct Attribute {
    std::string name;
    std::variant<int, float, std::string, std::vector<uint8_t>> value;
};

/// An image file's layout: what a reader found, or what a writer is to write.
struct ImageSpec {
    int x = 0, y = 0; ///< the data window's origin (first scanline: y)
    int width = 0, height = 0, depth = 1;
    int channels = 0;
    int alphaChannel = -1; ///< the channel that is alpha, or -1
    /// A writer's channel names; empty = the library's for the channel count (R, G, B, A, ...).
    std::vector<std::string> channelNames;
    SampleType format = SampleType::kUInt8;
    std::string formatName = "uint8"; ///< the sample type as the library names it
    /// Integer, float, string and byte-array attributes (a reader's: those of the file's
    /// header).
    std::vector<Attribute> attributes;

    int intAttribute(std::string_view name, int fallback) const {
        for (const Attribute& a : attributes)
            if (a.name == name) {
                if (const int* v = std::get_if<int>(&a.value)) return *v;
            }
        return fallback;
    }
    std::string stringAttribute(std::string_view name) const {
        for (const Attribute& a : attributes)
            if (a.name == name) {
                if (const std::string* v = std::get_if<std::string>(&a.value)) return *v;
            }
        return {};
    }
    void set(std::string name, std::variant<int, float, std::string, std::vector<uint8_t>> value) {
        attributes.push_back({std::move(name), std::move(value)});
    }
};

/// How a reader opens a file.
struct ReadOptions {
    bool rawColor = false;          ///< CMYK TIFF stays CMYK (OpenImageIO's oiio:RawColor)
    bool unassociatedAlpha = false; ///< alpha stays as stored (oiio:UnassociatedAlpha)
    bool oneThread = false;         ///< decode on the calling thread only
};

/// One open image file. Not thread-safe; one thread at a time.
class ImageReader {
  public:
    virtual ~ImageReader() = default;
    virtual const ImageSpec& spec() const = 0;
    /// Scanlines [y0, y1) (file coordinates: spec().y is the first), every channel, as `type`.
    virtual bool readScanlines(int y0, int y1, SampleType type, void* out) = 0;
    /// The whole first subimage, every channel, as `type`.
    virtual bool readImage(SampleType type, void* out) = 0;
    /// The last failure's reason (and clears it).
    virtual std::string error() = 0;
};

/// One image file being written: open(), then scanlines or the whole image, then close().
class ImageWriter {
  public:
    virtual ~ImageWriter() = default;
    virtual std::string formatName() const = 0; ///< "png", "tiff", ...
    virtual bool supportsAlpha() const = 0;
    virtual bool open(const ImageSpec& spec) = 0;
    virtual bool writeScanline(int y, SampleType type, const void* data) = 0;
    virtual bool writeImage(SampleType type, const void* data) = 0;
    virtual bool close() = 0;
    /// An in-memory writer's file, once closed.
    virtual std::vector<uint8_t> takeBytes() = 0;
    virtual std::string error() = 0;
};

/// The codecs the module provides. Every function is thread-safe.
class Codecs {
  public:
    virtual ~Codecs() = default;
    /// A reader of `format` ("png", "jpeg", "tiff", "gif", "webp", ...) over a copy of `bytes`;
    /// null with the reason in `error` when the bytes do not open as that format. A PNG's,
    /// JPEG's or TIFF's metadata (ICC profiles, Exif, XMP, text) is dropped first: these bytes
    /// come from clients, and OpenImageIO 2.4's decoders of it read past their buffers on
    /// malformed input.
    virtual std::unique_ptr<ImageReader> openMemory(std::string_view format,
                                                    std::span<const uint8_t> bytes,
                                                    const ReadOptions& options,
                                                    std::string& error) const = 0;
    /// A reader of the file at `path`, its format found from its contents.
    virtual std::unique_ptr<ImageReader>
    openFile(const std::string& path, const ReadOptions& options, std::string& error) const = 0;
    /// A writer of `path`, the format chosen by its extension; in memory (takeBytes) when
    /// `inMemory`, and then nothing is written to disk.
    virtual std::unique_ptr<ImageWriter> create(const std::string& path, bool inMemory,
                                                std::string& error) const = 0;
};

} // namespace tessera::codec
