// NChannel (CMYK + spots) rendering on the CPU backend: channel routing, premultiplied ink at
// readback, complemented working storage, 8 vs 16 bit, groups, tiling, and the RGB path intact.
#include "render_helpers.h"
#include "tessera/render/color_manager.h"

#include <array>
#include <cmath>
#include <cstring>

namespace tessera::testing {
namespace {

constexpr uint32_t kSize = 64;

render::RenderOptions optionsFor(uint32_t width, uint32_t height) {
    render::RenderOptions options;
    options.width = width;
    options.height = height;
    options.threads = 1;
    return options;
}

render::NChannelImage renderN(const dl::DisplayList& list, std::vector<std::string> spots,
                              uint32_t depth = 8, uint32_t tileSize = 256, uint32_t threads = 1) {
    return renderCpuNChannel(list, kSize, kSize, std::move(spots), depth, tileSize, threads);
}

/// One DeviceCMYK rectangle.
dl::DisplayList cmykRect(float x, float y, float w, float h, std::array<float, 4> cmyk,
                         float alpha) {
    dl::DisplayListBuilder b({0, 0, float(kSize), float(kSize)});
    dl::PathBuilder rect;
    rect.rect(x, y, w, h);
    b.fillPath(b.addPath(rect), 0, dl::FillRule::kNonZero,
               b.addSolidPaint(dl::kDeviceCMYK, cmyk, alpha));
    auto list = b.build();
    EXPECT_TRUE(list.isOk()) << list.status().toString();
    return std::move(list).value();
}

/// Left half: DeviceCMYK (0.2, 0.4, 0.6, 0.1); right half: spot "Orange" at tint 0.75.
dl::DisplayList cmykAndSpotScene(float alpha = 1.0f) {
    dl::DisplayListBuilder b({0, 0, float(kSize), float(kSize)});
    dl::PathBuilder left, right;
    left.rect(0, 0, kSize / 2, kSize);
    right.rect(kSize / 2, 0, kSize / 2, kSize);
    const float cmyk[4] = {0.2f, 0.4f, 0.6f, 0.1f};
    b.fillPath(b.addPath(left), 0, dl::FillRule::kNonZero,
               b.addSolidPaint(dl::kDeviceCMYK, cmyk, alpha));
    const uint32_t orange = addSeparation(b, "Orange", {0, 0.5f, 1, 0});
    const float tint[1] = {0.75f};
    b.fillPath(b.addPath(right), 0, dl::FillRule::kNonZero, b.addSolidPaint(orange, tint, alpha));
    auto list = b.build();
    EXPECT_TRUE(list.isOk()) << list.status().toString();
    return std::move(list).value();
}

std::vector<float> pixel(const render::NChannelImage& image, uint32_t x, uint32_t y) {
    std::vector<float> out;
    for (uint32_t c = 0; c < image.channels(); ++c)
        out.push_back(image.sample(x, y, c));
    return out;
}

void expectPixel(const render::NChannelImage& image, uint32_t x, uint32_t y,
                 const std::vector<float>& expected, float tolerance) {
    const auto got = pixel(image, x, y);
    ASSERT_EQ(got.size(), expected.size());
    for (size_t c = 0; c < got.size(); ++c)
        EXPECT_NEAR(got[c], expected[c], tolerance)
            << image.channelName(uint32_t(c)) << " at " << x << "," << y;
}

TEST(NChannel, ProcessColorsPassThroughAndSpotsGoToTheirChannel) {
    const auto image = renderN(cmykAndSpotScene(), {"Orange"});
    ASSERT_EQ(image.channels(), 6u);
    EXPECT_EQ(image.channelName(4), "Orange");
    expectPixel(image, 10, 10, {0.2f, 0.4f, 0.6f, 0.1f, 0, 1}, 0.5f / 255);
    expectPixel(image, 50, 10, {0, 0, 0, 0, 0.75f, 1}, 0.5f / 255);
}

TEST(NChannel, ASpotWithoutAChannelGoesThroughItsAlternate) {
    const auto image = renderN(cmykAndSpotScene(), {});
    ASSERT_EQ(image.channels(), 5u);
    expectPixel(image, 50, 10, {0, 0.375f, 0.75f, 0, 1}, 0.5f / 255);
}

TEST(NChannel, ReadbackIsPremultipliedInkAndTransparentIsZero) {
    // Alpha 0.5: each channel holds alpha × ink (ink over white paper); alpha stays.
    const auto image = renderN(cmykRect(8, 8, 16, 16, {1, 0.5f, 0, 0.2f}, 0.5f), {"Unused"});
    expectPixel(image, 12, 12, {0.5f, 0.25f, 0, 0.1f, 0, 0.5f}, 1.0f / 255);
    expectPixel(image, 40, 40, {0, 0, 0, 0, 0, 0}, 0);
}

TEST(NChannel, OverlappingTransparentInksCompositeAsInkOverInk) {
    // Cyan 1 at alpha 0.6 over magenta 1 at alpha 1: C = 0.6, M = (1 − 0.6)·1 = 0.4, A = 1.
    dl::DisplayListBuilder b({0, 0, float(kSize), float(kSize)});
    dl::PathBuilder all;
    all.rect(0, 0, kSize, kSize);
    const float magenta[4] = {0, 1, 0, 0}, cyan[4] = {1, 0, 0, 0};
    b.fillPath(b.addPath(all), 0, dl::FillRule::kNonZero,
               b.addSolidPaint(dl::kDeviceCMYK, magenta));
    b.fillPath(b.addPath(all), 0, dl::FillRule::kNonZero,
               b.addSolidPaint(dl::kDeviceCMYK, cyan, 0.6f));
    const auto list = std::move(b.build()).value();
    expectPixel(renderN(list, {}), 5, 5, {0.6f, 0.4f, 0, 0, 1}, 1.0f / 255);
    expectPixel(renderN(list, {}, 16), 5, 5, {0.6f, 0.4f, 0, 0, 1}, 2.0f / 65535);
}

TEST(NChannel, GrayGoesToBlackOnly) {
    dl::DisplayListBuilder b({0, 0, float(kSize), float(kSize)});
    dl::PathBuilder all;
    all.rect(0, 0, kSize, kSize);
    const float gray[1] = {0.25f};
    b.fillPath(b.addPath(all), 0, dl::FillRule::kNonZero, b.addSolidPaint(dl::kDeviceGray, gray));
    const auto list = std::move(b.build()).value();
    expectPixel(renderN(list, {}), 5, 5, {0, 0, 0, 0.75f, 1}, 0.5f / 255);
}

TEST(NChannel, SixteenBitAgreesWithEightBitAndEdgesAreAntialiased) {
    dl::DisplayListBuilder b({0, 0, float(kSize), float(kSize)});
    dl::PathBuilder disc;
    disc.ellipse(32, 32, 20.3f, 17.7f);
    const float cmyk[4] = {0.1f, 0.9f, 0.3f, 0.05f};
    b.fillPath(b.addPath(disc), 0, dl::FillRule::kNonZero,
               b.addSolidPaint(dl::kDeviceCMYK, cmyk, 0.8f));
    const auto list = std::move(b.build()).value();
    const auto n8 = renderN(list, {}), n16 = renderN(list, {}, 16);
    uint32_t partial = 0;
    for (uint32_t y = 0; y < kSize; ++y)
        for (uint32_t x = 0; x < kSize; ++x) {
            const float a = n16.sample(x, y, 4);
            partial += a > 0.01f && a < 0.79f;
            for (uint32_t c = 0; c < 5; ++c)
                ASSERT_NEAR(n8.sample(x, y, c), n16.sample(x, y, c), 1.5f / 255) << x << "," << y;
        }
    EXPECT_GT(partial, 50u); // coverage reaches NChannel pixels as it does RGB ones
}

TEST(NChannel, TilesAndThreadsGiveIdenticalSamples) {
    const auto list = cmykAndSpotScene(0.7f);
    const auto reference = renderN(list, {"Orange"}, 16, 4096, 1);
    for (uint32_t tile : {16u, 40u})
        for (uint32_t threads : {1u, 2u}) {
            const auto image = renderN(list, {"Orange"}, 16, tile, threads);
            EXPECT_EQ(std::memcmp(image.data(), reference.data(), image.sizeBytes()), 0)
                << "tile " << tile << " threads " << threads;
        }
}

TEST(NChannel, GroupOpacityComposesInNChannel) {
    dl::DisplayListBuilder b({0, 0, float(kSize), float(kSize)});
    dl::Group group;
    group.opacity = 0.5f;
    b.beginGroup(b.addGroup(group));
    dl::PathBuilder all;
    all.rect(0, 0, kSize, kSize);
    const float yellow[4] = {0, 0, 1, 0};
    b.fillPath(b.addPath(all), 0, dl::FillRule::kNonZero, b.addSolidPaint(dl::kDeviceCMYK, yellow));
    b.endGroup();
    const auto list = std::move(b.build()).value();
    expectPixel(renderN(list, {}), 5, 5, {0, 0, 0.5f, 0, 0.5f}, 1.0f / 255);
}

TEST(NChannel, OneRendererServesLayoutsOfTheSameRowSize) {
    // 8 bits × (CMYK + 5 spots + alpha) and 16 bits × (CMYK + alpha) are both 10 bytes a pixel:
    // the renderer's cleared-pixel pattern must follow the layout, not the size.
    const auto list = cmykAndSpotScene(0.7f);
    auto renderer = cpu::createCpuRenderer(1);
    const std::vector<std::string> five = {"Orange", "S2", "S3", "S4", "S5"};
    render::NChannelImage wide8(kSize, kSize, five, 8), narrow16(kSize, kSize, {}, 16);
    ASSERT_TRUE(renderer->render(list, wide8.target(), optionsFor(kSize, kSize)).isOk());
    ASSERT_TRUE(renderer->render(list, narrow16.target(), optionsFor(kSize, kSize)).isOk());
    const auto fresh8 = renderN(list, five, 8), fresh16 = renderN(list, {}, 16);
    EXPECT_EQ(std::memcmp(wide8.data(), fresh8.data(), fresh8.sizeBytes()), 0);
    EXPECT_EQ(std::memcmp(narrow16.data(), fresh16.data(), fresh16.sizeBytes()), 0);
}

TEST(NChannel, PreparedListIsForOneLayout) {
    const auto list = cmykAndSpotScene();
    auto renderer = cpu::createCpuRenderer(1);
    render::RenderOptions options = optionsFor(kSize, kSize);
    auto prepared = renderer->prepare(list, options, {render::PixelFormat::kNChannel8, {"Orange"}});
    ASSERT_TRUE(prepared.isOk()) << prepared.status().toString();
    options.prepared = prepared->get();
    render::NChannelImage ok(kSize, kSize, {"Orange"}, 8), other(kSize, kSize, {}, 8);
    EXPECT_TRUE(renderer->render(list, ok.target(), options).isOk());
    EXPECT_EQ(renderer->render(list, other.target(), options).code(), ErrorCode::kInvalidArgument);
}

TEST(NChannel, TooManySpotsIsALimit) {
    const auto list = cmykAndSpotScene();
    std::vector<std::string> spots;
    for (size_t i = 0; i <= render::kMaxTargetSpots; ++i) {
        std::string name(1, 'S');
        name += std::to_string(i);
        spots.push_back(std::move(name));
    }
    render::NChannelImage image(8, 8, spots, 8);
    auto renderer = cpu::createCpuRenderer(1);
    EXPECT_EQ(renderer->render(list, image.target(), optionsFor(8, 8)).code(),
              ErrorCode::kLimitExceeded);
}

TEST(DisplaySpace, RgbOutputIsConvertedOnTheFinalPixels) {
    dl::DisplayListBuilder b({0, 0, float(kSize), float(kSize)});
    dl::PathBuilder all;
    all.rect(0, 0, kSize, kSize);
    const float gray[1] = {128.0f / 255.0f};
    b.fillPath(b.addPath(all), 0, dl::FillRule::kNonZero, b.addSolidPaint(dl::kDeviceGray, gray));
    const auto list = std::move(b.build()).value();
    auto renderer = cpu::createCpuRenderer(1);
    render::RgbaImage image(kSize, kSize);
    render::RenderOptions options = optionsFor(kSize, kSize);
    options.displaySpace = "Linear sRGB";
    ASSERT_TRUE(renderer->render(list, image.target(), options).isOk());
    EXPECT_NEAR(image.pixel(5, 5)[0], 55, 1); // sRGB 128 is 0.2159 linear
    EXPECT_EQ(image.pixel(5, 5)[3], 255);
    options.displaySpace = "sRGB";
    ASSERT_TRUE(renderer->render(list, image.target(), options).isOk());
    EXPECT_EQ(image.pixel(5, 5)[0], 128);
    options.displaySpace = "No Such Space";
    EXPECT_EQ(renderer->render(list, image.target(), options).code(), ErrorCode::kInvalidArgument);
    render::NChannelImage n(kSize, kSize, {}, 8);
    options.displaySpace = "Display P3";
    EXPECT_EQ(renderer->render(list, n.target(), options).code(), ErrorCode::kInvalidArgument);
}

TEST(NChannel, RgbOutputOfTheSameSceneStillRenders) {
    const auto image = renderCpu(cmykAndSpotScene(), kSize, kSize);
    EXPECT_GT(coveredArea(image), kSize * kSize * 0.99);
}

TEST(NChannel, TilesNothingTouchesAreWrittenTransparent) {
    // Small tiles: most of the output is tiles no command reaches, which take the empty-tile
    // path; they must be written (the target starts as garbage) and equal a one-tile render.
    const auto corner = cmykRect(5, 7, 9, 6, {0.3f, 0.1f, 0.9f, 0.2f}, 0.7f);
    for (uint32_t depth : {8u, 16u}) {
        const auto whole = renderN(corner, {"Orange"}, depth, 256);
        render::NChannelImage tiled(kSize, kSize, {"Orange"}, depth);
        std::memset(tiled.data(), 0xAB, tiled.sizeBytes());
        renderCpuInto(corner, tiled.target(), kSize, kSize, 1, 16);
        ASSERT_FALSE(HasFailure());
        EXPECT_EQ(std::memcmp(whole.data(), tiled.data(), whole.sizeBytes()), 0) << depth;
        expectPixel(tiled, 40, 40, {0, 0, 0, 0, 0, 0}, 0);
        expectPixel(tiled, 8, 9, {0.21f, 0.07f, 0.63f, 0.14f, 0, 0.7f}, 1.0f / 255);
    }
}

} // namespace
} // namespace tessera::testing
