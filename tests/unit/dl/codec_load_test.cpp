// The codec module (tessera/codec): OpenImageIO is loaded when the first encoded image is read,
// not at start; the loader's errors name what went wrong.
#include "encoded_images.h"
#include "sample_lists.h"
#include "tessera/codec/load.h"
#include "tessera/dl/display_list.h"
#include "tessera/dl/image_format.h"

#include <fstream>
#include <gtest/gtest.h>
#include <iterator>
#include <string>

namespace tessera::codec {
namespace {

/// Whether a file whose path contains `name` is mapped into this process.
bool mapped(const std::string& name) {
    std::ifstream maps("/proc/self/maps");
    for (std::string line; std::getline(maps, line);)
        if (line.find(name) != std::string::npos) return true;
    return false;
}

TEST(CodecModule, OpenImageIoIsLoadedByTheFirstImageNotAtStart) {
    // CTest runs each test in a process of its own; a whole-binary run may have read an image.
    if (codecsLoaded()) GTEST_SKIP() << "an earlier test of this process read an image";
    EXPECT_FALSE(mapped("libOpenImageIO")) << "something links OpenImageIO at start";
    auto list = dl::validate(dl::testing::simpleData());
    ASSERT_TRUE(list.isOk()) << list.status().toString();
    EXPECT_FALSE(mapped("libOpenImageIO")) << "a list without images loaded OpenImageIO";
    EXPECT_FALSE(codecsLoaded());
    const auto png = tessera::testing::encodeImage("png", 2, 1, 3, std::vector<uint8_t>(6, 90));
    auto header = dl::readEncodedImageHeader(dl::ImageEncoding::kPng, png);
    ASSERT_TRUE(header.isOk()) << header.status().toString();
    EXPECT_EQ(header->width, 2u);
    EXPECT_TRUE(codecsLoaded());
    EXPECT_TRUE(mapped("libOpenImageIO"));
    EXPECT_TRUE(mapped(kModuleFileName));
}

TEST(CodecModule, AMissingModuleIsAnInternalErrorNamingIt) {
    auto codecs = loadCodecModule("/nonexistent/dir/libtessera_codec_oiio.so");
    ASSERT_FALSE(codecs.isOk());
    EXPECT_EQ(codecs.status().code(), ErrorCode::kInternal);
    EXPECT_NE(codecs.status().message().find("/nonexistent/dir/"), std::string::npos)
        << codecs.status().toString();
}

TEST(CodecModule, ALibraryWithoutTheEntryPointIsRefused) {
    auto codecs = loadCodecModule("libm.so.6");
    ASSERT_FALSE(codecs.isOk());
    EXPECT_EQ(codecs.status().code(), ErrorCode::kInternal);
    EXPECT_NE(codecs.status().message().find("not an image codec module"), std::string::npos)
        << codecs.status().toString();
}

TEST(CodecModule, TheBuiltModuleIsTheOneCodecsLoads) {
    const std::vector<std::string> candidates = codecModuleCandidates();
    ASSERT_FALSE(candidates.empty());
    auto built = loadCodecModule(candidates.back());
    ASSERT_TRUE(built.isOk()) << built.status().toString();
    auto codecs = codec::codecs();
    ASSERT_TRUE(codecs.isOk()) << codecs.status().toString();
    EXPECT_EQ(*built, *codecs);
}

std::vector<uint8_t> readFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(CodecModule, APngsMalformedIccProfileDoesNotReachOpenImageIo) {
    // tessera_svg_fuzz found this file: OpenImageIO 2.4's decode_icc_profile read past its
    // buffer on its iCCP chunk (a segfault in memcpy). The module drops PNG and JPEG metadata.
    const auto png = readFile(std::string(TESSERA_DL_TEST_DATA) + "/malformed-iccp.png");
    ASSERT_EQ(png.size(), 1309u);
    auto header = dl::readEncodedImageHeader(dl::ImageEncoding::kPng, png);
    ASSERT_TRUE(header.isOk()) << header.status().toString();
    EXPECT_EQ(header->width, 10u);
    EXPECT_EQ(header->height, 15u);
}

/// Whether the first directory of a little-endian classic TIFF has an entry for `tag`.
bool tiffHasTag(const std::vector<uint8_t>& f, uint32_t tag) {
    if (f.size() < 8 || f[0] != 'I') return false;
    auto u16 = [&](size_t at) { return uint32_t(f[at]) | uint32_t(f[at + 1]) << 8; };
    const size_t ifd = u16(4) | u16(6) << 16;
    if (ifd + 2 > f.size()) return false;
    for (uint32_t e = 0, n = u16(ifd); e < n && ifd + 2 + 12 * (e + 1) <= f.size(); ++e)
        if (u16(ifd + 2 + 12 * e) == tag) return true;
    return false;
}

TEST(CodecModule, DroppingMetadataKeepsThePixels) {
    // A PNG, a JPEG and a TIFF, each written with a description, Exif and an ICC profile,
    // decode to the same pixels, without them.
    auto codecs = codec::codecs();
    ASSERT_TRUE(codecs.isOk()) << codecs.status().toString();
    std::vector<uint8_t> samples(8 * 4 * 3);
    for (size_t i = 0; i < samples.size(); ++i) // two flat colors: JPEG keeps them to a level
        samples[i] = uint8_t((i / 3) % 8 < 4 ? 40 + 60 * (i % 3) : 200 - 50 * (i % 3));
    for (const std::string format : {"png", "jpeg", "tiff"}) {
        std::string why;
        auto writer = (*codecs)->create("memory." + format, true, why);
        ASSERT_TRUE(writer) << why;
        ImageSpec spec;
        spec.width = 8;
        spec.height = 4;
        spec.channels = 3;
        spec.set("ImageDescription", std::string("a description OpenImageIO stores as text"));
        spec.set("Exif:UserComment", std::string("and an Exif block"));
        if (format == "tiff") // libtiff stores any bytes; libpng and libjpeg check a profile
            spec.set("ICCProfile", std::vector<uint8_t>(200, 7));
        if (format == "jpeg") {
            spec.set("Compression", std::string("jpeg:100"));
            spec.set("jpeg:subsampling", std::string("4:4:4"));
        }
        ASSERT_TRUE(writer->open(spec));
        ASSERT_TRUE(writer->writeImage(SampleType::kUInt8, samples.data()));
        ASSERT_TRUE(writer->close());
        const std::vector<uint8_t> file = writer->takeBytes();
        if (format == "tiff") {
            ASSERT_TRUE(tiffHasTag(file, 34675)) << "no ICC profile tag written";
        }
        auto reader = (*codecs)->openMemory(format, file, {}, why);
        ASSERT_TRUE(reader) << why;
        if (format != "tiff") { // TIFF's description is a plain tag, kept
            EXPECT_TRUE(reader->spec().stringAttribute("ImageDescription").empty()) << format;
        }
        for (const Attribute& a : reader->spec().attributes)
            EXPECT_NE(a.name, "ICCProfile") << format;
        std::vector<uint8_t> decoded(samples.size());
        ASSERT_TRUE(reader->readImage(SampleType::kUInt8, decoded.data()));
        if (format != "jpeg") {
            EXPECT_EQ(decoded, samples) << format;
        } else { // lossy: near
            for (size_t i = 0; i < samples.size(); ++i)
                ASSERT_NEAR(decoded[i], samples[i], 8) << i;
        }
    }
}

} // namespace
} // namespace tessera::codec
