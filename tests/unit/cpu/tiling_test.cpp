// Tiling and threading must not change pixels: every tile size, thread count and region render
// gives the same bytes as one big tile on one thread.
#include "render_helpers.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>

namespace tessera::testing {
namespace {

dl::DisplayList starScene() {
    dl::DisplayListBuilder builder({0, 0, 300, 200});
    for (int i = 0; i < 12; ++i) {
        dl::PathBuilder p;
        const float cx = 25.0f + 23.3f * float(i), cy = 40.0f + 11.7f * float(i % 7);
        p.moveTo(cx, cy - 30)
            .lineTo(cx + 20, cy + 25)
            .lineTo(cx - 28, cy - 8)
            .lineTo(cx + 28, cy - 8)
            .lineTo(cx - 20, cy + 25)
            .close();
        const float color[3] = {float(i) / 12.0f, 0.5f, 1.0f - float(i) / 12.0f};
        builder.fillPath(builder.addPath(p), 0,
                         i % 2 ? dl::FillRule::kEvenOdd : dl::FillRule::kNonZero,
                         builder.addSolidPaint(dl::kDeviceRGB, color, 0.8f));
    }
    dl::PathBuilder clip;
    clip.ellipse(150, 100, 120, 80);
    builder.pushClipPath(builder.addPath(clip), 0, dl::FillRule::kNonZero);
    dl::PathBuilder band;
    band.rect(0, 90, 300, 20);
    const float black[3] = {0, 0, 0};
    builder.fillPath(builder.addPath(band), 0, dl::FillRule::kNonZero,
                     builder.addSolidPaint(dl::kDeviceRGB, black));
    builder.popClip();
    auto list = builder.build();
    EXPECT_TRUE(list.isOk()) << list.status().toString();
    return std::move(list).value();
}

/// Largest per-channel difference, and the number of bytes that differ at all.
std::pair<int, size_t> compareImages(const render::RgbaImage& a, const render::RgbaImage& b) {
    int maxDelta = 0;
    size_t differing = 0;
    for (size_t i = 0; i < a.sizeBytes(); ++i) {
        const int d = std::abs(int(a.data()[i]) - int(b.data()[i]));
        maxDelta = std::max(maxDelta, d);
        differing += d != 0;
    }
    return {maxDelta, differing};
}

TEST(Tiling, ThreadCountsGiveIdenticalPixels) {
    const auto list = starScene();
    for (uint32_t tile : {16u, 64u, 100u}) {
        const auto reference = renderCpu(list, 300, 200, 1, tile);
        EXPECT_GT(coveredArea(reference), 1000.0);
        for (uint32_t threads : {2u, 3u}) {
            const auto image = renderCpu(list, 300, 200, threads, tile);
            EXPECT_EQ(0, std::memcmp(image.data(), reference.data(), reference.sizeBytes()))
                << "tile " << tile << " threads " << threads;
        }
    }
}

/// The star scene inside a non-isolated Multiply group at 0.6 over a backdrop, then a knockout
/// group of two overlapping CMYK discs and a spot: paints that read the backdrop they draw on.
dl::DisplayList groupScene() {
    dl::DisplayListBuilder b({0, 0, 300, 200});
    dl::PathBuilder backdrop;
    backdrop.rect(10, 10, 280, 180);
    const float gray[1] = {0.7f};
    b.fillPath(b.addPath(backdrop), 0, dl::FillRule::kNonZero,
               b.addSolidPaint(dl::kDeviceGray, gray));
    dl::Group multiply;
    multiply.blend = dl::BlendMode::kMultiply;
    multiply.opacity = 0.6f;
    b.beginGroup(b.addGroup(multiply));
    for (int i = 0; i < 8; ++i) {
        dl::PathBuilder p;
        p.ellipse(30.0f + 33.0f * float(i), 60.0f + 9.0f * float(i % 3), 26, 34);
        const float color[3] = {float(i) / 8.0f, 0.3f, 1.0f - float(i) / 8.0f};
        b.fillPath(b.addPath(p), 0, dl::FillRule::kNonZero,
                   b.addSolidPaint(dl::kDeviceRGB, color, 0.8f));
    }
    b.endGroup();
    dl::Group knockout;
    knockout.knockout = true;
    knockout.isolated = true;
    b.beginGroup(b.addGroup(knockout));
    const float cyan[4] = {0.9f, 0.1f, 0, 0.05f}, magenta[4] = {0, 0.8f, 0.2f, 0};
    dl::PathBuilder left, right;
    left.ellipse(120, 140, 50, 40);
    right.ellipse(170, 140, 50, 40);
    b.fillPath(b.addPath(left), 0, dl::FillRule::kNonZero,
               b.addSolidPaint(dl::kDeviceCMYK, cyan, 0.7f));
    b.fillPath(b.addPath(right), 0, dl::FillRule::kNonZero,
               b.addSolidPaint(dl::kDeviceCMYK, magenta, 0.5f));
    b.endGroup();
    const uint32_t orange = addSeparation(b, "Orange", {0, 0.5f, 1, 0});
    const float tint[1] = {0.6f};
    dl::PathBuilder band;
    band.rect(0, 20, 300, 12);
    b.fillPath(b.addPath(band), 0, dl::FillRule::kNonZero, b.addSolidPaint(orange, tint, 0.9f));
    auto list = b.build();
    EXPECT_TRUE(list.isOk()) << list.status().toString();
    return std::move(list).value();
}

TEST(Tiling, TilesOfASharedTargetMatchTilesDrawnInPlace) {
    // One thread draws each tile in the target; several draw theirs in their own buffers and
    // copy them out (TileRenderer's sharedTarget). The bytes must not tell the two apart, in
    // every format, with a display transform, for paints that read their backdrop.
    const auto list = groupScene();
    auto render = [&](render::PixelFormat format, uint32_t threads, uint32_t tile,
                      const std::string& displaySpace) {
        const bool rgb = format == render::PixelFormat::kRgba8Premultiplied;
        render::RgbaImage rgba(rgb ? 300 : 0, rgb ? 200 : 0);
        render::NChannelImage inks(rgb ? 0 : 300, rgb ? 0 : 200, {"Orange"},
                                   format == render::PixelFormat::kNChannel16 ? 16 : 8);
        auto renderer = cpu::createCpuRenderer(threads);
        render::RenderOptions options;
        options.width = 300;
        options.height = 200;
        options.tileSize = tile;
        options.threads = threads;
        options.displaySpace = displaySpace;
        const Status status = renderer->render(list, rgb ? rgba.target() : inks.target(), options);
        EXPECT_TRUE(status.isOk()) << status.toString();
        return rgb ? std::vector<uint8_t>(rgba.data(), rgba.data() + rgba.sizeBytes())
                   : std::vector<uint8_t>(inks.data(), inks.data() + inks.sizeBytes());
    };
    const struct {
        render::PixelFormat format;
        std::string displaySpace;
    } cases[] = {{render::PixelFormat::kRgba8Premultiplied, ""},
                 {render::PixelFormat::kRgba8Premultiplied, "Linear sRGB"},
                 {render::PixelFormat::kNChannel8, ""},
                 {render::PixelFormat::kNChannel16, ""}};
    for (const auto& c : cases)
        for (uint32_t tile : {16u, 40u, 256u}) {
            const auto inPlace = render(c.format, 1, tile, c.displaySpace);
            const auto shared = render(c.format, 2, tile, c.displaySpace);
            EXPECT_NE(std::count(inPlace.begin(), inPlace.end(), 0),
                      std::ptrdiff_t(inPlace.size()));
            EXPECT_TRUE(inPlace == shared) << "format " << int(c.format) << " tile " << tile
                                           << " display '" << c.displaySpace << "'";
        }
}

TEST(Tiling, TileSizesAgreeToOneLevel) {
    // Clipping an edge at a tile border changes float rounding, so a coverage that lands on
    // a rounding boundary may move by one level; nothing more.
    const auto list = starScene();
    const auto reference = renderCpu(list, 300, 200, 1, 4096);
    for (uint32_t tile : {16u, 64u, 100u, 256u}) {
        const auto [maxDelta, differing] =
            compareImages(renderCpu(list, 300, 200, 2, tile), reference);
        EXPECT_LE(maxDelta, 1) << "tile " << tile;
        EXPECT_LE(differing, reference.sizeBytes() / 1000) << "tile " << tile;
    }
}

TEST(Tiling, RegionRenderEqualsCropOfFullRender) {
    const auto list = starScene();
    const auto full = renderCpu(list, 300, 200, 2, 64);
    auto renderer = cpu::createCpuRenderer(2);
    render::RgbaImage part(97, 61);
    render::RenderOptions options;
    options.width = 300;
    options.height = 200;
    options.region = {113, 71, 97, 61};
    options.tileSize = 32;
    ASSERT_TRUE(renderer->render(list, part.target(), options).isOk());
    render::RgbaImage crop(97, 61);
    for (uint32_t y = 0; y < 61; ++y)
        std::memcpy(crop.data() + y * 97 * 4, full.pixel(113, y + 71), 97 * 4);
    const auto [maxDelta, differing] = compareImages(part, crop);
    EXPECT_LE(maxDelta, 1);
    EXPECT_LE(differing, crop.sizeBytes() / 1000);
    EXPECT_GT(coveredArea(part), 100.0);
}

TEST(Tiling, ReusedGeometryGivesTheSamePixelsAsAFreshRenderer) {
    // One renderer, as a daemon worker uses it: the same list region by region (geometry is
    // reused), then another transform and another list (geometry must be rebuilt).
    const auto stars = starScene();
    dl::PathBuilder box;
    box.rect(10, 10, 280, 180);
    const auto other = fillList(box, dl::FillRule::kNonZero, 1, 0, 0, 300, 200);
    auto renderer = cpu::createCpuRenderer(1);
    auto renderRegionWith = [](render::Renderer& r, const dl::DisplayList& list,
                               render::PixelRect region, dl::Affine m) {
        render::RgbaImage image(region.width, region.height);
        render::RenderOptions options;
        options.width = 300;
        options.height = 200;
        options.region = region;
        options.pageToDevice = m;
        options.tileSize = region.width;
        EXPECT_TRUE(r.render(list, image.target(), options).isOk());
        return image;
    };
    const dl::Affine scaled{2, 0, 0, 2, -50, -20};
    for (int pass = 0; pass < 2; ++pass) {
        for (const auto& [list, m] : {std::pair{&stars, dl::Affine{}}, std::pair{&stars, scaled},
                                      std::pair{&other, dl::Affine{}}}) {
            for (uint32_t y = 0; y < 200; y += 100)
                for (uint32_t x = 0; x < 300; x += 150) {
                    const render::PixelRect region{int32_t(x), int32_t(y), 150, 100};
                    const auto reused = renderRegionWith(*renderer, *list, region, m);
                    const auto fresh =
                        renderRegionWith(*cpu::createCpuRenderer(1), *list, region, m);
                    ASSERT_EQ(std::memcmp(reused.data(), fresh.data(), fresh.sizeBytes()), 0)
                        << "pass " << pass << " region " << x << "," << y;
                }
        }
    }
}

TEST(Tiling, PreparedListIsSharedByRenderersAndTiles) {
    // As the daemon does: one renderer prepares, two others render the job's regions from it.
    const auto stars = starScene();
    const dl::Affine scaled{2, 0, 0, 2, -50, -20};
    render::RenderOptions options;
    options.width = 300;
    options.height = 200;
    options.pageToDevice = scaled;
    auto preparer = cpu::createCpuRenderer(1);
    auto prepared = preparer->prepare(stars, options, {});
    ASSERT_TRUE(prepared.isOk()) << prepared.status().toString();
    ASSERT_NE(prepared->get(), nullptr);
    EXPECT_EQ((*prepared)->kind(), render::BackendKind::kCpu);
    auto a = cpu::createCpuRenderer(1), b = cpu::createCpuRenderer(2);
    for (uint32_t y = 0; y < 200; y += 100)
        for (uint32_t x = 0; x < 300; x += 150) {
            render::RenderOptions tile = options;
            tile.region = {int32_t(x), int32_t(y), 150, 100};
            tile.tileSize = 64;
            render::RgbaImage shared(150, 100), fresh(150, 100);
            tile.prepared = prepared->get();
            ASSERT_TRUE(((x + y) % 200 ? a : b)->render(stars, shared.target(), tile).isOk());
            tile.prepared = nullptr;
            ASSERT_TRUE(cpu::createCpuRenderer(1)->render(stars, fresh.target(), tile).isOk());
            EXPECT_EQ(std::memcmp(shared.data(), fresh.data(), fresh.sizeBytes()), 0)
                << "region " << x << "," << y;
        }
}

TEST(Tiling, PreparedListOfAnotherTransformOrListIsRejected) {
    const auto stars = starScene();
    render::RenderOptions options;
    options.width = 300;
    options.height = 200;
    auto renderer = cpu::createCpuRenderer(1);
    auto prepared = renderer->prepare(stars, options, {});
    ASSERT_TRUE(prepared.isOk()) << prepared.status().toString();
    render::RgbaImage image(300, 200);
    render::RenderOptions moved = options;
    moved.pageToDevice = {1, 0, 0, 1, 5, 0};
    moved.prepared = prepared->get();
    EXPECT_EQ(renderer->render(stars, image.target(), moved).code(), ErrorCode::kInvalidArgument);
    dl::PathBuilder box;
    box.rect(10, 10, 280, 180);
    const auto other = fillList(box, dl::FillRule::kNonZero, 1, 0, 0, 300, 200);
    options.prepared = prepared->get();
    EXPECT_EQ(renderer->render(other, image.target(), options).code(), ErrorCode::kInvalidArgument);
    render::RenderOptions bad = options;
    bad.pageToDevice = {0, 0, 0, 0, 0, 0};
    EXPECT_EQ(renderer->prepare(stars, bad, {}).status().code(), ErrorCode::kInvalidArgument);
}

TEST(Tiling, CancelledRenderReportsCancelled) {
    const auto list = starScene();
    auto renderer = cpu::createCpuRenderer(1);
    render::RgbaImage image(300, 200);
    render::RenderOptions options;
    options.width = 300;
    options.height = 200;
    std::atomic<bool> cancel = true;
    options.cancel = &cancel;
    EXPECT_EQ(renderer->render(list, image.target(), options).code(), ErrorCode::kCancelled);
}

TEST(Tiling, MismatchedTargetIsRejected) {
    const auto list = starScene();
    auto renderer = cpu::createCpuRenderer(1);
    render::RgbaImage image(10, 10);
    render::RenderOptions options;
    options.width = 300;
    options.height = 200;
    EXPECT_EQ(renderer->render(list, image.target(), options).code(), ErrorCode::kInvalidArgument);
}

} // namespace
} // namespace tessera::testing
