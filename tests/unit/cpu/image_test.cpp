// Images and stencil masks on the CPU backend (PDF 32000-1 §8.9): orientation, nearest and
// bicubic magnification, box-filtered minification, alpha, masks, NChannel, bit depths, Decode
// arrays, soft masks (§11.6.5.3) and encoded files.
#include "encoded_images.h"
#include "render_helpers.h"

#include <cmath>
#include <cstring>

namespace tessera::testing {
namespace {

constexpr uint32_t kSize = 64;
/// The unit square onto the whole 64 × 64 output, image row 0 at the top (y = 1 of the square).
const dl::Affine kFullPage{64, 0, 0, -64, 0, 64};

dl::DisplayList imageList(dl::Image image, dl::Affine m = kFullPage, float alpha = 1.0f,
                          bool mask = false) {
    dl::DisplayListBuilder b({0, 0, float(kSize), float(kSize)});
    const uint32_t id = b.addImage(std::move(image));
    if (mask) {
        const float red[3] = {1, 0, 0};
        b.drawImageMask(id, b.addTransform(m), b.addSolidPaint(dl::kDeviceRGB, red, alpha));
    } else {
        uint32_t paint = dl::kNone;
        if (alpha != 1.0f) { // only the paint's alpha (and blend) apply to an image
            const float unused[3] = {0, 0, 0};
            paint = b.addSolidPaint(dl::kDeviceRGB, unused, alpha);
        }
        b.drawImage(id, b.addTransform(m), paint);
    }
    auto list = b.build();
    EXPECT_TRUE(list.isOk()) << list.status().toString();
    return std::move(list).value();
}

/// 2 × 2 RGB: red, green / blue, white (row 0 first).
dl::Image quadrants(bool interpolate) {
    dl::Image image;
    image.width = image.height = 2;
    image.space = dl::kDeviceRGB;
    image.interpolate = interpolate;
    image.pixels = {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255};
    return image;
}

TEST(Image, NearestShowsImagePixelsAsSquaresRowZeroOnTop) {
    const auto image = renderCpu(imageList(quadrants(false)), kSize, kSize);
    auto expect = [&](uint32_t x, uint32_t y, int r, int g, int b) {
        const uint8_t* p = image.pixel(x, y);
        EXPECT_EQ(p[0], r) << x << "," << y;
        EXPECT_EQ(p[1], g) << x << "," << y;
        EXPECT_EQ(p[2], b) << x << "," << y;
        EXPECT_EQ(p[3], 255) << x << "," << y;
    };
    expect(5, 5, 255, 0, 0);
    expect(31, 31, 255, 0, 0);
    expect(32, 5, 0, 255, 0);
    expect(5, 40, 0, 0, 255);
    expect(60, 60, 255, 255, 255);
}

TEST(Image, NearestTakesTheTexelBelowRightOfAPixelCentreOnATexelBoundary) {
    // The 2 × 2 image on 3 × 3 pixels: texel boundaries at 1.5 run through pixel (1, 1)'s
    // centre. It takes the quadrant below and to the right of it in device space, whatever the
    // image's orientation, not the side float rounding happens to pick.
    auto centre = [](const dl::Affine& m) {
        const auto image = renderCpu(imageList(quadrants(false), m), kSize, kSize);
        const uint8_t* p = image.pixel(1, 1);
        return std::vector<int>{p[0], p[1], p[2]};
    };
    EXPECT_EQ(centre({3, 0, 0, -3, 0, 3}), (std::vector<int>{255, 255, 255})); // upright: white
    EXPECT_EQ(centre({-3, 0, 0, 3, 3, 0}), (std::vector<int>{255, 0, 0}));     // mirrored both: red
    EXPECT_EQ(centre({0, 3, 3, 0, 0, 0}), (std::vector<int>{0, 255, 0}));      // transposed: green
}

TEST(Image, InterpolatedMagnificationIsSmooth) {
    const auto image = renderCpu(imageList(quadrants(true)), kSize, kSize);
    // Near the centre the four colors mix; far corners keep theirs.
    const uint8_t* centre = image.pixel(32, 32);
    EXPECT_GT(centre[0], 60);
    EXPECT_GT(centre[1], 60);
    EXPECT_GT(centre[2], 60);
    EXPECT_GT(image.pixel(1, 1)[0], 240);
    // Monotone from red to green along the top row's middle (no ringing past the ends).
    int previous = 256;
    for (uint32_t x = 4; x < 60; x += 4) {
        const int red = image.pixel(x, 2)[0];
        EXPECT_LE(red, previous + 2) << x;
        previous = red;
    }
}

TEST(Image, MinificationAveragesInsteadOfAliasing) {
    // A 256 × 256 one-pixel checkerboard drawn 32 × 32: every output pixel ≈ 50% gray.
    dl::Image board;
    board.width = board.height = 256;
    board.space = dl::kDeviceGray;
    board.pixels.resize(256 * 256);
    for (uint32_t y = 0; y < 256; ++y)
        for (uint32_t x = 0; x < 256; ++x)
            board.pixels[y * 256 + x] = (x + y) % 2 ? 255 : 0;
    const auto image = renderCpu(imageList(board, {32, 0, 0, -32, 0, 32}), kSize, kSize);
    for (uint32_t y = 2; y < 30; y += 3)
        for (uint32_t x = 2; x < 30; x += 3)
            EXPECT_NEAR(image.pixel(x, y)[0], 128, 3) << x << "," << y;
}

TEST(Image, AlphaChannelAndPaintAlphaPremultiply) {
    dl::Image image;
    image.width = image.height = 1;
    image.space = dl::kDeviceRGB;
    image.hasAlpha = true;
    image.pixels = {200, 100, 50, 128};
    const auto out = renderCpu(imageList(image, kFullPage, 0.5f), kSize, kSize);
    const uint8_t* p = out.pixel(20, 20);
    const double a = 128.0 / 255 * 0.5;
    EXPECT_NEAR(p[3], a * 255, 1.0);
    EXPECT_NEAR(p[0], 200 * a, 1.0);
    EXPECT_NEAR(p[2], 50 * a, 1.0);
}

TEST(Image, StencilMaskPaintsTheFillColorWhereSet) {
    dl::Image mask;
    mask.width = mask.height = 2;
    mask.isMask = true;
    mask.pixels = {255, 0, 0, 255};
    const auto out = renderCpu(imageList(mask, kFullPage, 1.0f, true), kSize, kSize);
    EXPECT_EQ(out.pixel(10, 10)[0], 255);
    EXPECT_EQ(out.pixel(10, 10)[3], 255);
    EXPECT_EQ(out.pixel(40, 10)[3], 0);
    EXPECT_EQ(out.pixel(50, 50)[3], 255);
}

TEST(Image, RotatedImageEdgesAreAntialiased) {
    const dl::Affine rotated = dl::Affine{40, 0, 0, -40, 0, 40}
                                   .then({0.8660254f, 0.5f, -0.5f, 0.8660254f, 0, 0})
                                   .then(dl::Affine::translate(24, 8));
    const auto out = renderCpu(imageList(quadrants(false), rotated), kSize, kSize);
    uint32_t partial = 0;
    for (uint32_t y = 0; y < kSize; ++y)
        for (uint32_t x = 0; x < kSize; ++x)
            partial += out.pixel(x, y)[3] > 0 && out.pixel(x, y)[3] < 255;
    EXPECT_GT(partial, 40u);
}

TEST(Image, CmykImageGoesToNChannelInks) {
    dl::Image image;
    image.width = image.height = 1;
    image.space = dl::kDeviceCMYK;
    image.pixels = {51, 102, 153, 204};
    const auto list = imageList(image);
    render::NChannelImage out(kSize, kSize, {}, 8);
    render::RenderOptions options;
    options.width = options.height = kSize;
    ASSERT_TRUE(cpu::createCpuRenderer(1)->render(list, out.target(), options).isOk());
    EXPECT_NEAR(out.sample(30, 30, 0), 0.2f, 1.0f / 255);
    EXPECT_NEAR(out.sample(30, 30, 3), 0.8f, 1.0f / 255);
    EXPECT_NEAR(out.sample(30, 30, 4), 1.0f, 1.0f / 255);
}

/// Draws image 0 of `images` (the others are there to be its soft mask) over the page.
dl::DisplayList imagesList(std::vector<dl::Image> images) {
    dl::DisplayListBuilder b({0, 0, float(kSize), float(kSize)});
    for (dl::Image& im : images)
        b.addImage(std::move(im));
    b.drawImage(0, b.addTransform(kFullPage));
    auto list = b.build();
    EXPECT_TRUE(list.isOk()) << list.status().toString();
    return std::move(list).value();
}

TEST(Image, OneBitStencilMaskWithInvertedDecodePaintsWhereBitsAreZero) {
    // PDF's /ImageMask default: 0 bits paint. In the display list, Decode [1 0] says so.
    dl::Image mask;
    mask.width = mask.height = 2;
    mask.isMask = true;
    mask.bitsPerComponent = 1;
    mask.decode = {1, 0};
    mask.pixels = {0b01000000, 0b10000000}; // row 0: paint, leave; row 1: leave, paint
    const auto out = renderCpu(imageList(mask, kFullPage, 1.0f, true), kSize, kSize);
    EXPECT_EQ(out.pixel(10, 10)[0], 255);
    EXPECT_EQ(out.pixel(10, 10)[3], 255);
    EXPECT_EQ(out.pixel(40, 10)[3], 0);
    EXPECT_EQ(out.pixel(10, 50)[3], 0);
    EXPECT_EQ(out.pixel(50, 50)[3], 255);
}

TEST(Image, SixteenBitSamples) {
    dl::Image image;
    image.width = 2;
    image.height = 1;
    image.space = dl::kDeviceRGB;
    image.bitsPerComponent = 16;
    image.pixels = {0xFF, 0xFF, 0x80, 0x00, 0x00, 0x00, 0x00, 0x00, 0x33, 0x33, 0xFF, 0xFF};
    const auto out = renderCpu(imageList(image), kSize, kSize);
    const uint8_t* left = out.pixel(10, 30);
    EXPECT_EQ(left[0], 255);
    EXPECT_NEAR(left[1], 128, 1);
    EXPECT_EQ(left[2], 0);
    const uint8_t* right = out.pixel(50, 30);
    EXPECT_EQ(right[0], 0);
    EXPECT_EQ(right[1], 51);
    EXPECT_EQ(right[2], 255);
    EXPECT_EQ(right[3], 255);
}

TEST(Image, SoftMaskMultipliesAlpha) {
    dl::Image image;
    image.width = 2;
    image.height = 1;
    image.space = dl::kDeviceRGB;
    image.hasAlpha = true;
    image.pixels = {255, 0, 0, 255, 0, 0, 255, 128};
    image.softMask = 1;
    dl::Image mask;
    mask.width = 2;
    mask.height = 1;
    mask.space = dl::kDeviceGray;
    mask.pixels = {255, 128};
    const auto out = renderCpu(imagesList({image, mask}), kSize, kSize);
    const uint8_t* left = out.pixel(10, 30);
    EXPECT_EQ(left[0], 255);
    EXPECT_EQ(left[3], 255);
    const uint8_t* right = out.pixel(50, 30); // 128/255 own alpha × 128/255 soft mask
    const double a = 128.0 / 255 * 128.0 / 255;
    EXPECT_NEAR(right[3], a * 255, 1.0);
    EXPECT_NEAR(right[2], a * 255, 1.0); // premultiplied blue
    EXPECT_EQ(right[0], 0);
}

TEST(Image, EncodedPngDrawsLikeRaw) {
    for (const bool alpha : {false, true}) {
        SCOPED_TRACE(alpha);
        const uint32_t channels = alpha ? 4 : 3;
        dl::Image raw;
        raw.width = 5;
        raw.height = 3;
        raw.space = dl::kDeviceRGB;
        raw.hasAlpha = alpha;
        raw.interpolate = true;
        raw.pixels.resize(5 * 3 * channels);
        for (size_t i = 0; i < raw.pixels.size(); ++i)
            raw.pixels[i] = uint8_t(i * 53 + 17);
        dl::Image png = raw;
        png.encoding = dl::ImageEncoding::kPng;
        png.pixels = encodeImage("png", 5, 3, channels, raw.pixels, alpha);
        const auto expected = renderCpu(imageList(raw), kSize, kSize);
        const auto actual = renderCpu(imageList(png), kSize, kSize);
        ASSERT_EQ(actual.sizeBytes(), expected.sizeBytes());
        EXPECT_EQ(std::memcmp(actual.data(), expected.data(), actual.sizeBytes()), 0);
    }
}

TEST(Image, CmykJpegGoesToNChannelInks) {
    const std::vector<uint8_t> inks = {51, 102, 153, 204};
    dl::Image image;
    image.width = image.height = 1;
    image.space = dl::kDeviceCMYK;
    image.encoding = dl::ImageEncoding::kJpeg;
    image.pixels = encodeCmykJpeg(1, 1, inks);
    const auto list = imageList(image);
    render::NChannelImage out(kSize, kSize, {}, 8);
    render::RenderOptions options;
    options.width = options.height = kSize;
    ASSERT_TRUE(cpu::createCpuRenderer(1)->render(list, out.target(), options).isOk());
    EXPECT_NEAR(out.sample(30, 30, 0), 0.2f, 3.0f / 255); // JPEG is lossy
    EXPECT_NEAR(out.sample(30, 30, 3), 0.8f, 3.0f / 255);
}

} // namespace
} // namespace tessera::testing
