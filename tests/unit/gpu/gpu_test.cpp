// The GPU backend on Mesa llvmpipe (EGL surfaceless): start-up and device report, every construct
// it draws compared with the CPU reference in RGB and NChannel 8/16 (gpu_compare.h tolerances),
// clips, groups, many spots (several framebuffers per instance), region rendering, the pool
// staying flat across 1,000 renders, context loss and recovery, and generated lists compared
// command by command.
#include "gpu_test_fixture.h"

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>

namespace tessera::testing {
namespace {

TEST_F(GpuTest, StartsOnLlvmpipeAndReportsTheDevice) {
    const gpu::DeviceInfo& info = sGpu->deviceInfo();
    if (!onLlvmpipe()) {
        EXPECT_TRUE(info.hardware) << info.renderer;
        EXPECT_EQ(info.platform, "device");
        GTEST_SKIP() << "on " << info.renderer;
    }
    EXPECT_EQ(info.platform, "surfaceless");
    EXPECT_NE(info.renderer.find("llvmpipe"), std::string::npos) << info.renderer;
    EXPECT_FALSE(info.hardware);
    EXPECT_FALSE(sGpu->capabilities().hardware);
    EXPECT_GE(info.maxSamples, 4u);
    EXPECT_GE(info.maxDrawBuffers, 8u);
    EXPECT_EQ(sGpu->capabilities().maxSamples, 4u);
    EXPECT_TRUE(info.robustness) << "reset notification";
    EXPECT_STREQ(sGpu->name(), "gpu");
    const render::Capabilities caps = sGpu->capabilities();
    EXPECT_NE(caps.device.find("llvmpipe"), std::string::npos) << caps.device;
    EXPECT_NE(caps.device.find("4.5"), std::string::npos) << caps.device;
    EXPECT_GT(caps.extensions, 50u);
    EXPECT_EQ(caps.maxTextureSize, info.maxTextureSize);
    EXPECT_GE(caps.maxDrawBuffers, 8u);
    // Warm: RGB and CMYK instances, antialiased and not, made before the first render.
    EXPECT_GE(sGpu->poolStats().instances, 4u);
}

TEST_F(GpuTest, ProgramBinaryCacheServesTheSecondStart) {
    if (sGpu->deviceInfo().programBinaryFormats == 0)
        GTEST_SKIP() << "the driver offers no program binary formats";
    char dir[] = "/tmp/tessera-gpu-cache-XXXXXX";
    ASSERT_NE(::mkdtemp(dir), nullptr);
    gpu::GpuConfig config;
    config.device = testDevice();
    config.programCacheDir = dir;
    config.warmTileSize = 0;
    auto figure = [](const render::Renderer& r, const std::string& name) {
        for (const auto& f : r.report().figures)
            if (f.name == name) return f.value;
        return -1.0;
    };
    {
        auto first = gpu::createGpuRenderer(config);
        ASSERT_TRUE(first.isOk()) << first.status().toString();
        EXPECT_EQ(figure(**first, "gpu_programs_from_cache"), 0.0);
    }
    auto second = gpu::createGpuRenderer(config);
    ASSERT_TRUE(second.isOk()) << second.status().toString();
    EXPECT_GT(figure(**second, "gpu_programs_from_cache"), 0.0);
    // And it renders with them.
    std::vector<uint8_t> a, b;
    ASSERT_TRUE(renderInto(**second, mixedScene(false), Frame{}, a).isOk());
    ASSERT_TRUE(renderInto(*sGpu, mixedScene(false), Frame{}, b).isOk());
    EXPECT_EQ(a, b);
    std::filesystem::remove_all(dir);
}

TEST_F(GpuTest, OverThePoolBudgetIsOutOfMemoryNotACrash) {
    gpu::GpuConfig config;
    config.device = testDevice();
    config.warmTileSize = 0;
    config.samples = 4;
    config.poolBudgetBytes = 64 * 64 * 4 * 4 * 2; // stencil + one 64² RGBA instance at 4×
    auto made = gpu::createGpuRenderer(config);
    ASSERT_TRUE(made.isOk()) << made.status().toString();
    std::vector<uint8_t> pixels;
    Frame f;
    f.tileSize = 64;
    // The scene's opacity group needs a second instance: over the budget.
    const Status s = renderInto(**made, mixedScene(false), f, pixels);
    EXPECT_EQ(s.code(), ErrorCode::kOutOfMemory) << s.toString();
    EXPECT_NE(s.message().find("budget"), std::string::npos) << s.toString();
    EXPECT_GT((*made)->poolStats().refusals, 0u);
    // A list without groups still fits.
    dl::DisplayListBuilder b({0, 0, 64, 64});
    b.fillPath(b.addPath(star(32, 32, 20)), 0, dl::FillRule::kNonZero, rgb(b, 1, 0, 0));
    EXPECT_TRUE(renderInto(**made, finish(b), f, pixels).isOk());
}

TEST_F(GpuTest, HardwareOnlyIsUnsupportedWithoutAGpu) {
    gpu::GpuConfig config;
    config.device = gpu::DevicePreference::kHardware;
    auto made = gpu::createGpuRenderer(config);
    if (made.isOk()) GTEST_SKIP() << "this machine has a hardware GL device";
    EXPECT_EQ(made.status().code(), ErrorCode::kUnsupported);
    EXPECT_NE(made.status().message().find("hardware"), std::string::npos);
}

TEST_F(GpuTest, FillRulesMatchTheCpu) {
    dl::DisplayListBuilder b({0, 0, 64, 64});
    b.fillPath(b.addPath(star(20, 32, 18)), 0, dl::FillRule::kNonZero, rgb(b, 1, 0, 0));
    b.fillPath(b.addPath(star(44, 32, 18)), 0, dl::FillRule::kEvenOdd, rgb(b, 0, 0, 1, 0.7f));
    const dl::DisplayList list = finish(b);
    std::vector<uint8_t> gpu;
    const GpuCpuDiff d = compare(list, Frame{}, &gpu);
    EXPECT_TRUE(d.passes(kAllowedDelta, kBudget)) << d.describe();
    // Nonzero fills the star's centre, even-odd leaves it empty.
    EXPECT_EQ(gpu[(32 * 64 + 20) * 4 + 0], 255);
    EXPECT_EQ(gpu[(32 * 64 + 44) * 4 + 3], 0);
}

TEST_F(GpuTest, MixedSceneMatchesTheCpuInRgb) {
    const GpuCpuDiff d = compare(mixedScene(false), Frame{});
    EXPECT_TRUE(d.passes(kAllowedDelta, kBudget)) << d.describe();
    EXPECT_GT(d.pixels, 64u * 64u / 3); // not everything is an edge
}

TEST_F(GpuTest, MixedSceneMatchesTheCpuInCmyk8And16) {
    for (auto format : {render::PixelFormat::kNChannel8, render::PixelFormat::kNChannel16}) {
        Frame f;
        f.format = format;
        const GpuCpuDiff d = compare(mixedScene(true), f);
        EXPECT_TRUE(d.passes(kAllowedDelta, kBudget)) << int(format) << ": " << d.describe();
    }
}

TEST_F(GpuTest, SpotsSpanSeveralFramebuffersPerInstance) {
    // 4 + 22 inks = 9 layers: more than the 8 draw buffers, so two FBOs per instance.
    std::vector<std::string> spots;
    for (int i = 0; i < 22; ++i)
        spots.push_back("Spot " + std::to_string(i));
    Frame f;
    f.format = render::PixelFormat::kNChannel8;
    f.spots = spots;
    std::vector<uint8_t> gpu;
    const GpuCpuDiff d = compare(mixedScene(true, spots), f, &gpu);
    EXPECT_TRUE(d.passes(kAllowedDelta, kBudget)) << d.describe();
}

TEST_F(GpuTest, AliasedRenderMatchesTheCpuExactlyAlmostEverywhere) {
    std::vector<uint8_t> gpu, cpu;
    const dl::DisplayList list = mixedScene(false);
    ASSERT_TRUE(renderInto(*sGpu, list, Frame{}, gpu, false).isOk());
    ASSERT_TRUE(renderInto(*sCpu, list, Frame{}, cpu, false).isOk());
    // Both sample pixel centres; only samples exactly on an edge may fall differently.
    const GpuCpuDiff d =
        compareGpuCpu(gpu.data(), cpu.data(), {cpu.data()}, 64, 64, 4, 1, kAllowedDelta);
    EXPECT_LE(d.over, 64u * 64u / 100) << d.describe();
}

TEST_F(GpuTest, RegionsAndSmallTilesGiveTheSamePixels) {
    const dl::DisplayList list = mixedScene(false);
    Frame whole;
    whole.width = 80;
    whole.height = 72;
    std::vector<uint8_t> full, tiled;
    ASSERT_TRUE(renderInto(*sGpu, list, whole, full).isOk());
    Frame small = whole;
    small.tileSize = 16;
    const render::PixelRect region{8, 16, 50, 40};
    ASSERT_TRUE(renderInto(*sGpu, list, small, tiled, true, region).isOk());
    for (uint32_t y = 0; y < region.height; ++y)
        for (uint32_t x = 0; x < region.width; ++x)
            for (uint32_t c = 0; c < 4; ++c)
                ASSERT_EQ(tiled[(size_t(y) * region.width + x) * 4 + c],
                          full[((size_t(y) + 16) * 80 + x + 8) * 4 + c])
                    << x << "," << y;
}

TEST_F(GpuTest, PreparedListRendersTileByTileAsTheDaemonDoes) {
    const dl::DisplayList list = mixedScene(false);
    render::RenderOptions options;
    options.width = 64;
    options.height = 64;
    options.tileSize = 32;
    options.threads = 1;
    const render::PixelLayout layout{render::PixelFormat::kRgba8Premultiplied, {}};
    auto prepared = sGpu->prepare(list, options, layout);
    ASSERT_TRUE(prepared.isOk()) << prepared.status().toString();
    EXPECT_EQ((*prepared)->kind(), render::BackendKind::kGpu);
    std::vector<uint8_t> whole;
    ASSERT_TRUE(renderInto(*sGpu, list, Frame{}, whole).isOk());
    for (int32_t ty = 0; ty < 64; ty += 32)
        for (int32_t tx = 0; tx < 64; tx += 32) {
            std::vector<uint8_t> tile(32 * 32 * 4);
            render::RenderTarget target{
                render::PixelFormat::kRgba8Premultiplied, 32, 32, 32 * 4, tile.data(), {}};
            options.region = {tx, ty, 32, 32};
            options.prepared = prepared->get();
            const Status s = sGpu->render(list, target, options);
            ASSERT_TRUE(s.isOk()) << s.toString();
            for (uint32_t y = 0; y < 32; ++y)
                ASSERT_EQ(0, std::memcmp(tile.data() + y * 32 * 4,
                                         whole.data() + ((size_t(ty) + y) * 64 + size_t(tx)) * 4,
                                         32 * 4));
        }
    // A list prepared by the CPU backend is not the GPU's.
    auto cpuPrepared = sCpu->prepare(list, options, layout);
    ASSERT_TRUE(cpuPrepared.isOk());
    std::vector<uint8_t> tile(32 * 32 * 4);
    render::RenderTarget target{
        render::PixelFormat::kRgba8Premultiplied, 32, 32, 32 * 4, tile.data(), {}};
    options.prepared = cpuPrepared->get();
    EXPECT_EQ(sGpu->render(list, target, options).code(), ErrorCode::kInvalidArgument);
}

TEST_F(GpuTest, NestedGroupsAndADisplaySpaceMatchTheCpu) {
    // Five groups deep (the pool grows past its warm instances), each with its own opacity,
    // inside a clip; then the same list into Display P3 (OpenColorIO on the final pixels).
    dl::DisplayListBuilder b({0, 0, 64, 64});
    dl::PathBuilder clip;
    clip.ellipse(32, 32, 30, 26);
    b.pushClipPath(b.addPath(clip), 0, dl::FillRule::kNonZero);
    for (int depth = 0; depth < 5; ++depth) {
        dl::Group g;
        g.opacity = 0.9f - 0.1f * float(depth);
        g.isolated = depth % 2 == 0;
        b.beginGroup(b.addGroup(g));
        dl::PathBuilder square;
        square.rect(4.0f + 6.0f * float(depth), 6.0f + 5.0f * float(depth), 30, 28);
        b.fillPath(b.addPath(square), 0, dl::FillRule::kNonZero,
                   rgb(b, 0.2f * float(depth), 0.9f - 0.15f * float(depth), 0.4f, 0.8f));
    }
    for (int depth = 0; depth < 5; ++depth)
        b.endGroup();
    b.popClip();
    const dl::DisplayList list = finish(b);
    const GpuCpuDiff d = compare(list, Frame{});
    EXPECT_TRUE(d.passes(kAllowedDelta, kBudget)) << d.describe();

    std::vector<uint8_t> gpu(64 * 64 * 4), cpu(64 * 64 * 4);
    render::RenderOptions options;
    options.width = options.height = 64;
    options.displaySpace = "Display P3";
    const render::RenderTarget gpuTarget{
        render::PixelFormat::kRgba8Premultiplied, 64, 64, 256, gpu.data(), {}};
    const render::RenderTarget cpuTarget{
        render::PixelFormat::kRgba8Premultiplied, 64, 64, 256, cpu.data(), {}};
    ASSERT_TRUE(sGpu->render(list, gpuTarget, options).isOk());
    ASSERT_TRUE(sCpu->render(list, cpuTarget, options).isOk());
    // Interior pixels of the innermost square: the same display-space color on both.
    for (uint32_t y = 30; y < 34; ++y)
        for (uint32_t x = 30; x < 34; ++x)
            for (uint32_t c = 0; c < 4; ++c)
                EXPECT_NEAR(int(gpu[(y * 64 + x) * 4 + c]), int(cpu[(y * 64 + x) * 4 + c]), 2)
                    << x << "," << y << " channel " << c;
}

dl::DisplayList axialScene(bool radial, bool extend); // below, with the shading tests

TEST_F(GpuTest, InterleavedPreparedListsStayUploaded) {
    // Two jobs' tiles alternating on one worker, as the daemon schedules them: each prepared
    // list is uploaded once, not at every switch.
    auto figure = [](const render::Renderer& r, const std::string& name) {
        for (const auto& f : r.report().figures)
            if (f.name == name) return f.value;
        return -1.0;
    };
    const dl::DisplayList a = mixedScene(false), b = axialScene(true, true);
    render::RenderOptions options;
    options.width = options.height = 64;
    options.tileSize = 32;
    options.threads = 1;
    const render::PixelLayout layout{render::PixelFormat::kRgba8Premultiplied, {}};
    auto preparedA = sGpu->prepare(a, options, layout);
    auto preparedB = sGpu->prepare(b, options, layout);
    ASSERT_TRUE(preparedA.isOk() && preparedB.isOk());
    const double before = figure(*sGpu, "gpu_scene_uploads_total");
    std::vector<uint8_t> tile(32 * 32 * 4);
    const render::RenderTarget target{
        render::PixelFormat::kRgba8Premultiplied, 32, 32, 32 * 4, tile.data(), {}};
    for (int32_t t = 0; t < 4; ++t) {
        options.region = {32 * (t % 2), 32 * (t / 2), 32, 32};
        for (const auto* job : {&preparedA, &preparedB}) {
            options.prepared = job->value().get();
            ASSERT_TRUE(sGpu->render(job == &preparedA ? a : b, target, options).isOk());
        }
    }
    EXPECT_EQ(figure(*sGpu, "gpu_scene_uploads_total"), before + 2);
}

TEST_F(GpuTest, ClipsNestPastTheDepthLevelsThroughSavedLevels) {
    // The clip levels live in the depth buffer, 254 of them; deeper nesting saves the levels
    // aside and renumbers them. Shrinking clips with paints on the way in and on the way out
    // (after pops back across the saved runs) must draw as the CPU does.
    auto nested = [](uint32_t depth) {
        dl::DisplayListBuilder b({0, 0, 64, 64});
        dl::PathBuilder all;
        all.rect(0, 0, 64, 64);
        const uint32_t page = b.addPath(all);
        for (uint32_t i = 0; i < depth; ++i) {
            dl::PathBuilder clip;
            const float t = float(i) * 40.0f / float(depth);
            clip.rect(t * 0.6f, t * 0.4f, 64.0f - t * 1.1f, 64.0f - t * 0.9f);
            b.pushClipPath(b.addPath(clip), 0,
                           i % 3 == 0 ? dl::FillRule::kEvenOdd : dl::FillRule::kNonZero);
            if (i % 97 == 40)
                b.fillPath(page, 0, dl::FillRule::kNonZero,
                           rgb(b, float(i % 5) / 4.0f, 0.4f, 1.0f - float(i % 7) / 6.0f));
        }
        for (uint32_t i = depth; i-- > 0;) {
            b.popClip();
            if (i % 89 == 20)
                b.fillPath(page, 0, dl::FillRule::kNonZero,
                           rgb(b, 0.9f, float(i % 3) / 2.0f, 0.1f, 0.6f));
        }
        dl::Limits limits;
        limits.maxNestingDepth = 1024;
        auto list = b.build(limits);
        EXPECT_TRUE(list.isOk()) << list.status().toString();
        return std::move(list).value();
    };
    for (uint32_t depth : {254u, 255u, 600u, 1024u}) {
        const GpuCpuDiff d = compare(nested(depth), Frame{});
        EXPECT_TRUE(d.passes(kAllowedDelta, kBudget)) << depth << " clips: " << d.describe();
    }
    // And the renderer is still good.
    std::vector<uint8_t> pixels;
    EXPECT_TRUE(renderInto(*sGpu, nested(3), Frame{}, pixels).isOk());
}

TEST_F(GpuTest, CancelStopsAtATileAndTheNextRenderIsWhole) {
    const dl::DisplayList list = mixedScene(false);
    std::vector<uint8_t> pixels(64 * 64 * 4);
    render::RenderTarget target{
        render::PixelFormat::kRgba8Premultiplied, 64, 64, 64 * 4, pixels.data(), {}};
    render::RenderOptions options;
    options.width = options.height = 64;
    options.tileSize = 16;
    const std::atomic<bool> cancel{true};
    options.cancel = &cancel;
    EXPECT_EQ(sGpu->render(list, target, options).code(), ErrorCode::kCancelled);
    const gpu::PoolStats after = sGpu->poolStats();
    std::vector<uint8_t> whole, again;
    ASSERT_TRUE(renderInto(*sGpu, list, Frame{}, whole).isOk());
    ASSERT_TRUE(renderInto(*sGpu, list, Frame{}, again).isOk());
    EXPECT_EQ(whole, again);
    EXPECT_EQ(sGpu->poolStats().refusals, after.refusals);
}

TEST_F(GpuTest, PoolStaysFlatAcrossAThousandRenders) {
    const dl::DisplayList list = mixedScene(false);
    const dl::DisplayList cmykList = mixedScene(true);
    const uint32_t sizes[] = {16, 32, 64};
    std::vector<uint8_t> pixels;
    auto job = [&](int i) {
        Frame f;
        f.tileSize = sizes[i % 3];
        f.width = f.height = 48;
        if (i % 2) f.format = render::PixelFormat::kNChannel8;
        ASSERT_TRUE(renderInto(*sGpu, i % 2 ? cmykList : list, f, pixels).isOk());
    };
    for (int i = 0; i < 12; ++i)
        job(i); // warm-up: every size and format
    const gpu::PoolStats warm = sGpu->poolStats();
    for (int i = 0; i < 1000; ++i)
        job(i);
    const gpu::PoolStats after = sGpu->poolStats();
    EXPECT_EQ(after.instances, warm.instances);
    EXPECT_EQ(after.bytes, warm.bytes);
    EXPECT_EQ(after.misses, warm.misses);
    EXPECT_GT(after.hits, warm.hits + 1000);
}

TEST_F(GpuTest, ContextLossFailsTheRenderAndTheNextOneRunsOnANewContext) {
    const dl::DisplayList list = mixedScene(false);
    std::vector<uint8_t> before, after;
    ASSERT_TRUE(renderInto(*sGpu, list, Frame{}, before).isOk());
    sGpu->simulateContextLoss();
    std::vector<uint8_t> lost;
    const Status s = renderInto(*sGpu, list, Frame{}, lost);
    EXPECT_EQ(s.code(), ErrorCode::kInternal);
    EXPECT_NE(s.message().find("context lost"), std::string::npos) << s.toString();
    ASSERT_TRUE(renderInto(*sGpu, list, Frame{}, after).isOk());
    EXPECT_EQ(before, after);
}

dl::DisplayList axialScene(bool radial, bool extend) {
    dl::DisplayListBuilder b({0, 0, 64, 64});
    dl::Shading shading;
    shading.kind = radial ? dl::ShadingKind::kRadial : dl::ShadingKind::kAxial;
    shading.space = dl::kDeviceRGB;
    shading.coords = radial ? std::array<float, 6>{24, 28, 4, 36, 34, 26}
                            : std::array<float, 6>{12, 8, 52, 50, 0, 0};
    shading.extend = {extend, extend};
    dl::SampledFunction f;
    f.inputs = 1;
    f.outputs = 3;
    f.domain = {0, 1};
    f.size = {3};
    f.samples = {1, 0, 0, 0, 1, 0.2f, 0.1f, 0.2f, 1};
    shading.function = b.addFunction(std::move(f));
    dl::Paint paint;
    paint.kind = dl::PaintKind::kShading;
    paint.shading = b.addShading(std::move(shading));
    paint.alpha = 0.8f;
    const uint32_t shade = b.addPaint(paint);
    dl::PathBuilder backdrop;
    backdrop.rect(0, 0, 64, 64);
    b.fillPath(b.addPath(backdrop), 0, dl::FillRule::kNonZero, rgb(b, 0.9f, 0.9f, 0.3f));
    b.fillPath(b.addPath(star(32, 32, 30)), 0, dl::FillRule::kNonZero, shade);
    dl::PathBuilder clip;
    clip.ellipse(44, 48, 14, 12);
    b.pushClipPath(b.addPath(clip), 0, dl::FillRule::kNonZero);
    b.fillShading(shade);
    b.popClip();
    return finish(b);
}

TEST_F(GpuTest, AxialAndRadialShadingsMatchTheCpu) {
    for (bool radial : {false, true})
        for (bool extend : {false, true})
            for (auto format :
                 {render::PixelFormat::kRgba8Premultiplied, render::PixelFormat::kNChannel8,
                  render::PixelFormat::kNChannel16}) {
                Frame f;
                f.format = format;
                const GpuCpuDiff d = compare(axialScene(radial, extend), f);
                EXPECT_TRUE(d.passes(kAllowedDelta, kBudget))
                    << "radial " << radial << " extend " << extend << " format " << int(format)
                    << ": " << d.describe();
            }
}

TEST_F(GpuTest, ImagesAndImageMasksMatchTheCpu) {
    // An 8×6 RGB image drawn magnified (nearest, and bicubic with /Interpolate), rotated and
    // minified (bilinear), and a 1-bit stencil mask painted with a CMYK-convertible color.
    for (auto format : {render::PixelFormat::kRgba8Premultiplied, render::PixelFormat::kNChannel8,
                        render::PixelFormat::kNChannel16}) {
        dl::DisplayListBuilder b({0, 0, 64, 64});
        dl::Image image;
        image.width = 8;
        image.height = 6;
        image.space = dl::kDeviceRGB;
        image.bitsPerComponent = 8;
        for (uint32_t i = 0; i < 8 * 6; ++i)
            for (uint32_t c = 0; c < 3; ++c)
                image.pixels.push_back(uint8_t((i * 37 + c * 91) % 256));
        dl::Image smooth = image;
        smooth.interpolate = true;
        const uint32_t nearest = b.addImage(image), bicubic = b.addImage(smooth);
        b.drawImage(nearest, b.addTransform({30, 0, 0, 24, 2, 2}));
        b.drawImage(bicubic, b.addTransform({0, 26, -28, 0, 62, 30}));
        b.drawImage(nearest, b.addTransform({5, 2, -2, 4, 10, 40}));
        dl::Image mask;
        mask.width = 4;
        mask.height = 4;
        mask.isMask = true;
        mask.bitsPerComponent = 1;
        mask.pixels = {0x50, 0xA0, 0x50, 0xA0};
        b.drawImageMask(b.addImage(mask), b.addTransform({24, 0, 0, 24, 36, 36}),
                        rgb(b, 0.2f, 0.3f, 0.9f, 0.9f));
        Frame f;
        f.format = format;
        const GpuCpuDiff d = compare(finish(b), f);
        EXPECT_TRUE(d.passes(kAllowedDelta, kBudget)) << int(format) << ": " << d.describe();
    }
}

TEST_F(GpuTest, AnImageWiderThanTheTextureLimitDrawsFromItsVisibleWindow) {
    // An image a little wider than the GPU's largest texture, magnified (texels wide enough
    // that pixels inside them are not edge pixels) and seen at its right end: each tile
    // uploads only the texels it samples. Every filter, RGB and CMYK, and a stencil mask of the
    // same width.
    const uint32_t width = sGpu->capabilities().maxTextureSize + 100, height = 6;
    dl::Image image;
    image.width = width;
    image.height = height;
    image.space = dl::kDeviceRGB;
    image.bitsPerComponent = 8;
    for (uint32_t i = 0; i < width * height; ++i)
        for (uint32_t c = 0; c < 3; ++c)
            image.pixels.push_back(uint8_t((i * 37 + c * 91 + i / width * 50) % 256));
    dl::Image mask;
    mask.width = width;
    mask.height = 4;
    mask.isMask = true;
    mask.bitsPerComponent = 8;
    for (uint32_t i = 0; i < width * 4; ++i)
        mask.pixels.push_back(uint8_t((i * 53) % 256));
    dl::Limits limits;
    limits.maxImageDimension = width;
    for (int filter = 0; filter < 2; ++filter) {
        dl::DisplayListBuilder b({0, 0, 64, 64});
        dl::Image drawn = image;
        drawn.interpolate = filter == 1;
        // Ten pixels a texel: the image's last seven texels cross the page, ending at x = 70,
        // so the tiles on the right see its end and the others none of it.
        b.drawImage(b.addImage(drawn), b.addTransform({float(width) * 10.0f, 0, 0, 40.0f,
                                                       70.0f - float(width) * 10.0f, 4.0f}));
        b.drawImageMask(
            b.addImage(mask),
            b.addTransform({float(width) * 8.0f, 0, 0, 12.0f, 66.0f - float(width) * 8.0f, 48.0f}),
            rgb(b, 0.2f, 0.3f, 0.9f, 0.9f));
        auto list = b.build(limits);
        ASSERT_TRUE(list.isOk()) << list.status().toString();
        for (auto format :
             {render::PixelFormat::kRgba8Premultiplied, render::PixelFormat::kNChannel8}) {
            Frame f;
            f.format = format;
            f.tileSize = 32;
            const GpuCpuDiff d = compare(*list, f);
            EXPECT_TRUE(d.passes(kAllowedDelta, kBudget))
                << "filter " << filter << " format " << int(format) << ": " << d.describe();
        }
    }
}

TEST_F(GpuTest, AnImageWhoseTilePartIsOverTheTextureLimitIsUnsupported) {
    // The window limit at limit + 100 texels: the over-wide image squeezed into 60 pixels
    // across and stretched far down, so a texel still covers more than a pixel's area (the
    // scene keeps every texel) while one tile samples all of its columns. Refused by name
    // (the daemon renders it on the CPU).
    const uint32_t width = sGpu->capabilities().maxTextureSize + 100;
    dl::Image image;
    image.width = width;
    image.height = 2;
    image.space = dl::kDeviceRGB;
    image.bitsPerComponent = 8;
    image.pixels.assign(size_t(width) * 2 * 3, 128);
    dl::Limits limits;
    limits.maxImageDimension = width;
    dl::DisplayListBuilder b({0, 0, 64, 64});
    b.drawImage(b.addImage(image), b.addTransform({60, 0, 0, 20000, 2, 2}));
    auto list = b.build(limits);
    ASSERT_TRUE(list.isOk()) << list.status().toString();
    std::vector<uint8_t> pixels;
    const Status s = renderInto(*sGpu, *list, Frame{}, pixels);
    EXPECT_EQ(s.code(), ErrorCode::kUnsupported) << s.toString();
    EXPECT_NE(s.message().find("part of an image"), std::string::npos) << s.toString();
    // And the renderer is still good.
    EXPECT_TRUE(renderInto(*sGpu, mixedScene(false), Frame{}, pixels).isOk());
}

TEST_F(GpuTest, WhatItDoesNotDrawIsUnsupportedByName) {
    dl::DisplayListBuilder b({0, 0, 64, 64});
    dl::PathBuilder p;
    p.rect(4, 4, 40, 40);
    dl::Group knockout;
    knockout.knockout = true;
    // An image mask painted with a shading.
    dl::Image stencil;
    stencil.width = stencil.height = 2;
    stencil.isMask = true;
    stencil.bitsPerComponent = 1;
    stencil.pixels = {0x40, 0x80};
    b.drawImageMask(b.addImage(stencil), b.addTransform({40, 0, 0, 40, 4, 4}),
                    axialPaint(b, {0, 0, 64, 0}, {1, 0, 0}, {0, 0, 1}));
    const dl::DisplayList list = finish(b);
    std::vector<uint8_t> pixels;
    const Status s = renderInto(*sGpu, list, Frame{}, pixels);
    EXPECT_EQ(s.code(), ErrorCode::kUnsupported);
    EXPECT_NE(s.message().find("image mask"), std::string::npos) << s.toString();
    EXPECT_NE(s.message().find("gpu backend"), std::string::npos) << s.toString();
}

// ---- Differential: generated lists, GPU vs CPU, bisected to the first differing command ----

struct Generated {
    dl::DisplayList list;
    uint32_t commands = 0;
};

/// A random list of `count` drawing commands (fills of random polygons and curves with either
/// rule, strokes, clips, groups, transforms); with `prefix`, only the first `prefix` of them,
/// with the open clips and groups closed.
Generated generate(uint32_t seed, uint32_t count, uint32_t prefix, bool nchannel) {
    std::mt19937 rng(seed);
    auto uni = [&](float lo, float hi) {
        return std::uniform_real_distribution<float>(lo, hi)(rng);
    };
    dl::DisplayListBuilder b({0, 0, 64, 64});
    int clips = 0, groups = 0;
    std::vector<char> open; // 'c' clip, 'g' group, innermost last
    for (uint32_t i = 0; i < std::min(count, prefix); ++i) {
        const int kind = int(uni(0, 10));
        dl::PathBuilder p;
        const int n = 3 + int(uni(0, 6));
        p.moveTo(uni(-8, 72), uni(-8, 72));
        for (int k = 0; k < n; ++k) {
            if (uni(0, 1) < 0.3f)
                p.cubicTo(uni(-8, 72), uni(-8, 72), uni(-8, 72), uni(-8, 72), uni(-8, 72),
                          uni(-8, 72));
            else
                p.lineTo(uni(-8, 72), uni(-8, 72));
        }
        p.close();
        const dl::FillRule rule =
            uni(0, 1) < 0.5f ? dl::FillRule::kNonZero : dl::FillRule::kEvenOdd;
        const float a = uni(0, 6.28f), s = uni(0.6f, 1.3f);
        const dl::Affine m{s * std::cos(a),
                           s * std::sin(a),
                           -s * std::sin(a),
                           s * std::cos(a),
                           32 - 32 * s * std::cos(a) + 32 * s * std::sin(a),
                           32 - 32 * s * std::sin(a) - 32 * s * std::cos(a)};
        const uint32_t transform = uni(0, 1) < 0.5f ? 0 : b.addTransform(m);
        const uint32_t paint =
            nchannel ? cmyk(b, uni(0, 1), uni(0, 1), uni(0, 1), uni(0, 0.5f), uni(0.3f, 1))
                     : rgb(b, uni(0, 1), uni(0, 1), uni(0, 1), uni(0.3f, 1));
        if (kind < 5) {
            b.fillPath(b.addPath(p), transform, rule, paint);
        } else if (kind < 7) {
            dl::StrokeStyle stroke;
            stroke.width = uni(0.5f, 5);
            stroke.join = dl::LineJoin(int(uni(0, 2.99f)));
            stroke.cap = dl::LineCap(int(uni(0, 2.99f)));
            b.strokePath(b.addPath(p), transform, b.addStroke(stroke), paint);
        } else if (kind == 7 && clips < 4) {
            b.pushClipPath(b.addPath(p), transform, rule);
            ++clips;
            open.push_back('c');
        } else if (kind == 8 && groups < 3) {
            dl::Group g;
            g.opacity = uni(0.2f, 1);
            g.isolated = uni(0, 1) < 0.5f;
            b.beginGroup(b.addGroup(g));
            ++groups;
            open.push_back('g');
        } else if (!open.empty()) {
            if (open.back() == 'c') {
                b.popClip();
                --clips;
            } else {
                b.endGroup();
                --groups;
            }
            open.pop_back();
        }
    }
    for (; !open.empty(); open.pop_back())
        if (open.back() == 'c')
            b.popClip();
        else
            b.endGroup();
    return {finish(b), count};
}

TEST_F(GpuTest, GeneratedListsMatchTheCpu) {
    for (bool nchannel : {false, true}) {
        for (uint32_t seed = 1; seed <= 12; ++seed) {
            constexpr uint32_t kCommands = 24;
            Frame f;
            if (nchannel) f.format = render::PixelFormat::kNChannel8;
            const GpuCpuDiff d = compare(generate(seed, kCommands, kCommands, nchannel).list, f);
            if (d.passes(kAllowedDelta, kBudget)) continue;
            // Bisect: the shortest prefix that differs names the command to look at.
            uint32_t lo = 0, hi = kCommands;
            while (lo + 1 < hi) {
                const uint32_t mid = (lo + hi) / 2;
                if (compare(generate(seed, kCommands, mid, nchannel).list, f)
                        .passes(kAllowedDelta, kBudget))
                    lo = mid;
                else
                    hi = mid;
            }
            ADD_FAILURE() << (nchannel ? "cmyk" : "rgb") << " seed " << seed
                          << ": generated command " << hi - 1 << " is the first that differs ("
                          << d.describe() << ")";
        }
    }
}

} // namespace
} // namespace tessera::testing
