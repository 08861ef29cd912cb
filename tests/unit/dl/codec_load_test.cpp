// The codec module (tessera/codec): OpenImageIO is loaded when the first encoded image is read,
// not at start; the loader's errors name what went wrong.
#include "encoded_images.h"
#include "sample_lists.h"
#include "tessera/codec/load.h"
#include "tessera/dl/display_list.h"
#include "tessera/dl/image_format.h"

#include <fstream>
#include <gtest/gtest.h>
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

} // namespace
} // namespace tessera::codec
