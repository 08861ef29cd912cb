// Validator rules for encoded images (PNG, JPEG, TIFF): the header is read, never the pixels,
// and must match the record and the limits.
#include "encoded_images.h"
#include "sample_lists.h"
#include "tessera/dl/image_format.h"

namespace tessera::dl {
namespace {

using tessera::testing::encodeCmykJpeg;
using tessera::testing::encodeImage;
using testing::expectInvalid;
using testing::simpleData;

std::vector<uint8_t> ramp(size_t n) {
    std::vector<uint8_t> v(n);
    for (size_t i = 0; i < n; ++i)
        v[i] = uint8_t(i * 29 + 3);
    return v;
}

Image encoded(ImageEncoding encoding, std::vector<uint8_t> file, uint32_t w, uint32_t h,
              uint32_t space, bool alpha = false) {
    Image im{w, h, space, alpha, false, false, std::move(file)};
    im.encoding = encoding;
    return im;
}

DisplayListData withImage(Image im) {
    auto d = simpleData();
    d.images.push_back(std::move(im));
    return d;
}

TEST(EncodedImageHeader, ReadsSizeChannelsAndDepth) {
    const auto png = encodeImage("png", 3, 2, 4, ramp(24), true);
    auto h = readEncodedImageHeader(ImageEncoding::kPng, png);
    ASSERT_TRUE(h.isOk()) << h.status().toString();
    EXPECT_EQ(h->width, 3u);
    EXPECT_EQ(h->height, 2u);
    EXPECT_EQ(h->colorComponents, 3u);
    EXPECT_TRUE(h->hasAlpha);
    EXPECT_EQ(h->bitsPerSample, 8u);
    EXPECT_EQ(h->decodedBytes(), 24u);

    const std::vector<uint16_t> wide(6, 40000);
    h = readEncodedImageHeader(ImageEncoding::kTiff, encodeImage("tiff", 2, 3, 1, wide.data(), 16));
    ASSERT_TRUE(h.isOk()) << h.status().toString();
    EXPECT_EQ(h->colorComponents, 1u);
    EXPECT_EQ(h->bitsPerSample, 16u);

    h = readEncodedImageHeader(ImageEncoding::kTiff,
                               encodeImage("tiff", 2, 2, 4, ramp(16), false, true));
    ASSERT_TRUE(h.isOk()) << h.status().toString();
    EXPECT_EQ(h->colorComponents, 4u);
    EXPECT_FALSE(h->hasAlpha); // OpenImageIO calls K the alpha channel of a separated TIFF

    h = readEncodedImageHeader(ImageEncoding::kJpeg,
                               encodeCmykJpeg(4, 2, std::vector<uint8_t>(32, 100)));
    ASSERT_TRUE(h.isOk()) << h.status().toString();
    EXPECT_EQ(h->colorComponents, 4u);
    EXPECT_TRUE(h->cmykJpeg);

    // The plugin is chosen by the encoding, not by sniffing: a PNG is not a TIFF.
    EXPECT_EQ(readEncodedImageHeader(ImageEncoding::kTiff, png).status().code(),
              ErrorCode::kInvalidArgument);
    EXPECT_EQ(readEncodedImageHeader(ImageEncoding::kPng, ramp(100)).status().code(),
              ErrorCode::kInvalidArgument);
    EXPECT_EQ(readEncodedImageHeader(ImageEncoding::kRaw, png).status().code(),
              ErrorCode::kInvalidArgument);
}

TEST(ValidateEncodedImage, FilesMatchingTheirRecordsAreValid) {
    const DisplayListData lists[] = {
        withImage(
            encoded(ImageEncoding::kPng, encodeImage("png", 2, 1, 1, ramp(2)), 2, 1, kDeviceGray)),
        withImage(encoded(ImageEncoding::kPng, encodeImage("png", 3, 2, 4, ramp(24), true), 3, 2,
                          kDeviceRGB, true)),
        withImage(encoded(ImageEncoding::kJpeg, encodeImage("jpeg", 8, 8, 3, ramp(192)), 8, 8,
                          kDeviceRGB)),
        withImage(encoded(ImageEncoding::kJpeg, encodeImage("jpeg", 8, 8, 1, ramp(64)), 8, 8,
                          kDeviceGray)),
        withImage(encoded(ImageEncoding::kJpeg, encodeCmykJpeg(4, 2, std::vector<uint8_t>(32, 100)),
                          4, 2, kDeviceCMYK)),
        withImage(encoded(ImageEncoding::kTiff, encodeImage("tiff", 2, 2, 4, ramp(16), false, true),
                          2, 2, kDeviceCMYK)),
        withImage(encoded(ImageEncoding::kTiff, encodeImage("tiff", 2, 2, 5, ramp(20), true, true),
                          2, 2, kDeviceCMYK, true)),
    };
    for (size_t i = 0; i < std::size(lists); ++i) {
        auto list = validate(lists[i]);
        EXPECT_TRUE(list.isOk()) << i << ": " << list.status().toString();
    }
    // An encoded stencil mask and soft mask: one gray channel.
    auto d = withImage(
        encoded(ImageEncoding::kPng, encodeImage("png", 2, 1, 1, ramp(2)), 2, 1, kDeviceGray));
    d.images[0].isMask = true;
    d.images[0].decode = {1, 0};
    d.images.push_back(
        encoded(ImageEncoding::kPng, encodeImage("png", 2, 1, 1, ramp(2)), 2, 1, kDeviceGray));
    d.images.push_back(Image{1, 1, kDeviceRGB, false, false, false, {1, 2, 3}});
    d.images[2].softMask = 1;
    auto list = validate(d);
    EXPECT_TRUE(list.isOk()) << list.status().toString();
}

TEST(ValidateEncodedImage, RecordMustSayWhatTheFileHolds) {
    const auto rgba = encodeImage("png", 3, 2, 4, ramp(24), true);
    const Image good = encoded(ImageEncoding::kPng, rgba, 3, 2, kDeviceRGB, true);
    auto bad = [&](auto mutate, ErrorCode code, const char* fragment) {
        Image im = good;
        mutate(im);
        expectInvalid(withImage(im), code, fragment);
    };
    const ErrorCode invalid = ErrorCode::kInvalidArgument;
    bad([](Image& im) { im.width = 2; }, invalid,
        "image 0: the file is 3 x 2, the image says 2 x 2");
    bad([](Image& im) { im.hasAlpha = false; }, invalid,
        "the file has 3 color components and alpha, the image says 3");
    bad([](Image& im) { im.space = kDeviceCMYK; }, invalid, "the file has 3 color components");
    bad([](Image& im) { im.encoding = ImageEncoding::kTiff; }, invalid,
        "tiff: not a readable tiff");
    bad([](Image& im) { im.pixels.resize(20); }, invalid, "png: not a readable png");
    bad([](Image& im) { im.pixels.clear(); }, invalid, "no file bytes for an encoded image");
    bad([](Image& im) { im.bitsPerComponent = 16; }, invalid, "leave it 8 for encoded images");
    bad([](Image& im) { im.decode = {0, 1}; }, invalid, "decode must be empty or have 6 values");
    // A CMYK JPEG is CMYK although OpenImageIO would hand out RGB.
    expectInvalid(
        withImage(encoded(ImageEncoding::kJpeg, encodeCmykJpeg(4, 2, std::vector<uint8_t>(32, 9)),
                          4, 2, kDeviceRGB)),
        invalid, "the file has 4 color components, the image says 3");
}

TEST(ValidateEncodedImage, SpaceIsADeviceOrIccSpace) {
    auto d = withImage(
        encoded(ImageEncoding::kPng, encodeImage("png", 2, 1, 1, ramp(2)), 2, 1, kDeviceGray));
    d.functions.push_back(testing::linearFunction(1, 4));
    d.colorSpaces.push_back({ColorSpaceKind::kSeparation, 1, {"Spot"}, kDeviceCMYK, 0, kNone});
    d.images[0].space = 3;
    expectInvalid(d, ErrorCode::kInvalidArgument,
                  "an encoded image's space must be a device or ICC");
}

TEST(ValidateEncodedImage, PixelsAreNotDecoded) {
    // A PNG whose compressed data is garbage still has a valid header: validation reads only
    // that (the renderer's decoder reports the rest, see image_decode_test).
    auto png = encodeImage("png", 16, 16, 3, ramp(768));
    const size_t idat = std::string(png.begin(), png.end()).find("IDAT");
    ASSERT_NE(idat, std::string::npos);
    for (size_t i = idat + 4; i < idat + 12; ++i)
        png[i] ^= 0x5A;
    auto list = validate(withImage(encoded(ImageEncoding::kPng, png, 16, 16, kDeviceRGB)));
    EXPECT_TRUE(list.isOk()) << list.status().toString();
}

// --- limits, at the limit and one past it -----------------------------------------------------

void expectLimit(const DisplayListData& atLimit, const DisplayListData& over, const Limits& l,
                 const std::string& fragment) {
    auto ok = validate(atLimit, l);
    EXPECT_TRUE(ok.isOk()) << ok.status().toString();
    expectInvalid(over, ErrorCode::kLimitExceeded, fragment, l);
}

TEST(ValidateEncodedImage, HeaderDimensionsAreLimitedBeforeTheRecordIsCompared) {
    // The record claims a size within the limit; the file's header says one past it.
    Limits l;
    l.maxImageDimension = 16;
    const Image atLimit =
        encoded(ImageEncoding::kPng, encodeImage("png", 16, 1, 1, ramp(16)), 16, 1, kDeviceGray);
    const Image over =
        encoded(ImageEncoding::kPng, encodeImage("png", 17, 1, 1, ramp(17)), 16, 1, kDeviceGray);
    expectLimit(withImage(atLimit), withImage(over), l,
                "image 0: maxImageDimension (16) exceeded: 17 pixels wide or high in the file's "
                "header");
    Limits p;
    p.maxImagePixels = 12;
    const Image pixelsAtLimit =
        encoded(ImageEncoding::kTiff, encodeImage("tiff", 4, 3, 1, ramp(12)), 4, 3, kDeviceGray);
    const Image pixelsOver =
        encoded(ImageEncoding::kTiff, encodeImage("tiff", 13, 1, 1, ramp(13)), 4, 3, kDeviceGray);
    expectLimit(withImage(pixelsAtLimit), withImage(pixelsOver), p,
                "maxImagePixels (12) exceeded: 13 pixels in the file's header");
}

TEST(ValidateEncodedImage, FileBytesCountTowardsMaxImageBytes) {
    // Noise compresses badly: the file is larger than its 3 × 8 × 8 decoded bytes.
    std::vector<uint8_t> noise(192);
    uint32_t state = 1;
    for (uint8_t& v : noise)
        v = uint8_t((state = state * 1103515245u + 12345u) >> 24);
    const auto file = encodeImage("png", 8, 8, 3, noise);
    ASSERT_GT(file.size(), 192u);
    const auto d = withImage(encoded(ImageEncoding::kPng, file, 8, 8, kDeviceRGB));
    Limits l;
    l.maxImageBytes = file.size();
    Limits under = l;
    under.maxImageBytes = file.size() - 1;
    auto ok = validate(d, l); // at the limit
    EXPECT_TRUE(ok.isOk()) << ok.status().toString();
    expectInvalid(d, ErrorCode::kLimitExceeded,
                  "maxImageBytes (" + std::to_string(file.size() - 1) +
                      ") exceeded: " + std::to_string(file.size()) + " image bytes in total",
                  under);
}

TEST(ValidateEncodedImage, DecodedBytesCountWhenLargerThanTheFile) {
    // 64 × 64 RGB zeros: a file of a few hundred bytes that decodes to 12,288.
    const auto file = encodeImage("png", 64, 64, 3, std::vector<uint8_t>(64 * 64 * 3));
    ASSERT_LT(file.size(), 1000u);
    const auto d = withImage(encoded(ImageEncoding::kPng, file, 64, 64, kDeviceRGB));
    Limits l;
    l.maxImageBytes = 12288;
    auto ok = validate(d, l);
    EXPECT_TRUE(ok.isOk()) << ok.status().toString();
    l.maxImageBytes = 12287;
    expectInvalid(d, ErrorCode::kLimitExceeded, "maxImageBytes (12287) exceeded: 12288", l);
}

} // namespace
} // namespace tessera::dl
