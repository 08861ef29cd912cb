// render::decodeImage: raw rows of every bit depth, Decode arrays, PNG/JPEG/TIFF files (CMYK
// JPEG and TIFF included), soft masks resampled onto the image's grid, limits and bad files.
#include "encoded_images.h"
#include "soft_mask_resampler.h" // render_common private: combinedGridSize
#include "tessera/codec/load.h"
#include "tessera/dl/builder.h"
#include "tessera/render/image_decode.h"

#include <cmath>
#include <gtest/gtest.h>
#include <string>

namespace tessera::render {
namespace {

using testing::encodeCmykJpeg;
using testing::encodeImage;

/// A list holding `images` (none drawn: decodeImage reads records, not commands).
dl::DisplayList listOf(std::vector<dl::Image> images) {
    dl::DisplayListBuilder b({0, 0, 10, 10});
    for (dl::Image& im : images)
        b.addImage(std::move(im));
    auto list = b.build();
    EXPECT_TRUE(list.isOk()) << list.status().toString();
    if (!list.isOk()) std::abort();
    return std::move(list).value();
}

dl::Image raw(uint32_t w, uint32_t h, uint32_t space, uint32_t bits, std::vector<uint8_t> bytes,
              bool alpha = false) {
    dl::Image im{w, h, space, alpha, false, false, std::move(bytes)};
    im.bitsPerComponent = bits;
    return im;
}

dl::Image encoded(dl::ImageEncoding encoding, std::vector<uint8_t> file, uint32_t w, uint32_t h,
                  uint32_t space, bool alpha = false) {
    dl::Image im{w, h, space, alpha, false, false, std::move(file)};
    im.encoding = encoding;
    return im;
}

/// All rows of image `index` of `list`.
std::vector<float> allRows(const dl::DisplayList& list, uint32_t index = 0) {
    const dl::Image& im = list.data().images[index];
    auto decoded = decodeImage(list, im, list.limits());
    EXPECT_TRUE(decoded.isOk()) << decoded.status().toString();
    if (!decoded.isOk()) return {};
    std::vector<float> out(size_t{decoded->width()} * decoded->height() * decoded->channels());
    const Status status = decoded->readRows(0, decoded->height(), out.data());
    EXPECT_TRUE(status.isOk()) << status.toString();
    return out;
}

void expectNear(const std::vector<float>& actual, const std::vector<float>& expected,
                float tolerance = 1e-6f) {
    ASSERT_EQ(actual.size(), expected.size());
    for (size_t i = 0; i < actual.size(); ++i)
        EXPECT_NEAR(actual[i], expected[i], tolerance) << "sample " << i;
}

TEST(ImageDecode, OneBitRowsStartOnByteBoundaries) {
    // 10 × 2: each row is 2 bytes, the last 6 bits padding.
    const auto list =
        listOf({raw(10, 2, dl::kDeviceGray, 1, {0b10110000, 0b01000000, 0b01001111, 0b11111111})});
    expectNear(allRows(list), {1, 0, 1, 1, 0, 0, 0, 0, 0, 1, //
                               0, 1, 0, 0, 1, 1, 1, 1, 1, 1});
}

TEST(ImageDecode, TwoAndFourBitSamplesNormalizeTo2nMinus1) {
    const auto list = listOf({raw(5, 1, dl::kDeviceGray, 2, {0b00011011, 0b11000000}),
                              raw(1, 1, dl::kDeviceRGB, 4, {0x0F, 0x50})});
    expectNear(allRows(list, 0), {0, 1 / 3.0f, 2 / 3.0f, 1, 1});
    expectNear(allRows(list, 1), {0, 1, 5 / 15.0f});
}

TEST(ImageDecode, SixteenBitSamplesAreBigEndian) {
    const auto list = listOf(
        {raw(1, 1, dl::kDeviceRGB, 16, {0x12, 0x34, 0xFF, 0xFF, 0x00, 0x01, 0x80, 0x00}, true)});
    auto decoded = decodeImage(list, list.data().images[0], list.limits());
    ASSERT_TRUE(decoded.isOk());
    EXPECT_EQ(decoded->components(), 3u);
    EXPECT_TRUE(decoded->hasAlpha());
    expectNear(allRows(list), {0x1234 / 65535.0f, 1, 1 / 65535.0f, 0x8000 / 65535.0f});
}

TEST(ImageDecode, DecodeArraysMapColorButNotAlpha) {
    dl::Image inverted = raw(2, 1, dl::kDeviceRGB, 8, {0, 51, 255, 255, 0, 102, 128, 64}, true);
    inverted.decode = {1, 0, 0.2f, 0.8f, 0, 1};
    dl::Image mask = raw(8, 1, dl::kNone, 1, {0b11001010});
    mask.isMask = true;
    mask.decode = {1, 0}; // PDF's default for /ImageMask: 0 bits paint
    const auto list = listOf({inverted, mask});
    expectNear(allRows(list, 0),
               {1, 0.2f + 0.6f * 0.2f, 1, 1, //
                1, 0.2f + 0.6f * (102 / 255.0f), 128 / 255.0f, 64 / 255.0f},
               1e-6f);
    expectNear(allRows(list, 1), {0, 0, 1, 1, 0, 1, 0, 1});
}

TEST(ImageDecode, PngGrayRgbaAndSixteenBit) {
    const std::vector<uint8_t> rgba = {255, 0, 0, 255, 0, 255, 0, 128, 0, 0, 255, 0, 9, 9, 9, 9};
    const std::vector<uint16_t> wide = {0, 1, 40000, 65535};
    const auto list = listOf({
        encoded(dl::ImageEncoding::kPng, encodeImage("png", 2, 2, 4, rgba, true), 2, 2,
                dl::kDeviceRGB, true),
        encoded(dl::ImageEncoding::kPng, encodeImage("png", 4, 1, 1, wide.data(), 16), 4, 1,
                dl::kDeviceGray),
    });
    std::vector<float> expected;
    for (uint8_t v : rgba)
        expected.push_back(v / 255.0f);
    expectNear(allRows(list, 0), expected); // straight alpha, colors kept where alpha is 0
    expectNear(allRows(list, 1), {0, 1 / 65535.0f, 40000 / 65535.0f, 1});
}

TEST(ImageDecode, TiffRgbCmykAndAlpha) {
    const std::vector<uint8_t> cmyk = {0, 64, 128, 255, 10, 20, 30, 40};
    const std::vector<uint8_t> cmyka = {0, 64, 128, 255, 200, 10, 20, 30, 40, 50};
    const std::vector<uint8_t> rgba = {200, 100, 50, 128, 1, 2, 3, 255};
    const auto list = listOf({
        encoded(dl::ImageEncoding::kTiff, encodeImage("tiff", 2, 1, 4, cmyk, false, true), 2, 1,
                dl::kDeviceCMYK),
        encoded(dl::ImageEncoding::kTiff, encodeImage("tiff", 2, 1, 5, cmyka, true, true), 2, 1,
                dl::kDeviceCMYK, true),
        encoded(dl::ImageEncoding::kTiff, encodeImage("tiff", 2, 1, 4, rgba, true), 2, 1,
                dl::kDeviceRGB, true),
    });
    auto normalized = [](const std::vector<uint8_t>& v) {
        std::vector<float> f;
        for (uint8_t b : v)
            f.push_back(b / 255.0f);
        return f;
    };
    expectNear(allRows(list, 0), normalized(cmyk)); // the inks, not an RGB conversion
    expectNear(allRows(list, 1), normalized(cmyka));
    expectNear(allRows(list, 2), normalized(rgba));
}

TEST(ImageDecode, TiffWithAssociatedAlphaIsUnpremultiplied) {
    // 0.4 gray at alpha 0.5, stored premultiplied (ExtraSamples = associated alpha).
    const std::vector<uint8_t> bytes = {51, 128};
    std::vector<uint8_t> file;
    {
        auto codecs = codec::codecs();
        ASSERT_TRUE(codecs.isOk()) << codecs.status().toString();
        std::string why;
        auto writer = (*codecs)->create("m.tif", true, why);
        ASSERT_TRUE(writer) << why;
        codec::ImageSpec spec;
        spec.width = spec.height = 1;
        spec.channels = 2;
        spec.alphaChannel = 1;
        ASSERT_TRUE(writer->open(spec));
        // OIIO writes associated alpha unless told otherwise: these bytes go in as they are.
        ASSERT_TRUE(writer->writeImage(codec::SampleType::kUInt8, bytes.data()));
        ASSERT_TRUE(writer->close());
        file = writer->takeBytes();
    }
    const auto list =
        listOf({encoded(dl::ImageEncoding::kTiff, file, 1, 1, dl::kDeviceGray, true)});
    expectNear(allRows(list), {(51 / 255.0f) / (128 / 255.0f), 128 / 255.0f}, 1e-5f);
}

TEST(ImageDecode, JpegGrayAndRgb) {
    std::vector<uint8_t> gray(64), rgb(8 * 8 * 3);
    for (size_t i = 0; i < gray.size(); ++i)
        gray[i] = uint8_t(i * 3);
    for (size_t i = 0; i < rgb.size(); ++i)
        rgb[i] = uint8_t(i % 3 == 0 ? 200 : i % 3 == 1 ? 100 : 30);
    const auto list = listOf({
        encoded(dl::ImageEncoding::kJpeg, encodeImage("jpeg", 8, 8, 1, gray), 8, 8,
                dl::kDeviceGray),
        encoded(dl::ImageEncoding::kJpeg, encodeImage("jpeg", 8, 8, 3, rgb), 8, 8, dl::kDeviceRGB),
    });
    std::vector<float> g, c;
    for (uint8_t v : gray)
        g.push_back(v / 255.0f);
    for (uint8_t v : rgb)
        c.push_back(v / 255.0f);
    expectNear(allRows(list, 0), g, 4 / 255.0f); // lossy, at quality 100
    expectNear(allRows(list, 1), c, 4 / 255.0f);
}

TEST(ImageDecode, CmykJpegGivesTheInks) {
    std::vector<uint8_t> inks(4 * 2 * 4);
    for (size_t i = 0; i < inks.size(); ++i)
        inks[i] = uint8_t(i % 4 == 3 ? 40 : 220 - i * 6);
    const auto list = listOf(
        {encoded(dl::ImageEncoding::kJpeg, encodeCmykJpeg(4, 2, inks), 4, 2, dl::kDeviceCMYK)});
    std::vector<float> expected;
    for (uint8_t v : inks)
        expected.push_back(v / 255.0f);
    expectNear(allRows(list), expected, 4 / 255.0f);
}

TEST(ImageDecode, RowsCanBeReadAgainFromTheTop) {
    std::vector<uint8_t> gray(6 * 5);
    for (size_t i = 0; i < gray.size(); ++i)
        gray[i] = uint8_t(i * 8);
    std::vector<uint8_t> inks(6 * 5 * 4, 77);
    const auto list = listOf({
        encoded(dl::ImageEncoding::kPng, encodeImage("png", 6, 5, 1, gray), 6, 5, dl::kDeviceGray),
        encoded(dl::ImageEncoding::kJpeg, encodeCmykJpeg(6, 5, inks), 6, 5, dl::kDeviceCMYK),
    });
    for (uint32_t index : {0u, 1u}) {
        auto decoded = decodeImage(list, list.data().images[index], list.limits());
        ASSERT_TRUE(decoded.isOk()) << decoded.status().toString();
        const size_t rowFloats = size_t{decoded->width()} * decoded->channels();
        std::vector<float> late(rowFloats), early(rowFloats), again(rowFloats);
        ASSERT_TRUE(decoded->readRows(3, 1, late.data()).isOk());
        ASSERT_TRUE(decoded->readRows(1, 1, early.data()).isOk()); // backwards: restarts
        ASSERT_TRUE(decoded->readRows(3, 1, again.data()).isOk());
        EXPECT_EQ(late, again) << index;
        if (index == 0) {
            EXPECT_NEAR(early[0], gray[6] / 255.0f, 1e-6f);
        }
    }
}

TEST(ImageDecode, SoftMaskOfTheSameSizeMultipliesAlphaExactly) {
    dl::Image image = raw(2, 2, dl::kDeviceRGB, 8, std::vector<uint8_t>(12, 255));
    image.softMask = 1;
    dl::Image mask = raw(2, 2, dl::kDeviceGray, 8, {255, 128, 64, 0});
    const auto list = listOf({image, mask});
    auto decoded = decodeImage(list, list.data().images[0], list.limits());
    ASSERT_TRUE(decoded.isOk());
    EXPECT_TRUE(decoded->hasAlpha()); // gained from the soft mask
    EXPECT_EQ(decoded->channels(), 4u);
    expectNear(allRows(list), {1, 1, 1, 1, 1, 1, 1, 128 / 255.0f, //
                               1, 1, 1, 64 / 255.0f, 1, 1, 1, 0});
}

TEST(ImageDecode, SoftMaskMultipliesOwnAlphaAndHonoursItsDecode) {
    dl::Image image = raw(2, 1, dl::kDeviceGray, 8, {10, 128, 20, 255}, true);
    image.softMask = 1;
    dl::Image mask = raw(2, 1, dl::kDeviceGray, 1, {0b01000000});
    mask.decode = {1, 0}; // inverted: bit 0 → 1
    const auto list = listOf({image, mask});
    expectNear(allRows(list), {10 / 255.0f, 128 / 255.0f, 20 / 255.0f, 0});
}

TEST(ImageDecode, CoarserSoftMaskIsSpreadNearestOrInterpolated) {
    // A 2 × 1 mask [0, 1] over a 4 × 1 image: nearest (0, 0, 1, 1) unless the mask says
    // /Interpolate, then bilinear at pixel centres 1/8, 3/8, ... (0, 0.25, 0.75, 1; edges clamp).
    dl::Image image = raw(4, 1, dl::kDeviceGray, 8, std::vector<uint8_t>(4, 255));
    image.softMask = 1;
    dl::Image smoothImage = image;
    smoothImage.softMask = 3;
    dl::Image smooth = raw(2, 1, dl::kDeviceGray, 8, {0, 255});
    smooth.interpolate = true;
    const auto list = listOf({image, raw(2, 1, dl::kDeviceGray, 8, {0, 255}), smoothImage, smooth});
    expectNear(allRows(list, 0), {1, 0, 1, 0, 1, 1, 1, 1});
    expectNear(allRows(list, 2), {1, 0, 1, 0.25f, 1, 0.75f, 1, 1});
}

TEST(ImageDecode, FinerSoftMaskGivesTheGridAndTheImageIsSpreadOverIt) {
    // A 4 × 2 mask over a 2 × 1 image: the decoded grid is the mask's, each image sample
    // covering 2 × 2 of it; every mask value survives (PDF 32000-1 §11.6.5.3).
    dl::Image image = raw(2, 1, dl::kDeviceGray, 8, {100, 200});
    image.softMask = 1;
    const auto list =
        listOf({image, raw(4, 2, dl::kDeviceGray, 8, {255, 255, 0, 0, 255, 51, 0, 102})});
    auto decoded = decodeImage(list, list.data().images[0], list.limits());
    ASSERT_TRUE(decoded.isOk());
    EXPECT_EQ(decoded->width(), 4u);
    EXPECT_EQ(decoded->height(), 2u);
    const float a = 100 / 255.0f, b = 200 / 255.0f;
    expectNear(allRows(list), {a, 1, a, 1, b, 0, b, 0, //
                               a, 1, a, 51 / 255.0f, b, 0, b, 102 / 255.0f});
}

TEST(ImageDecode, CombinedGridKeepsBothImagesSampleEdges) {
    using detail::combinedGridSize;
    EXPECT_EQ(combinedGridSize(3, 64), 192u); // a common multiple within 4 × the larger
    EXPECT_EQ(combinedGridSize(64, 64), 64u);
    EXPECT_EQ(combinedGridSize(64, 32), 64u);
    EXPECT_EQ(combinedGridSize(100, 33), 100u); // a coarser mask: the image's own grid
    EXPECT_EQ(combinedGridSize(33, 100), 132u); // finer: the image's multiple above the mask's
    EXPECT_EQ(combinedGridSize(1, 32768), 32768u);
}

TEST(ImageDecode, CombinedGridAtThePixelLimitDecodesAndOneOverIsRefused) {
    // A 4 × 1 image over a 1 × 4 mask decodes on a 4 × 4 grid: 16 pixels.
    dl::Image image = raw(4, 1, dl::kDeviceGray, 8, std::vector<uint8_t>(4, 255));
    image.softMask = 1;
    const auto list = listOf({image, raw(1, 4, dl::kDeviceGray, 8, {0, 85, 170, 255})});
    dl::Limits limits = list.limits();
    limits.maxImagePixels = 16;
    auto atLimit = decodeImage(list, list.data().images[0], limits);
    ASSERT_TRUE(atLimit.isOk()) << atLimit.status().toString();
    EXPECT_EQ(atLimit->width(), 4u);
    EXPECT_EQ(atLimit->height(), 4u);
    limits.maxImagePixels = 15;
    auto over = decodeImage(list, list.data().images[0], limits);
    ASSERT_FALSE(over.isOk());
    EXPECT_EQ(over.status().code(), ErrorCode::kLimitExceeded);
    EXPECT_NE(over.status().message().find("needs a 4x4 grid, over maxImagePixels 15"),
              std::string::npos)
        << over.status().message();
}

TEST(ImageDecode, CombinedGridOverThePixelLimitIsLimitExceeded) {
    // 32768 × 1 over a 1 × 32768 mask would need a 32768² grid.
    dl::Image image = raw(32768, 1, dl::kDeviceGray, 8, std::vector<uint8_t>(32768, 255));
    image.softMask = 1;
    const auto list =
        listOf({image, raw(1, 32768, dl::kDeviceGray, 8, std::vector<uint8_t>(32768, 255))});
    auto decoded = decodeImage(list, list.data().images[0], list.limits());
    ASSERT_FALSE(decoded.isOk());
    EXPECT_EQ(decoded.status().code(), ErrorCode::kLimitExceeded);
    EXPECT_NE(decoded.status().message().find("maxImagePixels"), std::string::npos)
        << decoded.status().message();
}

TEST(ImageDecode, EncodedSoftMask) {
    dl::Image image = raw(2, 1, dl::kDeviceRGB, 8, {255, 0, 0, 0, 255, 0});
    image.softMask = 1;
    const auto list =
        listOf({image, encoded(dl::ImageEncoding::kPng, encodeImage("png", 2, 1, 1, {200, 50}), 2,
                               1, dl::kDeviceGray)});
    expectNear(allRows(list), {1, 0, 0, 200 / 255.0f, 0, 1, 0, 50 / 255.0f});
}

TEST(ImageDecode, TighterLimitsStopAFileBeforeItIsDecoded) {
    const auto list = listOf(
        {encoded(dl::ImageEncoding::kPng, encodeImage("png", 17, 1, 1, std::vector<uint8_t>(17)),
                 17, 1, dl::kDeviceGray)});
    dl::Limits limits;
    limits.maxImageDimension = 17;
    EXPECT_TRUE(decodeImage(list, list.data().images[0], limits).isOk());
    limits.maxImageDimension = 16;
    auto decoded = decodeImage(list, list.data().images[0], limits);
    ASSERT_FALSE(decoded.isOk());
    EXPECT_EQ(decoded.status().code(), ErrorCode::kLimitExceeded);
    EXPECT_NE(decoded.status().message().find("maxImageDimension (16) exceeded"),
              std::string::npos);
    limits = {};
    limits.maxImagePixels = 16;
    EXPECT_EQ(decodeImage(list, list.data().images[0], limits).status().code(),
              ErrorCode::kLimitExceeded);
}

TEST(ImageDecode, CorruptPixelDataIsAnErrorNotACrash) {
    // The header is fine (the validator accepts it); the compressed data is not.
    std::vector<uint8_t> noise(32 * 32 * 3);
    for (size_t i = 0; i < noise.size(); ++i)
        noise[i] = uint8_t(i * 131 + (i >> 5));
    auto png = encodeImage("png", 32, 32, 3, noise);
    const size_t idat = std::string(png.begin(), png.end()).find("IDAT");
    ASSERT_NE(idat, std::string::npos);
    for (size_t i = idat + 6; i < png.size() - 16; ++i)
        png[i] ^= 0xA5;
    std::vector<uint8_t> inks(64 * 64 * 4);
    for (size_t i = 0; i < inks.size(); ++i)
        inks[i] = uint8_t(i * 7 + (i >> 6));
    auto jpeg = encodeCmykJpeg(64, 64, inks);
    jpeg.resize(jpeg.size() * 3 / 4); // truncated: libjpeg pads with gray, a warning only
    const auto list = listOf({
        encoded(dl::ImageEncoding::kPng, png, 32, 32, dl::kDeviceRGB),
        encoded(dl::ImageEncoding::kJpeg, jpeg, 64, 64, dl::kDeviceCMYK),
    });
    auto decoded = decodeImage(list, list.data().images[0], list.limits());
    ASSERT_TRUE(decoded.isOk()) << decoded.status().toString();
    std::vector<float> rows(32 * 32 * 3);
    const Status status = decoded->readRows(0, 32, rows.data());
    EXPECT_EQ(status.code(), ErrorCode::kInvalidArgument) << status.toString();
    auto truncated = decodeImage(list, list.data().images[1], list.limits());
    ASSERT_TRUE(truncated.isOk()) << truncated.status().toString();
    std::vector<float> cmyk(64 * 64 * 4);
    EXPECT_TRUE(truncated->readRows(0, 64, cmyk.data()).isOk());
}

} // namespace
} // namespace tessera::render
