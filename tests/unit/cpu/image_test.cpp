// Images and stencil masks on the CPU backend (PDF 32000-1 §8.9): orientation, nearest and
// bicubic magnification, box-filtered minification, alpha, masks, NChannel.
#include "render_helpers.h"

#include <cmath>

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

} // namespace
} // namespace tessera::testing
