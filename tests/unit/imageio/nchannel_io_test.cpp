#include "tessera/imageio/nchannel_io.h"

#include <OpenImageIO/imageio.h>
#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <iterator>
#include <set>
#include <string>
#include <tiffio.h>
#include <unistd.h>
#include <vector>

namespace tessera::imageio {
namespace {

namespace fs = std::filesystem;
using OIIO::TypeDesc;

/// A fresh directory under the system temp dir, removed at the end of the test.
class NChannelIoTest : public ::testing::Test {
  protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        mDir = fs::temp_directory_path() /
               ("tessera_nchannel_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
        fs::remove_all(mDir);
        fs::create_directories(mDir);
    }
    void TearDown() override { fs::remove_all(mDir); }
    std::string file(const std::string& name) const { return (mDir / name).string(); }
    std::set<std::string> filesInDir() const {
        std::set<std::string> names;
        for (const auto& entry : fs::directory_iterator(mDir))
            names.insert(entry.path().filename().string());
        return names;
    }

    fs::path mDir;
};

void setSample(render::NChannelImage& image, uint32_t x, uint32_t y, uint32_t c, uint32_t value) {
    const size_t i = (size_t(y) * image.width() + x) * image.channels() + c;
    if (image.depth() == 16) {
        const auto v = uint16_t(value);
        std::memcpy(image.data() + i * 2, &v, 2);
    } else {
        image.data()[i] = uint8_t(value);
    }
}

uint32_t sampleValue(const render::NChannelImage& image, uint32_t x, uint32_t y, uint32_t c) {
    const float maxValue = image.depth() == 16 ? 65535.0f : 255.0f;
    return uint32_t(image.sample(x, y, c) * maxValue + 0.5f);
}

/// An image whose every sample differs from its neighbours: channel c of pixel i.
render::NChannelImage patterned(uint32_t w, uint32_t h, std::vector<std::string> spots,
                                uint32_t depth) {
    render::NChannelImage image(w, h, std::move(spots), depth);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x)
            for (uint32_t c = 0; c < image.channels(); ++c) {
                const uint32_t i = y * w + x;
                setSample(image, x, y, c,
                          depth == 16 ? (i * 7919u + c * 4099u + 123u) % 65536u
                                      : (i * 31u + c * 17u + 5u) % 256u);
            }
    return image;
}

/// A file read back with OpenImageIO, channels as stored (oiio:RawColor: no CMYK → RGB).
struct RawImage {
    OIIO::ImageSpec spec;
    std::vector<uint32_t> values; ///< every sample, interleaved, in the file's own integer scale
};

RawImage readRaw(const std::string& path) {
    OIIO::ImageSpec config;
    config.attribute("oiio:RawColor", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    EXPECT_TRUE(in) << OIIO::geterror();
    if (!in) return {};
    RawImage raw{in->spec(), {}};
    const size_t count = size_t(raw.spec.width) * raw.spec.height * raw.spec.nchannels;
    if (raw.spec.format == TypeDesc::UINT16) {
        std::vector<uint16_t> buffer(count);
        EXPECT_TRUE(in->read_image(0, 0, 0, raw.spec.nchannels, TypeDesc::UINT16, buffer.data()));
        raw.values.assign(buffer.begin(), buffer.end());
    } else {
        std::vector<uint8_t> buffer(count);
        EXPECT_TRUE(in->read_image(0, 0, 0, raw.spec.nchannels, TypeDesc::UINT8, buffer.data()));
        raw.values.assign(buffer.begin(), buffer.end());
    }
    return raw;
}

/// The tags that describe inks, read with libtiff (OpenImageIO 2.4 reports neither InkSet nor
/// InkNames; it names the channels C, M, Y, K or ink0…).
struct InkTags {
    uint16_t photometric = 0, inkSet = 0, numberOfInks = 0, samplesPerPixel = 0, bits = 0;
    uint32_t tileWidth = 0, tileLength = 0;
    bool hasInkNames = false, hasPredictor = false;
    std::vector<std::string> inkNames;
    std::vector<uint8_t> icc;
};

int quietTiff(TIFF*, void*, const char*, const char*, va_list) { return 1; }

InkTags readInkTags(const std::string& path) {
    InkTags tags;
    TIFFOpenOptions* options = TIFFOpenOptionsAlloc();
    TIFFOpenOptionsSetErrorHandlerExtR(options, quietTiff, nullptr);
    TIFFOpenOptionsSetWarningHandlerExtR(options, quietTiff, nullptr);
    TIFF* tif = TIFFOpenExt(path.c_str(), "r", options);
    TIFFOpenOptionsFree(options);
    EXPECT_NE(tif, nullptr) << path;
    if (!tif) return tags;
    TIFFGetField(tif, TIFFTAG_PHOTOMETRIC, &tags.photometric);
    TIFFGetField(tif, TIFFTAG_INKSET, &tags.inkSet);
    TIFFGetField(tif, TIFFTAG_NUMBEROFINKS, &tags.numberOfInks);
    TIFFGetField(tif, TIFFTAG_SAMPLESPERPIXEL, &tags.samplesPerPixel);
    TIFFGetField(tif, TIFFTAG_BITSPERSAMPLE, &tags.bits);
    TIFFGetField(tif, TIFFTAG_TILEWIDTH, &tags.tileWidth);
    TIFFGetField(tif, TIFFTAG_TILELENGTH, &tags.tileLength);
    uint16_t predictor = 0;
    tags.hasPredictor = TIFFGetField(tif, TIFFTAG_PREDICTOR, &predictor) && predictor != 1;
    const char* names = nullptr;
    if (TIFFGetField(tif, TIFFTAG_INKNAMES, &names) && names) {
        tags.hasInkNames = true;
        for (uint16_t i = 0; i < tags.numberOfInks; ++i) {
            tags.inkNames.emplace_back(names);
            names += tags.inkNames.back().size() + 1;
        }
    }
    uint32_t iccBytes = 0;
    const uint8_t* icc = nullptr;
    if (TIFFGetField(tif, TIFFTAG_ICCPROFILE, &iccBytes, &icc) && icc)
        tags.icc.assign(icc, icc + iccBytes);
    TIFFClose(tif);
    return tags;
}

std::vector<uint8_t> fileBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<uint8_t> bytesOf(const std::string& text) { return {text.begin(), text.end()}; }

// ---- TIFF --------------------------------------------------------------------------------------

TEST_F(NChannelIoTest, Cmyk8TiffRoundTripsInksAndProfile) {
    const render::NChannelImage image = patterned(3, 2, {}, 8);
    const std::vector<uint8_t> icc = {'a', 'c', 's', 'p', 0, 1, 2, 255};
    const std::string path = file("cmyk8.tif");
    ASSERT_TRUE(writeNChannelTiff(path, image, icc).isOk());

    const RawImage raw = readRaw(path);
    ASSERT_EQ(raw.spec.nchannels, 4); // alpha dropped
    EXPECT_EQ(raw.spec.format, TypeDesc::UINT8);
    EXPECT_EQ(raw.spec.tile_width, int(kNChannelTiffTile));
    EXPECT_EQ(raw.spec.tile_height, int(kNChannelTiffTile));
    EXPECT_EQ(raw.spec.get_int_attribute("tiff:PhotometricInterpretation"), 5);
    EXPECT_EQ(raw.spec.channelnames, (std::vector<std::string>{"C", "M", "Y", "K"}));
    const OIIO::ParamValue* profile = raw.spec.find_attribute("ICCProfile");
    ASSERT_NE(profile, nullptr);
    const auto* profileBytes = static_cast<const uint8_t*>(profile->data());
    EXPECT_EQ(std::vector<uint8_t>(profileBytes, profileBytes + profile->type().size()), icc);
    for (uint32_t y = 0; y < 2; ++y)
        for (uint32_t x = 0; x < 3; ++x)
            for (uint32_t c = 0; c < 4; ++c)
                EXPECT_EQ(raw.values[(y * 3 + x) * 4 + c], sampleValue(image, x, y, c))
                    << x << "," << y << " ink " << c;

    EXPECT_EQ(raw.spec.get_string_attribute("compression"), "lzw");

    const InkTags tags = readInkTags(path);
    EXPECT_EQ(tags.photometric, PHOTOMETRIC_SEPARATED);
    EXPECT_FALSE(tags.hasPredictor); // MuPDF 1.21 misreads a 16-bit one; tiffsep has none
    EXPECT_EQ(tags.inkSet, INKSET_CMYK);
    EXPECT_FALSE(tags.hasInkNames); // TIFF 6.0: InkNames should not exist when InkSet is 1
    EXPECT_EQ(tags.icc, icc);
}

TEST_F(NChannelIoTest, Spot16TiffKeepsDepthNamesAndValues) {
    const std::vector<std::string> spots = {"PANTONE 123 C", "A/B"};
    const render::NChannelImage image = patterned(3, 2, spots, 16);
    const std::string path = file("spots16.tif");
    ASSERT_TRUE(writeNChannelTiff(path, image, {}).isOk());

    const RawImage raw = readRaw(path);
    ASSERT_EQ(raw.spec.nchannels, 6);
    EXPECT_EQ(raw.spec.format, TypeDesc::UINT16);
    EXPECT_EQ(raw.spec.tile_width, int(kNChannelTiffTile));
    EXPECT_EQ(raw.spec.find_attribute("ICCProfile"), nullptr);
    for (uint32_t y = 0; y < 2; ++y)
        for (uint32_t x = 0; x < 3; ++x)
            for (uint32_t c = 0; c < 6; ++c)
                EXPECT_EQ(raw.values[(y * 3 + x) * 6 + c], sampleValue(image, x, y, c))
                    << x << "," << y << " ink " << c;

    const InkTags tags = readInkTags(path);
    EXPECT_EQ(tags.photometric, PHOTOMETRIC_SEPARATED);
    EXPECT_EQ(tags.inkSet, INKSET_MULTIINK);
    EXPECT_EQ(tags.numberOfInks, 6);
    EXPECT_EQ(tags.samplesPerPixel, 6);
    EXPECT_EQ(tags.bits, 16);
    EXPECT_FALSE(tags.hasPredictor);
    EXPECT_EQ(tags.tileWidth, kNChannelTiffTile);
    EXPECT_EQ(tags.tileLength, kNChannelTiffTile);
    EXPECT_EQ(tags.inkNames, (std::vector<std::string>{"Cyan", "Magenta", "Yellow", "Black",
                                                       "PANTONE 123 C", "A/B"}));
    EXPECT_TRUE(tags.icc.empty());
}

TEST_F(NChannelIoTest, TiffSpansSeveralTiles) {
    // 257 × 2: a second tile column, padded; the values across the seam must survive.
    const render::NChannelImage image = patterned(kNChannelTiffTile + 1, 2, {"S"}, 8);
    const std::string path = file("tiles.tif");
    ASSERT_TRUE(writeNChannelTiff(path, image, {}).isOk());
    const RawImage raw = readRaw(path);
    ASSERT_EQ(raw.spec.width, int(kNChannelTiffTile + 1));
    ASSERT_EQ(raw.spec.nchannels, 5);
    for (uint32_t y = 0; y < 2; ++y)
        for (uint32_t x = kNChannelTiffTile - 1; x <= kNChannelTiffTile; ++x)
            for (uint32_t c = 0; c < 5; ++c)
                EXPECT_EQ(raw.values[(y * (kNChannelTiffTile + 1) + x) * 5 + c],
                          sampleValue(image, x, y, c));
}

TEST_F(NChannelIoTest, TiffRefusesNulInInkNameAndOverlongInkNames) {
    const render::NChannelImage nul(1, 1, {std::string("A\0B", 3)}, 8);
    EXPECT_EQ(writeNChannelTiff(file("nul.tif"), nul, {}).code(), ErrorCode::kInvalidArgument);
    // InkNames: "Cyan\0Magenta\0Yellow\0Black\0" is 26 bytes; a spot and its NUL fill the rest.
    const size_t fits = kMaxTiffInkNamesBytes - 26 - 1;
    const render::NChannelImage atLimit(1, 1, {std::string(fits, 'x')}, 8);
    ASSERT_TRUE(writeNChannelTiff(file("long.tif"), atLimit, {}).isOk());
    const InkTags tags = readInkTags(file("long.tif"));
    ASSERT_EQ(tags.inkNames.size(), 5u);
    EXPECT_EQ(tags.inkNames[4], std::string(fits, 'x'));
    const render::NChannelImage overLimit(1, 1, {std::string(fits + 1, 'x')}, 8);
    EXPECT_EQ(writeNChannelTiff(file("longer.tif"), overLimit, {}).code(),
              ErrorCode::kLimitExceeded);
    EXPECT_FALSE(fs::exists(file("nul.tif")));
    EXPECT_FALSE(fs::exists(file("longer.tif")));
}

TEST_F(NChannelIoTest, UnwritableTiffIsIoErrorNamingThePathAndQuiet) {
    const render::NChannelImage image = patterned(2, 2, {}, 8);
    const std::string path = file("no/such/dir/out.tif");
    ::testing::internal::CaptureStderr();
    const Status status = writeNChannelTiff(path, image, {});
    const std::string printed = ::testing::internal::GetCapturedStderr();
    ASSERT_FALSE(status.isOk());
    EXPECT_EQ(status.code(), ErrorCode::kIo);
    EXPECT_NE(status.message().find(path), std::string::npos) << status.message();
    EXPECT_NE(status.message().find("No such file or directory"), std::string::npos)
        << status.message();
    EXPECT_EQ(printed, "");
}

// ---- Limits shared by the writers --------------------------------------------------------------

TEST_F(NChannelIoTest, WritersRefuseEmptyImagesTooManyInksAndTooWideImages) {
    const render::NChannelImage empty(0, 3, {}, 8);
    EXPECT_EQ(writeNChannelTiff(file("e.tif"), empty, {}).code(), ErrorCode::kInvalidArgument);
    EXPECT_EQ(writeNChannelPam(file("e.pam"), empty).code(), ErrorCode::kInvalidArgument);
    EXPECT_EQ(writeSeparations(file("e"), empty).code(), ErrorCode::kInvalidArgument);

    std::vector<std::string> spots;
    for (uint32_t i = 0; i < kMaxNChannelInks - 4; ++i) {
        std::string name = std::to_string(i); // not "S" + …: gcc 12's false -Wrestrict
        name.insert(name.begin(), 'S');
        spots.push_back(name);
    }
    const render::NChannelImage atLimit(1, 1, spots, 8);
    EXPECT_TRUE(writeNChannelTiff(file("inks.tif"), atLimit, {}).isOk());
    EXPECT_TRUE(writeNChannelPam(file("inks.pam"), atLimit).isOk());
    spots.push_back("one too many");
    const render::NChannelImage overLimit(1, 1, spots, 8);
    EXPECT_EQ(writeNChannelTiff(file("over.tif"), overLimit, {}).code(), ErrorCode::kLimitExceeded);
    EXPECT_EQ(writeNChannelPam(file("over.pam"), overLimit).code(), ErrorCode::kLimitExceeded);
    EXPECT_EQ(writeSeparations(file("over"), overLimit).code(), ErrorCode::kLimitExceeded);

    const render::NChannelImage tooWide(kMaxNChannelSide + 1, 1, {}, 8); // 5 MiB
    EXPECT_EQ(writeNChannelTiff(file("wide.tif"), tooWide, {}).code(), ErrorCode::kLimitExceeded);
    EXPECT_EQ(writeNChannelPam(file("wide.pam"), tooWide).code(), ErrorCode::kLimitExceeded);
    EXPECT_EQ(writeSeparations(file("wide"), tooWide).code(), ErrorCode::kLimitExceeded);
}

// ---- PAM ---------------------------------------------------------------------------------------

TEST_F(NChannelIoTest, Cmyk8PamHasMutoolsHeaderAndStraightInk) {
    render::NChannelImage image(3, 1, {}, 8);
    const uint32_t px[3][5] = {{10, 20, 30, 40, 255}, // opaque: as is
                               {64, 0, 128, 1, 128},  // half: round(c·255/128)
                               {0, 0, 0, 0, 0}};      // transparent
    for (uint32_t x = 0; x < 3; ++x)
        for (uint32_t c = 0; c < 5; ++c)
            setSample(image, x, 0, c, px[x][c]);
    const std::string path = file("cmyk8.pam");
    ASSERT_TRUE(writeNChannelPam(path, image).isOk());

    // The header `mutool draw -c cmyka -o x.pam` (MuPDF 1.21) writes, byte for byte.
    std::vector<uint8_t> expected =
        bytesOf("P7\nWIDTH 3\nHEIGHT 1\nDEPTH 5\nMAXVAL 255\nTUPLTYPE CMYK_ALPHA\nENDHDR\n");
    for (const uint8_t b : {10, 20, 30, 40, 255, 128, 0, 255, 2, 128, 0, 0, 0, 0, 0})
        expected.push_back(b);
    EXPECT_EQ(fileBytes(path), expected);
}

TEST_F(NChannelIoTest, Spot16PamIsBigEndianDevN) {
    render::NChannelImage image(1, 1, {"Gold", "Silver"}, 16);
    const uint32_t px[7] = {0x1234, 0, 65535, 0x00FF, 0xFF00, 0x8000, 65535};
    for (uint32_t c = 0; c < 7; ++c)
        setSample(image, 0, 0, c, px[c]);
    const std::string path = file("spots16.pam");
    ASSERT_TRUE(writeNChannelPam(path, image).isOk());
    std::vector<uint8_t> expected =
        bytesOf("P7\nWIDTH 1\nHEIGHT 1\nDEPTH 7\nMAXVAL 65535\nTUPLTYPE DEVN_ALPHA\nENDHDR\n");
    for (const uint8_t b :
         {0x12, 0x34, 0x00, 0x00, 0xFF, 0xFF, 0x00, 0xFF, 0xFF, 0x00, 0x80, 0x00, 0xFF, 0xFF})
        expected.push_back(b);
    EXPECT_EQ(fileBytes(path), expected);
}

TEST_F(NChannelIoTest, Pam16UnpremultipliesWithRoundingAndClamps) {
    render::NChannelImage image(1, 1, {}, 16);
    const uint32_t px[5] = {1000, 32768, 40000, 0, 32768}; // alpha ½
    for (uint32_t c = 0; c < 5; ++c)
        setSample(image, 0, 0, c, px[c]);
    const std::string path = file("half16.pam");
    ASSERT_TRUE(writeNChannelPam(path, image).isOk());
    const std::vector<uint8_t> bytes = fileBytes(path);
    ASSERT_EQ(bytes.size(),
              bytesOf("P7\nWIDTH 1\nHEIGHT 1\nDEPTH 5\nMAXVAL 65535\nTUPLTYPE CMYK_ALPHA\n"
                      "ENDHDR\n")
                      .size() +
                  10);
    auto sampleAt = [&](size_t i) {
        const size_t at = bytes.size() - 10 + i * 2;
        return uint32_t(bytes[at]) << 8 | bytes[at + 1];
    };
    EXPECT_EQ(sampleAt(0), 2000u);  // round(1000·65535/32768) = round(1999.97)
    EXPECT_EQ(sampleAt(1), 65535u); // full ink
    EXPECT_EQ(sampleAt(2), 65535u); // above alpha: out of gamut, clamped
    EXPECT_EQ(sampleAt(3), 0u);
    EXPECT_EQ(sampleAt(4), 32768u);
}

TEST_F(NChannelIoTest, UnwritablePamIsIoErrorNamingThePath) {
    const render::NChannelImage image(1, 1, {}, 8);
    const std::string path = file("missing/out.pam");
    const Status status = writeNChannelPam(path, image);
    ASSERT_EQ(status.code(), ErrorCode::kIo);
    EXPECT_NE(status.message().find(path), std::string::npos) << status.message();
}

// ---- Separations -------------------------------------------------------------------------------

TEST(SeparationFileName, EscapesWhatGhostscriptEscapesAndControlBytes) {
    EXPECT_EQ(separationFileName("p", "Cyan"), "p(Cyan).tif");
    // As gs 10.0 -sDEVICE=tiffsep names them on this machine.
    EXPECT_EQ(separationFileName("out/p", "PANTONE 123 C"), "out/p(PANTONE 123 C).tif");
    EXPECT_EQ(separationFileName("p", "A/B"), "p(A%2FB).tif");
    EXPECT_EQ(separationFileName("p", "Ink(x)*?:|\"<>\\"), "p(Ink(x)*?%3A|\"<>%5C).tif");
    EXPECT_EQ(separationFileName("p", "%pct"), "p(%25pct).tif");
    EXPECT_EQ(separationFileName("p", "\xC3\xA9t\xC3\xA9"), "p(%C3%A9t%C3%A9).tif");
    EXPECT_EQ(separationFileName("p", std::string("N\0Z", 3)), "p(N%00Z).tif");
    EXPECT_EQ(separationFileName("p", "\x7F"), "p(%7F).tif");
    // Ghostscript keeps control bytes raw; we do not.
    EXPECT_EQ(separationFileName("p", "a\tb\nc\x1F"), "p(a%09b%0Ac%1F).tif");
    EXPECT_EQ(separationFileName("p", ".."), "p(..).tif");
    EXPECT_EQ(separationFileName("p", ""), "p().tif");
}

TEST_F(NChannelIoTest, Separations8AreInvertedGrayFilesPerInk) {
    const render::NChannelImage image = patterned(3, 2, {"PANTONE 123 C", "A/B"}, 8);
    ASSERT_TRUE(writeSeparations(file("page"), image).isOk());
    EXPECT_EQ(filesInDir(), (std::set<std::string>{"page(Cyan).tif", "page(Magenta).tif",
                                                   "page(Yellow).tif", "page(Black).tif",
                                                   "page(PANTONE 123 C).tif", "page(A%2FB).tif"}));
    for (uint32_t c = 0; c < image.inks(); ++c) {
        const std::string path = separationFileName(file("page"), image.channelName(c));
        const RawImage raw = readRaw(path);
        ASSERT_EQ(raw.spec.nchannels, 1);
        EXPECT_EQ(raw.spec.format, TypeDesc::UINT8);
        EXPECT_EQ(raw.spec.get_int_attribute("tiff:PhotometricInterpretation"), 1); // min-is-black
        EXPECT_EQ(raw.spec.get_string_attribute("compression"), "lzw");
        auto plane = readGrayPlane(path);
        ASSERT_TRUE(plane.isOk()) << plane.status().toString();
        ASSERT_EQ(plane->width, 3u);
        ASSERT_EQ(plane->height, 2u);
        for (uint32_t y = 0; y < 2; ++y)
            for (uint32_t x = 0; x < 3; ++x) {
                EXPECT_EQ(raw.values[y * 3 + x], 255u - sampleValue(image, x, y, c));
                EXPECT_EQ(plane->at(x, y), float(255u - sampleValue(image, x, y, c)) / 255.0f);
            }
    }
}

TEST_F(NChannelIoTest, Separations16AreInverted16BitGray) {
    const render::NChannelImage image = patterned(2, 2, {"Gold"}, 16);
    ASSERT_TRUE(writeSeparations(file("p16"), image).isOk());
    for (uint32_t c = 0; c < image.inks(); ++c) {
        const std::string path = separationFileName(file("p16"), image.channelName(c));
        const RawImage raw = readRaw(path);
        ASSERT_EQ(raw.spec.nchannels, 1);
        EXPECT_EQ(raw.spec.format, TypeDesc::UINT16);
        auto plane = readGrayPlane(path);
        ASSERT_TRUE(plane.isOk()) << plane.status().toString();
        for (uint32_t y = 0; y < 2; ++y)
            for (uint32_t x = 0; x < 2; ++x) {
                const uint32_t stored = 65535u - sampleValue(image, x, y, c);
                EXPECT_EQ(raw.values[y * 2 + x], stored);
                EXPECT_EQ(plane->at(x, y), float(stored) / 65535.0f);
            }
    }
}

TEST_F(NChannelIoTest, SeparationsRefuseDuplicateInksBeforeWritingAnything) {
    const render::NChannelImage twice(1, 1, {"Gold", "Gold"}, 8);
    EXPECT_EQ(writeSeparations(file("d"), twice).code(), ErrorCode::kInvalidArgument);
    const render::NChannelImage processName(1, 1, {"Cyan"}, 8);
    EXPECT_EQ(writeSeparations(file("d"), processName).code(), ErrorCode::kInvalidArgument);
    EXPECT_TRUE(filesInDir().empty());
}

TEST_F(NChannelIoTest, SeparationFileNameLimit) {
    // "s(" + name + ").tif" is 7 bytes around the name.
    const std::string fits(kMaxSeparationFileNameBytes - 7, 'n');
    EXPECT_TRUE(writeSeparations(file("s"), render::NChannelImage(1, 1, {fits}, 8)).isOk());
    const render::NChannelImage over(1, 1, {fits + "n"}, 8);
    EXPECT_EQ(writeSeparations(file("t"), over).code(), ErrorCode::kLimitExceeded);
    // An escaped byte counts three.
    const render::NChannelImage escaped(1, 1, {std::string(fits.size() - 2, 'n') + "/"}, 8);
    EXPECT_EQ(writeSeparations(file("u"), escaped).code(), ErrorCode::kLimitExceeded);
}

TEST_F(NChannelIoTest, UnwritableSeparationsAreIoErrorsNamingThePathAndQuiet) {
    const render::NChannelImage image(1, 1, {}, 8);
    const std::string prefix = file("absent/page");
    ::testing::internal::CaptureStderr();
    const Status status = writeSeparations(prefix, image);
    const std::string printed = ::testing::internal::GetCapturedStderr();
    ASSERT_EQ(status.code(), ErrorCode::kIo);
    EXPECT_NE(status.message().find(prefix + "(Cyan).tif"), std::string::npos) << status.message();
    EXPECT_EQ(printed, "");
}

// ---- Gray planes -------------------------------------------------------------------------------

void writeGray(const std::string& path, TypeDesc type, const void* pixels, int w, int h,
               int channels = 1) {
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out);
    ASSERT_TRUE(out->open(path, OIIO::ImageSpec(w, h, channels, type)));
    ASSERT_TRUE(out->write_image(type, pixels));
    ASSERT_TRUE(out->close());
}

TEST_F(NChannelIoTest, GrayPlaneReadsEightAndSixteenBitPng) {
    const uint8_t gray8[3] = {0, 128, 255};
    writeGray(file("g8.png"), TypeDesc::UINT8, gray8, 3, 1);
    auto plane8 = readGrayPlane(file("g8.png"));
    ASSERT_TRUE(plane8.isOk()) << plane8.status().toString();
    EXPECT_EQ(plane8->samples, (std::vector<float>{0.0f, 128 / 255.0f, 1.0f}));

    const uint16_t gray16[2] = {1, 65534};
    writeGray(file("g16.png"), TypeDesc::UINT16, gray16, 1, 2);
    auto plane16 = readGrayPlane(file("g16.png"));
    ASSERT_TRUE(plane16.isOk()) << plane16.status().toString();
    ASSERT_EQ(plane16->width, 1u);
    ASSERT_EQ(plane16->height, 2u);
    EXPECT_EQ(plane16->at(0, 0), 1 / 65535.0f);
    EXPECT_EQ(plane16->at(0, 1), 65534 / 65535.0f);
}

TEST_F(NChannelIoTest, GrayPlaneReadsMinIsWhiteAsWhiteIsOne) {
    const std::string path = file("miniswhite.tif");
    TIFF* tif = TIFFOpen(path.c_str(), "w");
    ASSERT_NE(tif, nullptr);
    TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, uint32_t(2));
    TIFFSetField(tif, TIFFTAG_IMAGELENGTH, uint32_t(1));
    TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, 8);
    TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, 1);
    TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISWHITE);
    TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, uint32_t(1));
    uint8_t row[2] = {0, 200};
    ASSERT_EQ(TIFFWriteScanline(tif, row, 0, 0), 1);
    TIFFClose(tif);
    auto plane = readGrayPlane(path);
    ASSERT_TRUE(plane.isOk()) << plane.status().toString();
    EXPECT_EQ(plane->samples, (std::vector<float>{1.0f, 55 / 255.0f}));
}

TEST_F(NChannelIoTest, GrayPlaneRefusesColorMissingAndGarbage) {
    const uint8_t rgb[3] = {1, 2, 3};
    writeGray(file("rgb.png"), TypeDesc::UINT8, rgb, 1, 1, 3);
    EXPECT_EQ(readGrayPlane(file("rgb.png")).status().code(), ErrorCode::kUnsupported);
    EXPECT_EQ(readGrayPlane(file("none.tif")).status().code(), ErrorCode::kNotFound);
    std::ofstream(file("junk.tif")) << "not a tiff";
    ::testing::internal::CaptureStderr();
    const Status junk = readGrayPlane(file("junk.tif")).status();
    EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
    EXPECT_EQ(junk.code(), ErrorCode::kIo);
    EXPECT_NE(junk.message().find(file("junk.tif")), std::string::npos) << junk.message();
}

TEST_F(NChannelIoTest, GrayPlaneRefusesImagesOverThePixelLimit) {
    // A gray TIFF of kMaxGrayPlanePixels + 16384 pixels with a 4-byte strip: the reader must
    // refuse it from the header, before allocating or decoding.
    const std::string path = file("huge.tif");
    TIFF* tif = TIFFOpen(path.c_str(), "w");
    ASSERT_NE(tif, nullptr);
    TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, uint32_t(16385));
    TIFFSetField(tif, TIFFTAG_IMAGELENGTH, uint32_t(16384));
    TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, 8);
    TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, 1);
    TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
    TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, uint32_t(16384));
    TIFFSetField(tif, TIFFTAG_COMPRESSION, COMPRESSION_ADOBE_DEFLATE);
    char stripBytes[4] = {}; // one raw strip: its contents are never decoded
    ASSERT_EQ(TIFFWriteRawStrip(tif, 0, stripBytes, sizeof stripBytes), 4);
    ASSERT_EQ(TIFFWriteDirectory(tif), 1);
    TIFFClose(tif);
    static_assert(16385ull * 16384ull > kMaxGrayPlanePixels);
    const Status status = readGrayPlane(path).status();
    EXPECT_EQ(status.code(), ErrorCode::kLimitExceeded) << status.toString();
}

} // namespace
} // namespace tessera::imageio
