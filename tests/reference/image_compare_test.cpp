#include "image_compare.h"

#include <gtest/gtest.h>

namespace tessera::test {
namespace {

render::RgbaImage solid(uint32_t w, uint32_t h, uint8_t r, uint8_t g, uint8_t b, uint8_t a) {
    render::RgbaImage image(w, h);
    for (size_t i = 0; i < image.sizeBytes(); i += 4) {
        image.data()[i] = r, image.data()[i + 1] = g, image.data()[i + 2] = b;
        image.data()[i + 3] = a;
    }
    return image;
}

TEST(ImageCompare, IdenticalImagesHaveNoDifference) {
    const auto a = solid(4, 3, 10, 20, 30, 255);
    const DiffStats s = compare(a, a, 0, false);
    EXPECT_EQ(s.pixels, 12u);
    EXPECT_EQ(s.maxDelta, 0u);
    EXPECT_EQ(s.pixelsOver, 0u);
    EXPECT_DOUBLE_EQ(s.meanAbs, 0.0);
}

TEST(ImageCompare, MeanIsOverAllChannelsAndThresholdIsStrict) {
    auto a = solid(2, 1, 0, 0, 0, 255);
    auto b = solid(2, 1, 0, 0, 0, 255);
    b.data()[0] = 40; // pixel 0, red channel
    b.data()[5] = 32; // pixel 1, green channel: exactly the threshold, not over it
    const DiffStats s = compare(a, b, 32, false);
    EXPECT_EQ(s.maxDelta, 40u);
    EXPECT_EQ(s.pixelsOver, 1u);
    EXPECT_DOUBLE_EQ(s.meanAbs, (40.0 + 32.0) / 8.0);
    EXPECT_DOUBLE_EQ(s.fractionOver(), 0.5);
}

TEST(ImageCompare, OverWhiteHidesColorOfTransparentPixels) {
    // Over white, a fully transparent pixel is white; without it, it differs from white by 255.
    const auto clear = solid(1, 1, 0, 0, 0, 0);
    const auto white = solid(1, 1, 255, 255, 255, 255);
    EXPECT_EQ(compare(clear, white, 0, true).maxDelta, 0u);
    EXPECT_EQ(compare(clear, white, 0, false).maxDelta, 255u);
}

TEST(ImageCompare, OverWhiteCompositesPremultipliedColor) {
    // Half-transparent premultiplied black (0, 0, 0, 128) over white is 127 gray.
    const auto halfBlack = solid(1, 1, 0, 0, 0, 128);
    const auto gray = solid(1, 1, 127, 127, 127, 255);
    EXPECT_EQ(compare(halfBlack, gray, 0, true).maxDelta, 0u);
    const auto flat = flattenOverWhite(halfBlack);
    EXPECT_EQ(flat.pixel(0, 0)[0], 127);
    EXPECT_EQ(flat.pixel(0, 0)[3], 255);
}

TEST(ImageCompare, DiffImageMarksPixelsOverThresholdRed) {
    auto a = solid(2, 1, 255, 255, 255, 255);
    auto b = a;
    b.data()[4] = 0; // pixel 1 differs by 255 in red
    const auto diff = diffImage(a, b, 32, true);
    EXPECT_NE(diff.pixel(0, 0)[1], 0);  // gray, not red
    EXPECT_EQ(diff.pixel(1, 0)[0], 255);
    EXPECT_EQ(diff.pixel(1, 0)[1], 0);
    EXPECT_EQ(diff.pixel(1, 0)[3], 255);
}

TEST(ImageCompareDeathTest, SizeMismatchIsAContractBug) {
    EXPECT_DEATH(compare(solid(1, 1, 0, 0, 0, 0), solid(2, 1, 0, 0, 0, 0), 0, false), "");
}

} // namespace
} // namespace tessera::test
