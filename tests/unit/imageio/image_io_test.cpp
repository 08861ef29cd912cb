#include "tessera/imageio/alpha.h"
#include "tessera/imageio/image_io.h"

#include <gtest/gtest.h>
#include <OpenImageIO/imageio.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <unistd.h>

namespace tessera::imageio {
namespace {

namespace fs = std::filesystem;

/// A fresh directory under the system temp dir, removed at the end of the test.
class ImageIoTest : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        mDir = fs::temp_directory_path() /
               ("tessera_imageio_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
        fs::create_directories(mDir);
    }
    void TearDown() override { fs::remove_all(mDir); }
    std::string file(const std::string& name) const { return (mDir / name).string(); }

    fs::path mDir;
};

void setPixel(render::RgbaImage& image, uint32_t x, uint32_t y, uint8_t r, uint8_t g, uint8_t b,
              uint8_t a) {
    uint8_t* p = image.data() + (size_t(y) * image.width() + x) * 4;
    p[0] = r, p[1] = g, p[2] = b, p[3] = a;
}

void expectPixelNear(const render::RgbaImage& image, uint32_t x, uint32_t y,
                     std::array<int, 4> expected, int tolerance) {
    const uint8_t* p = image.pixel(x, y);
    for (int k = 0; k < 4; ++k)
        EXPECT_NEAR(int(p[k]), expected[k], tolerance) << "pixel " << x << "," << y << " ch " << k;
}

TEST(Alpha, Div255IsExactRounding) {
    for (uint32_t v = 0; v <= 255u * 255u; ++v)
        ASSERT_EQ(div255(v), uint32_t(std::lround(v / 255.0))) << v;
}

TEST(Alpha, UnpremultiplyIsExactRounding) {
    for (int a = 1; a < 256; ++a)
        for (int c = 0; c <= a; ++c)
            ASSERT_EQ(unpremultiply(uint8_t(c), uint8_t(a)), std::lround(c * 255.0 / a))
                << c << "/" << a;
    EXPECT_EQ(unpremultiply(200, 0), 0);
    EXPECT_EQ(unpremultiply(200, 100), 255); // out of gamut clamps
}

TEST(Alpha, PremultipliedRoundTripIsExact) {
    // straight = round(c·255/a), then round(straight·a/255) recovers c: |error| ≤ a/510 < ½.
    for (int a = 0; a < 256; ++a)
        for (int c = 0; c <= a; ++c)
            ASSERT_EQ(premultiply(unpremultiply(uint8_t(c), uint8_t(a)), uint8_t(a)), c)
                << c << "/" << a;
}

TEST(Alpha, PremultiplyPixelsZeroesTransparent) {
    uint8_t px[8] = {200, 100, 50, 0, 200, 100, 50, 128};
    premultiplyPixels(px, 2);
    EXPECT_EQ(px[0] + px[1] + px[2], 0);
    EXPECT_EQ(px[4], 100);
    EXPECT_EQ(px[5], 50);
    EXPECT_EQ(px[6], 25);
    EXPECT_EQ(px[7], 128);
}

TEST_F(ImageIoTest, PngRoundTripsOpaqueAndTranslucentPixels) {
    render::RgbaImage image(3, 2);
    setPixel(image, 0, 0, 255, 0, 0, 255);
    setPixel(image, 1, 0, 10, 20, 30, 255);
    setPixel(image, 2, 0, 64, 32, 0, 128);  // premultiplied: straight ≈ (127, 64, 0)
    setPixel(image, 0, 1, 1, 2, 3, 7);
    setPixel(image, 1, 1, 0, 0, 0, 0);
    setPixel(image, 2, 1, 100, 100, 100, 100);
    const std::string path = file("round_trip.png");
    ASSERT_TRUE(writeImage(path, image).isOk());

    auto back = readImage(path);
    ASSERT_TRUE(back.isOk()) << back.status().toString();
    ASSERT_EQ(back->width(), 3u);
    ASSERT_EQ(back->height(), 2u);
    for (uint32_t y = 0; y < 2; ++y)
        for (uint32_t x = 0; x < 3; ++x) {
            const uint8_t* p = image.pixel(x, y);
            expectPixelNear(*back, x, y, {p[0], p[1], p[2], p[3]}, 1);
        }
}

TEST_F(ImageIoTest, PngHoldsStraightAlpha) {
    render::RgbaImage image(1, 1);
    setPixel(image, 0, 0, 64, 32, 0, 128);
    const std::string path = file("straight.png");
    ASSERT_TRUE(writeImage(path, image).isOk());

    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    ASSERT_TRUE(in);
    uint8_t raw[4] = {};
    ASSERT_TRUE(in->read_image(0, 0, 0, 4, OIIO::TypeDesc::UINT8, raw));
    EXPECT_EQ(raw[0], 128); // round(64·255/128)
    EXPECT_EQ(raw[1], 64);
    EXPECT_EQ(raw[2], 0);
    EXPECT_EQ(raw[3], 128);
}

TEST_F(ImageIoTest, GrayPngReadsAsOpaqueRgb) {
    const std::string path = file("gray.png");
    {
        auto out = OIIO::ImageOutput::create(path);
        ASSERT_TRUE(out);
        OIIO::ImageSpec spec(2, 1, 1, OIIO::TypeDesc::UINT8);
        ASSERT_TRUE(out->open(path, spec));
        const uint8_t gray[2] = {17, 230};
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, gray));
        ASSERT_TRUE(out->close());
    }
    auto image = readImage(path);
    ASSERT_TRUE(image.isOk()) << image.status().toString();
    expectPixelNear(*image, 0, 0, {17, 17, 17, 255}, 0);
    expectPixelNear(*image, 1, 0, {230, 230, 230, 255}, 0);
}

TEST_F(ImageIoTest, TiffKeepsPremultipliedPixels) {
    render::RgbaImage image(2, 1);
    setPixel(image, 0, 0, 64, 32, 0, 128);
    setPixel(image, 1, 0, 3, 2, 1, 9);
    const std::string path = file("associated.tif");
    ASSERT_TRUE(writeImage(path, image).isOk());
    auto back = readImage(path);
    ASSERT_TRUE(back.isOk()) << back.status().toString();
    expectPixelNear(*back, 0, 0, {64, 32, 0, 128}, 0);
    expectPixelNear(*back, 1, 0, {3, 2, 1, 9}, 0);
}

TEST_F(ImageIoTest, SixteenBitGrayAlphaIsRoundedAndPremultiplied) {
    const std::string path = file("gray16.png");
    {
        auto out = OIIO::ImageOutput::create(path);
        ASSERT_TRUE(out);
        OIIO::ImageSpec spec(1, 1, 2, OIIO::TypeDesc::UINT16);
        spec.attribute("oiio:UnassociatedAlpha", 1);
        ASSERT_TRUE(out->open(path, spec));
        const uint16_t px[2] = {65535, 32896}; // gray 255, alpha 128 (32896 = 128·257)
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT16, px));
        ASSERT_TRUE(out->close());
    }
    auto image = readImage(path);
    ASSERT_TRUE(image.isOk()) << image.status().toString();
    expectPixelNear(*image, 0, 0, {128, 128, 128, 128}, 0);
}

TEST_F(ImageIoTest, JpegIsFlattenedOverWhite) {
    render::RgbaImage image(8, 8); // all transparent
    const std::string path = file("flat.jpg");
    ASSERT_TRUE(writeImage(path, image).isOk());
    auto back = readImage(path);
    ASSERT_TRUE(back.isOk()) << back.status().toString();
    expectPixelNear(*back, 4, 4, {255, 255, 255, 255}, 2);
}

TEST_F(ImageIoTest, MissingFileIsNotFound) {
    auto image = readImage(file("does_not_exist.png"));
    ASSERT_FALSE(image.isOk());
    EXPECT_EQ(image.status().code(), ErrorCode::kNotFound);
}

TEST_F(ImageIoTest, GarbageFileIsIoError) {
    const std::string path = file("garbage.png");
    FILE* f = std::fopen(path.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fputs("this is not a png", f);
    std::fclose(f);
    auto image = readImage(path);
    ASSERT_FALSE(image.isOk());
    EXPECT_EQ(image.status().code(), ErrorCode::kIo);
}

TEST_F(ImageIoTest, UnwritableDirectoryIsIoError) {
    render::RgbaImage image(1, 1);
    const Status status = writeImage(file("no/such/dir/out.png"), image);
    ASSERT_FALSE(status.isOk());
    EXPECT_EQ(status.code(), ErrorCode::kIo);
}

TEST_F(ImageIoTest, UnknownExtensionIsIoError) {
    render::RgbaImage image(1, 1);
    const Status status = writeImage(file("out.notaformat"), image);
    ASSERT_FALSE(status.isOk());
    EXPECT_EQ(status.code(), ErrorCode::kIo);
}

} // namespace
} // namespace tessera::imageio
