// The GPU backend on Mesa llvmpipe (EGL surfaceless): start-up and device report, every construct
// it draws compared with the CPU reference in RGB and NChannel 8/16 (gpu_compare.h tolerances),
// clips, groups, many spots (several framebuffers per instance), region rendering, the pool
// staying flat across 1,000 renders, context loss and recovery, and generated lists compared
// command by command.
#include "gpu_compare.h"
#include "render_helpers.h"
#include "tessera/cpu/cpu_renderer.h"
#include "tessera/dl/builder.h"
#include "tessera/gpu/gpu_renderer.h"

#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <gtest/gtest.h>
#include <random>

namespace tessera::testing {
namespace {

constexpr uint32_t kAllowedDelta = 2; // issue #5: 2/255 outside edge pixels

/// llvmpipe, unless TESSERA_GPU_TEST_DEVICE says otherwise (tests/bench/gpu-check.sh runs these
/// tests on a real GPU with "hardware").
gpu::DevicePreference testDevice() {
    const char* name = std::getenv("TESSERA_GPU_TEST_DEVICE");
    auto parsed = gpu::parseDevicePreference(name ? name : "software");
    return parsed ? *parsed : gpu::DevicePreference::kSoftware;
}
bool onLlvmpipe() { return testDevice() == gpu::DevicePreference::kSoftware; }
constexpr double kBudget = 0.005; // and at most 0.5% of those over it

class GpuTest : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        gpu::GpuConfig config;
        config.device = testDevice();
        config.samples = 4;
        config.debug = std::getenv("TESSERA_GL_DEBUG") != nullptr;
        auto made = gpu::createGpuRenderer(config);
        ASSERT_TRUE(made.isOk()) << made.status().toString();
        sGpu = std::move(made).value().release();
        sCpu = cpu::createCpuRenderer(1).release();
    }
    static void TearDownTestSuite() {
        delete sGpu;
        delete sCpu;
        sGpu = nullptr;
        sCpu = nullptr;
    }

    struct Frame {
        render::PixelFormat format = render::PixelFormat::kRgba8Premultiplied;
        std::vector<std::string> spots;
        uint32_t width = 64, height = 64;
        uint32_t tileSize = 256;
        dl::Affine pageToDevice = {};
        uint32_t channels() const {
            return render::isNChannel(format) ? 5 + uint32_t(spots.size()) : 4;
        }
        uint32_t bytesPerSample() const { return render::bytesPerChannel(format); }
        size_t bytes() const { return size_t(width) * height * channels() * bytesPerSample(); }
    };

    static Status renderInto(render::Renderer& r, const dl::DisplayList& list, const Frame& f,
                             std::vector<uint8_t>& pixels, bool antialias = true,
                             render::PixelRect region = {}) {
        const uint32_t w = region.isEmpty() ? f.width : region.width;
        const uint32_t h = region.isEmpty() ? f.height : region.height;
        pixels.assign(size_t(w) * h * f.channels() * f.bytesPerSample(), 0xAB);
        render::RenderTarget target{
            f.format, w, h, size_t(w) * f.channels() * f.bytesPerSample(), pixels.data(), f.spots};
        render::RenderOptions options;
        options.width = f.width;
        options.height = f.height;
        options.tileSize = f.tileSize;
        options.pageToDevice = f.pageToDevice;
        options.antialias = antialias;
        options.region = region;
        options.threads = 1;
        return r.render(list, target, options);
    }

    /// Renders on both backends and compares; the GPU image is left in `gpuPixels`.
    static GpuCpuDiff compare(const dl::DisplayList& list, const Frame& f,
                              std::vector<uint8_t>* gpuPixels = nullptr) {
        std::vector<uint8_t> gpu, aa;
        Status s = renderInto(*sGpu, list, f, gpu);
        EXPECT_TRUE(s.isOk()) << s.toString();
        s = renderInto(*sCpu, list, f, aa);
        EXPECT_TRUE(s.isOk()) << s.toString();
        // Edge probes (gpu_compare.h): aliased, and aliased shifted half a pixel four ways.
        render::RenderOptions base;
        base.pageToDevice = f.pageToDevice;
        const std::vector<render::RenderOptions> probeOptions = edgeProbeOptions(base);
        std::vector<std::vector<uint8_t>> probes(probeOptions.size());
        std::vector<const uint8_t*> probePointers;
        for (size_t i = 0; i < probes.size(); ++i) {
            Frame shifted = f;
            shifted.pageToDevice = probeOptions[i].pageToDevice;
            s = renderInto(*sCpu, list, shifted, probes[i], false);
            EXPECT_TRUE(s.isOk()) << s.toString();
            probePointers.push_back(probes[i].data());
        }
        if (gpuPixels) *gpuPixels = gpu;
        return compareGpuCpu(gpu.data(), aa.data(), probePointers, f.width, f.height, f.channels(),
                             f.bytesPerSample(), kAllowedDelta);
    }

    /// compare() of `scene(nchannel)` in RGB, CMYK 8-bit and CMYK 16-bit, each within the
    /// tolerance.
    template <typename Scene> static void expectEveryFormatMatches(Scene scene) {
        for (auto format : {render::PixelFormat::kRgba8Premultiplied,
                            render::PixelFormat::kNChannel8, render::PixelFormat::kNChannel16}) {
            Frame f;
            f.format = format;
            const GpuCpuDiff d = compare(scene(render::isNChannel(format)), f);
            EXPECT_TRUE(d.passes(kAllowedDelta, kBudget)) << int(format) << ": " << d.describe();
        }
    }

    static gpu::GpuRenderer* sGpu;
    static render::Renderer* sCpu;
};

gpu::GpuRenderer* GpuTest::sGpu = nullptr;
render::Renderer* GpuTest::sCpu = nullptr;

dl::DisplayList finish(dl::DisplayListBuilder& b) {
    auto list = b.build();
    EXPECT_TRUE(list.isOk()) << list.status().toString();
    return std::move(list).value();
}

uint32_t rgb(dl::DisplayListBuilder& b, float r, float g, float bl, float alpha = 1.0f) {
    const float c[3] = {r, g, bl};
    return b.addSolidPaint(dl::kDeviceRGB, c, alpha);
}

uint32_t cmyk(dl::DisplayListBuilder& b, float c, float m, float y, float k, float alpha = 1.0f) {
    const float v[4] = {c, m, y, k};
    return b.addSolidPaint(dl::kDeviceCMYK, v, alpha);
}

/// An axial shading paint along `line` (x0, y0, x1, y1) from RGB `from` to `to`, unextended.
uint32_t axialPaint(dl::DisplayListBuilder& b, std::array<float, 4> line, std::array<float, 3> from,
                    std::array<float, 3> to, float alpha = 1.0f,
                    dl::BlendMode blend = dl::BlendMode::kNormal) {
    dl::Shading ramp;
    ramp.kind = dl::ShadingKind::kAxial;
    ramp.space = dl::kDeviceRGB;
    ramp.coords = {line[0], line[1], line[2], line[3], 0, 0};
    dl::SampledFunction f;
    f.inputs = 1;
    f.outputs = 3;
    f.domain = {0, 1};
    f.size = {2};
    f.samples = {from[0], from[1], from[2], to[0], to[1], to[2]};
    ramp.function = b.addFunction(std::move(f));
    dl::Paint paint;
    paint.kind = dl::PaintKind::kShading;
    paint.shading = b.addShading(std::move(ramp));
    paint.alpha = alpha;
    paint.blend = blend;
    return b.addPaint(paint);
}

/// A five-pointed star (self-intersecting: nonzero fills the centre, even-odd does not).
dl::PathBuilder star(float cx, float cy, float r) {
    dl::PathBuilder p;
    for (int i = 0; i < 5; ++i) {
        const double a = -M_PI / 2 + i * 4 * M_PI / 5;
        const float x = cx + r * float(std::cos(a)), y = cy + r * float(std::sin(a));
        if (i == 0)
            p.moveTo(x, y);
        else
            p.lineTo(x, y);
    }
    p.close();
    return p;
}

/// Fills (both rules, a curve, transparency), a stroke, nested clips, an opacity group.
dl::DisplayList mixedScene(bool nchannel, const std::vector<std::string>& spots = {}) {
    dl::DisplayListBuilder b({0, 0, 64, 64});
    auto paint = [&](int i, float alpha) {
        if (!nchannel) return rgb(b, 0.1f * float(i % 10), 0.9f - 0.07f * float(i), 0.5f, alpha);
        if (!spots.empty() && i % 2 == 1) {
            const uint32_t space =
                addSeparation(b, spots[size_t(i) % spots.size()], {0, 0.5f, 1, 0});
            const float tint[1] = {0.3f + 0.1f * float(i % 5)};
            return b.addSolidPaint(space, tint, alpha);
        }
        return cmyk(b, 0.1f * float(i % 7), 0.5f, 0.2f * float(i % 4), 0.1f, alpha);
    };
    dl::PathBuilder bg;
    bg.rect(2, 2, 60, 60);
    b.fillPath(b.addPath(bg), 0, dl::FillRule::kNonZero, paint(0, 1.0f));
    b.fillPath(b.addPath(star(20, 22, 18)), 0, dl::FillRule::kNonZero, paint(1, 1.0f));
    b.fillPath(b.addPath(star(44, 22, 18)), 0, dl::FillRule::kEvenOdd, paint(2, 0.6f));
    dl::PathBuilder circle;
    circle.ellipse(32, 44, 16, 12);
    dl::PathBuilder clip2;
    clip2.rect(10, 30, 30, 30);
    b.pushClipPath(b.addPath(circle), 0, dl::FillRule::kNonZero);
    b.pushClipPath(b.addPath(clip2), 0, dl::FillRule::kNonZero);
    dl::PathBuilder big;
    big.rect(0, 0, 64, 64);
    b.fillPath(b.addPath(big), 0, dl::FillRule::kNonZero, paint(3, 0.8f));
    b.popClip();
    dl::Group group;
    group.opacity = 0.5f;
    b.beginGroup(b.addGroup(group));
    dl::PathBuilder a, c;
    a.rect(24, 36, 20, 20);
    c.rect(34, 40, 20, 20);
    b.fillPath(b.addPath(a), 0, dl::FillRule::kNonZero, paint(4, 1.0f));
    b.fillPath(b.addPath(c), 0, dl::FillRule::kNonZero, paint(5, 1.0f));
    b.endGroup();
    b.popClip();
    dl::StrokeStyle stroke;
    stroke.width = 3;
    dl::PathBuilder line;
    line.moveTo(4, 60).cubicTo(20, 30, 40, 70, 60, 40);
    b.strokePath(b.addPath(line), 0, b.addStroke(stroke), paint(6, 0.9f));
    return finish(b);
}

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

// ---- Blend modes and soft masks (PDF 32000-1 §11.3.5, §11.6.5; paper §6) ----

/// A backdrop of four colored, partly transparent bands; then, with `mode`, a solid paint, an
/// axial shading and (NChannel) a spot paint over it, and an isolated group with `mode`
/// holding two overlapping paints at opacity 0.8.
dl::DisplayList blendScene(dl::BlendMode mode, bool nchannel) {
    dl::DisplayListBuilder b({0, 0, 64, 64});
    auto color = [&](int i, float alpha, dl::BlendMode m) {
        const float v[4] = {0.15f * float(i % 5), 0.8f - 0.2f * float(i % 4),
                            0.3f + 0.15f * float(i % 3), 0.1f * float(i % 2)};
        return nchannel ? b.addSolidPaint(dl::kDeviceCMYK, v, alpha, m)
                        : b.addSolidPaint(dl::kDeviceRGB, v, alpha, m);
    };
    for (int i = 0; i < 4; ++i) {
        dl::PathBuilder band;
        band.rect(0, 16.0f * float(i), 64, 16);
        b.fillPath(b.addPath(band), 0, dl::FillRule::kNonZero,
                   color(i, i == 3 ? 0.6f : 1.0f, dl::BlendMode::kNormal));
    }
    b.fillPath(b.addPath(star(20, 20, 18)), 0, dl::FillRule::kNonZero, color(5, 0.9f, mode));
    dl::PathBuilder box;
    box.rect(34, 4, 26, 26);
    b.fillPath(b.addPath(box), 0, dl::FillRule::kNonZero,
               axialPaint(b, {30, 4, 60, 30}, {1, 0.2f, 0}, {0, 0.4f, 1}, 0.85f, mode));
    if (nchannel) {
        const uint32_t space = addSeparation(b, "Spot Orange", {0, 0.5f, 1, 0});
        const float tint[1] = {0.7f};
        dl::PathBuilder spot;
        spot.rect(4, 40, 20, 20);
        b.fillPath(b.addPath(spot), 0, dl::FillRule::kNonZero,
                   b.addSolidPaint(space, tint, 0.9f, mode));
    }
    dl::Group group;
    group.isolated = true;
    group.blend = mode;
    group.opacity = 0.8f;
    b.beginGroup(b.addGroup(group));
    dl::PathBuilder a, c;
    a.rect(28, 34, 20, 20);
    c.ellipse(46, 48, 14, 12);
    b.fillPath(b.addPath(a), 0, dl::FillRule::kNonZero, color(6, 1.0f, dl::BlendMode::kNormal));
    b.fillPath(b.addPath(c), 0, dl::FillRule::kNonZero, color(7, 0.7f, dl::BlendMode::kNormal));
    b.endGroup();
    return finish(b);
}

TEST_F(GpuTest, EveryBlendModeMatchesTheCpu) {
    for (int m = 0; m < dl::kBlendModeCount; ++m) {
        const auto mode = dl::BlendMode(m);
        for (auto format : {render::PixelFormat::kRgba8Premultiplied,
                            render::PixelFormat::kNChannel8, render::PixelFormat::kNChannel16}) {
            Frame f;
            f.format = format;
            const bool nchannel = render::isNChannel(format);
            if (nchannel) f.spots = {"Spot Orange"};
            const GpuCpuDiff d = compare(blendScene(mode, nchannel), f);
            EXPECT_TRUE(d.passes(kAllowedDelta, kBudget))
                << dl::blendModeName(mode) << " format " << int(format) << ": " << d.describe();
        }
    }
}

TEST_F(GpuTest, BlendModesAcrossSeveralFramebuffersMatchTheCpu) {
    // 22 spots: 9 layers, more than the 8 draw buffers, so a blend pass runs per framebuffer
    // and each reads its own layers of the backdrop copy.
    std::vector<std::string> spots;
    for (int i = 0; i < 22; ++i) {
        std::string name = "S"; // not "S" + to_string: GCC 12's -Wrestrict false positive
        name += std::to_string(i);
        spots.push_back(name);
    }
    for (auto mode : {dl::BlendMode::kMultiply, dl::BlendMode::kLuminosity}) {
        dl::DisplayListBuilder b({0, 0, 64, 64});
        for (int i = 0; i < 22; ++i) {
            const uint32_t space = addSeparation(b, spots[size_t(i)], {0.1f, 0.4f, 0.2f, 0});
            const float tint[1] = {0.2f + 0.03f * float(i)};
            dl::PathBuilder r;
            r.rect(float(i % 8) * 8, float(i / 8) * 20, 30, 24);
            b.fillPath(b.addPath(r), 0, dl::FillRule::kNonZero,
                       b.addSolidPaint(space, tint, 0.9f, i >= 11 ? mode : dl::BlendMode::kNormal));
        }
        b.fillPath(b.addPath(star(32, 32, 28)), 0, dl::FillRule::kNonZero,
                   cmyk(b, 0.2f, 0.6f, 0.1f, 0.3f, 0.8f));
        Frame f;
        f.format = render::PixelFormat::kNChannel8;
        f.spots = spots;
        const GpuCpuDiff d = compare(finish(b), f);
        EXPECT_TRUE(d.passes(kAllowedDelta, kBudget))
            << dl::blendModeName(mode) << ": " << d.describe();
    }
}

/// A group masked by a soft mask of `kind` whose content is a gradient-like set of gray bars,
/// a clipped disc and a nested masked group; the page has a clip in force around the masked
/// group (which must not clip the mask's content, §11.6.5.2, only the group).
dl::DisplayList softMaskScene(dl::SoftMaskKind kind, bool withTransfer, bool nchannel) {
    dl::DisplayListBuilder b({0, 0, 64, 64});
    dl::PathBuilder page;
    page.rect(0, 0, 64, 64);
    b.fillPath(b.addPath(page), 0, dl::FillRule::kNonZero,
               nchannel ? cmyk(b, 0, 0.1f, 0.4f, 0) : rgb(b, 0.9f, 0.85f, 0.5f));
    auto gray = [&](float v, float alpha) {
        const float c[1] = {v};
        return b.addSolidPaint(dl::kDeviceGray, c, alpha);
    };
    // The inner mask: a disc of white.
    dl::SoftMask inner;
    inner.kind = dl::SoftMaskKind::kAlpha;
    inner.content = b.beginSubList();
    dl::PathBuilder disc;
    disc.ellipse(44, 44, 12, 12);
    b.fillPath(b.addPath(disc), 0, dl::FillRule::kNonZero, gray(1, 0.8f));
    b.endSubList();
    const uint32_t innerMask = b.addSoftMask(std::move(inner));
    dl::SoftMask mask;
    mask.kind = kind;
    mask.content = b.beginSubList();
    for (int i = 0; i < 8; ++i) {
        dl::PathBuilder bar;
        bar.rect(float(i) * 8, 0, 8, 64);
        b.fillPath(b.addPath(bar), 0, dl::FillRule::kNonZero,
                   gray(float(i) / 7.0f, 0.5f + 0.06f * float(i)));
    }
    dl::PathBuilder clip;
    clip.rect(8, 8, 24, 24);
    b.pushClipPath(b.addPath(clip), 0, dl::FillRule::kNonZero);
    b.fillPath(b.addPath(star(20, 20, 16)), 0, dl::FillRule::kNonZero, gray(1, 1));
    b.popClip();
    dl::Group nested;
    nested.softMask = innerMask;
    b.beginGroup(b.addGroup(nested));
    b.fillPath(b.addPath(page), 0, dl::FillRule::kNonZero, gray(0.1f, 1));
    b.endGroup();
    b.endSubList();
    mask.backdropSpace = dl::kDeviceGray;
    if (kind == dl::SoftMaskKind::kLuminosity) mask.backdrop = {0.3f};
    if (withTransfer) {
        dl::SampledFunction tr;
        tr.inputs = 1;
        tr.outputs = 1;
        tr.domain = {0, 1};
        tr.size = {3};
        tr.samples = {1, 0.2f, 0.7f};
        mask.transfer = b.addFunction(std::move(tr));
    }
    dl::PathBuilder window;
    window.ellipse(32, 32, 30, 28);
    b.pushClipPath(b.addPath(window), 0, dl::FillRule::kNonZero);
    dl::Group g;
    g.softMask = b.addSoftMask(std::move(mask));
    g.opacity = 0.9f;
    b.beginGroup(b.addGroup(g));
    b.fillPath(b.addPath(page), 0, dl::FillRule::kNonZero,
               nchannel ? cmyk(b, 0.8f, 0.2f, 0, 0.1f) : rgb(b, 0.1f, 0.3f, 0.9f));
    b.fillPath(b.addPath(star(40, 28, 20)), 0, dl::FillRule::kNonZero,
               nchannel ? cmyk(b, 0, 0.9f, 0.6f, 0, 0.7f) : rgb(b, 0.9f, 0.1f, 0.2f, 0.7f));
    b.endGroup();
    b.popClip();
    return finish(b);
}

TEST_F(GpuTest, SoftMasksMatchTheCpu) {
    for (auto kind :
         {dl::SoftMaskKind::kAlpha, dl::SoftMaskKind::kLuminosity, dl::SoftMaskKind::kLuminance})
        for (bool transfer : {false, true})
            for (auto format :
                 {render::PixelFormat::kRgba8Premultiplied, render::PixelFormat::kNChannel8,
                  render::PixelFormat::kNChannel16}) {
                Frame f;
                f.format = format;
                const GpuCpuDiff d =
                    compare(softMaskScene(kind, transfer, render::isNChannel(format)), f);
                EXPECT_TRUE(d.passes(kAllowedDelta, kBudget))
                    << "kind " << int(kind) << " transfer " << transfer << " format " << int(format)
                    << ": " << d.describe();
            }
}

TEST_F(GpuTest, ASoftMaskInsideClipsPastTheDepthLevelsMatchesTheCpu) {
    // 300 nested clips (past the 254 depth levels: a saved run), then a masked group inside
    // them: the mask's own saved run must not end the clips' run at its pops.
    dl::DisplayListBuilder b({0, 0, 64, 64});
    for (int i = 0; i < 300; ++i) {
        dl::PathBuilder clip;
        clip.rect(1.0f + 0.05f * float(i), 1.0f + 0.05f * float(i), 60, 60);
        b.pushClipPath(b.addPath(clip), 0, dl::FillRule::kNonZero);
    }
    dl::SoftMask mask;
    mask.kind = dl::SoftMaskKind::kAlpha;
    mask.content = b.beginSubList();
    dl::PathBuilder inner;
    inner.rect(10, 10, 30, 30);
    b.pushClipPath(b.addPath(inner), 0, dl::FillRule::kNonZero);
    b.fillPath(b.addPath(star(28, 28, 26)), 0, dl::FillRule::kNonZero, rgb(b, 0, 0, 0, 0.8f));
    b.popClip();
    b.endSubList();
    dl::Group g;
    g.softMask = b.addSoftMask(std::move(mask));
    b.beginGroup(b.addGroup(g));
    dl::PathBuilder all;
    all.rect(0, 0, 64, 64);
    b.fillPath(b.addPath(all), 0, dl::FillRule::kNonZero, rgb(b, 0.2f, 0.7f, 0.3f));
    b.endGroup();
    b.fillPath(b.addPath(star(40, 40, 20)), 0, dl::FillRule::kNonZero, rgb(b, 0.9f, 0.2f, 0.1f));
    for (int i = 0; i < 300; ++i)
        b.popClip();
    b.fillPath(b.addPath(star(50, 14, 12)), 0, dl::FillRule::kNonZero, rgb(b, 0.1f, 0.1f, 0.9f));
    dl::Limits limits;
    limits.maxNestingDepth = 1024;
    auto list = b.build(limits);
    ASSERT_TRUE(list.isOk()) << list.status().toString();
    const GpuCpuDiff d = compare(*list, Frame{});
    EXPECT_TRUE(d.passes(kAllowedDelta, kBudget)) << d.describe();
}

/// Tiling patterns (PDF 32000-1 §8.7.3): a colored cell with overlapping copies (BBox wider
/// than the step) under a rotation and scale, drawn with a blend mode; an uncolored cell
/// painted in two colors at integer alignment; a pattern at paint alpha 0.6 in a clip.
dl::DisplayList patternScene(bool nchannel) {
    dl::DisplayListBuilder b({0, 0, 64, 64});
    auto solid = [&](float r, float g, float bl, float alpha = 1.0f) {
        return nchannel ? cmyk(b, 1 - r, 1 - g, 1 - bl, 0, alpha) : rgb(b, r, g, bl, alpha);
    };
    dl::PathBuilder page;
    page.rect(0, 0, 64, 64);
    b.fillPath(b.addPath(page), 0, dl::FillRule::kNonZero, solid(0.95f, 0.9f, 0.7f));
    auto pattern = [&](auto cell, dl::Rect bbox, float step, dl::Affine matrix, bool colored) {
        dl::TilingPattern p;
        p.cell = b.beginSubList();
        cell();
        b.endSubList();
        p.bbox = bbox;
        p.xStep = p.yStep = step;
        p.matrix = matrix;
        p.colored = colored;
        return b.addPattern(p);
    };
    const uint32_t colored = pattern(
        [&] {
            // A steep gradient under the shapes: between texel centres the period is mixed
            // bilinearly, which interior pixels show.
            dl::PathBuilder cell;
            cell.rect(0, 0, 10, 9);
            b.fillPath(b.addPath(cell), 0, dl::FillRule::kNonZero,
                       axialPaint(b, {0, 0, 10, 0}, {1, 1, 0}, {0, 0.2f, 0.6f}));
            dl::PathBuilder r, c;
            r.rect(0, 0, 6, 6);
            c.ellipse(6, 6, 4, 3);
            b.fillPath(b.addPath(r), 0, dl::FillRule::kNonZero, solid(0.9f, 0.2f, 0.1f));
            b.fillPath(b.addPath(c), 0, dl::FillRule::kNonZero, solid(0.1f, 0.3f, 0.9f, 0.7f));
        },
        {0, 0, 10, 9}, 8, dl::Affine{1.3f, 0.5f, -0.5f, 1.3f, 3, 1}, true);
    const uint32_t stencil = pattern(
        [&] {
            dl::PathBuilder d;
            d.ellipse(4, 4, 3, 3);
            b.fillPath(b.addPath(d), 0, dl::FillRule::kNonZero, solid(0, 0, 0));
        },
        {0, 0, 8, 8}, 8, dl::Affine{}, false);
    auto patternPaint = [&](uint32_t id, float alpha, std::vector<float> color,
                            dl::BlendMode mode = dl::BlendMode::kNormal) {
        dl::Paint paint;
        paint.kind = dl::PaintKind::kPattern;
        paint.pattern = id;
        paint.alpha = alpha;
        paint.blend = mode;
        paint.space = nchannel ? dl::kDeviceCMYK : dl::kDeviceRGB;
        return b.addPaint(paint, color);
    };
    b.fillPath(b.addPath(star(24, 24, 22)), 0, dl::FillRule::kNonZero,
               patternPaint(colored, 1.0f, {}, dl::BlendMode::kMultiply));
    dl::PathBuilder left, right;
    left.rect(36, 2, 26, 28);
    right.rect(2, 40, 30, 22);
    const std::vector<float> green =
        nchannel ? std::vector<float>{0.8f, 0, 0.9f, 0.1f} : std::vector<float>{0.1f, 0.7f, 0.2f};
    const std::vector<float> violet =
        nchannel ? std::vector<float>{0.4f, 0.8f, 0, 0} : std::vector<float>{0.5f, 0.1f, 0.8f};
    b.fillPath(b.addPath(left), 0, dl::FillRule::kNonZero, patternPaint(stencil, 1.0f, green));
    b.fillPath(b.addPath(right), 0, dl::FillRule::kNonZero, patternPaint(stencil, 0.8f, violet));
    dl::PathBuilder clip;
    clip.ellipse(48, 48, 14, 12);
    b.pushClipPath(b.addPath(clip), 0, dl::FillRule::kNonZero);
    b.fillPath(b.addPath(page), 0, dl::FillRule::kNonZero, patternPaint(colored, 0.6f, {}));
    b.popClip();
    return finish(b);
}

TEST_F(GpuTest, TilingPatternsMatchTheCpu) { expectEveryFormatMatches(patternScene); }

TEST_F(GpuTest, APatternsPeriodIsSampledAsTheCpuSamplesIt) {
    // A rotated pattern whose cell is a ramp filling its step, over the whole page: no path
    // edge inside, so every pixel is compared (no edge probes). Between texel centres the
    // period is mixed bilinearly on both backends; nearest sampling would miss by up to half a
    // texel's slope almost everywhere.
    dl::DisplayListBuilder b({0, 0, 64, 64});
    dl::TilingPattern pattern;
    pattern.cell = b.beginSubList();
    dl::PathBuilder cell;
    cell.rect(0, 0, 10, 10);
    b.fillPath(b.addPath(cell), 0, dl::FillRule::kNonZero,
               axialPaint(b, {0, 0, 10, 10}, {0.1f, 0.9f, 0.2f}, {0.9f, 0.1f, 0.7f}));
    b.endSubList();
    pattern.bbox = {0, 0, 10, 10};
    pattern.xStep = pattern.yStep = 10;
    pattern.matrix = {1.2f, 0.7f, -0.7f, 1.2f, 5, 3};
    dl::Paint paint;
    paint.kind = dl::PaintKind::kPattern;
    paint.pattern = b.addPattern(pattern);
    dl::PathBuilder page;
    page.rect(0, 0, 64, 64);
    b.fillPath(b.addPath(page), 0, dl::FillRule::kNonZero, b.addPaint(paint));
    const dl::DisplayList list = finish(b);
    Frame frame;
    std::vector<uint8_t> gpu, cpu;
    ASSERT_TRUE(renderInto(*sGpu, list, frame, gpu).isOk());
    ASSERT_TRUE(renderInto(*sCpu, list, frame, cpu).isOk());
    const GpuCpuDiff d = compareGpuCpu(gpu.data(), cpu.data(), {}, frame.width, frame.height,
                                       frame.channels(), 1, kAllowedDelta);
    // The period's seams (where the ramp restarts) may round either way on either backend.
    EXPECT_TRUE(d.passes(kAllowedDelta, 0.03)) << d.describe();
}

/// Transparency groups over a backdrop of colored bands (PDF 32000-1 §11.4): a non-isolated
/// group whose elements blend (its backdrop removed at the end, at opacity 0.7 and with a group
/// blend mode), an isolated and a non-isolated knockout group of overlapping semi-transparent
/// elements (one with a blend mode), and a masked non-isolated group; with `paper`, the page
/// itself blends with its paper (Multiply at page level).
dl::DisplayList groupScene(bool nchannel, bool paper, dl::BlendMode groupBlend) {
    dl::DisplayListBuilder b({0, 0, 64, 64});
    b.setPaperBackdrop(paper);
    auto color = [&](int i, float alpha, dl::BlendMode m = dl::BlendMode::kNormal) {
        const float v[4] = {0.12f * float(i % 6), 0.85f - 0.18f * float(i % 4),
                            0.25f + 0.2f * float(i % 3), 0.08f * float(i % 3)};
        return nchannel ? b.addSolidPaint(dl::kDeviceCMYK, v, alpha, m)
                        : b.addSolidPaint(dl::kDeviceRGB, v, alpha, m);
    };
    auto rect = [&](float x, float y, float w, float h, uint32_t paint) {
        dl::PathBuilder r;
        r.rect(x, y, w, h);
        b.fillPath(b.addPath(r), 0, dl::FillRule::kNonZero, paint);
    };
    for (int i = 0; i < 4; ++i)
        rect(16.0f * float(i), 0, 16, 64, color(i, i == 2 ? 0.5f : 1.0f));
    if (paper) rect(4, 4, 20, 56, color(9, 0.9f, dl::BlendMode::kMultiply));
    dl::Group nonIsolated;
    nonIsolated.opacity = 0.7f;
    nonIsolated.blend = groupBlend;
    b.beginGroup(b.addGroup(nonIsolated));
    b.fillPath(b.addPath(star(20, 20, 18)), 0, dl::FillRule::kNonZero,
               color(5, 0.8f, dl::BlendMode::kDifference));
    rect(8, 24, 24, 10, color(6, 0.6f, dl::BlendMode::kMultiply));
    b.endGroup();
    for (bool isolated : {true, false}) {
        dl::Group knockout;
        knockout.knockout = true;
        knockout.isolated = isolated;
        b.beginGroup(b.addGroup(knockout));
        // Overlaps with interiors: each element replaces the ones under it.
        const float x = 34, y = isolated ? 2 : 34;
        rect(x, y, 16, 16, color(7, 0.7f));
        rect(x + 6, y + 6, 16, 16,
             color(8, 0.5f, isolated ? dl::BlendMode::kNormal : dl::BlendMode::kScreen));
        b.fillPath(b.addPath(star(x + 22, y + 6, 6)), 0, dl::FillRule::kNonZero,
                   color(3, 0.4f, dl::BlendMode::kMultiply));
        b.endGroup();
    }
    dl::SoftMask mask;
    mask.kind = dl::SoftMaskKind::kLuminosity;
    mask.content = b.beginSubList();
    dl::PathBuilder disc;
    disc.ellipse(16, 48, 12, 12);
    const float white[1] = {1};
    b.fillPath(b.addPath(disc), 0, dl::FillRule::kNonZero,
               b.addSolidPaint(dl::kDeviceGray, white, 0.8f));
    b.endSubList();
    dl::Group masked;
    masked.softMask = b.addSoftMask(std::move(mask));
    b.beginGroup(b.addGroup(masked));
    rect(2, 36, 28, 26, color(4, 0.9f, dl::BlendMode::kHardLight));
    b.endGroup();
    return finish(b);
}

TEST_F(GpuTest, NonIsolatedKnockoutAndPaperGroupsMatchTheCpu) {
    for (bool paper : {false, true})
        for (auto blend : {dl::BlendMode::kNormal, dl::BlendMode::kMultiply, dl::BlendMode::kColor})
            for (auto format :
                 {render::PixelFormat::kRgba8Premultiplied, render::PixelFormat::kNChannel8,
                  render::PixelFormat::kNChannel16}) {
                Frame f;
                f.format = format;
                const GpuCpuDiff d =
                    compare(groupScene(render::isNChannel(format), paper, blend), f);
                EXPECT_TRUE(d.passes(kAllowedDelta, kBudget))
                    << "paper " << paper << " group " << dl::blendModeName(blend) << " format "
                    << int(format) << ": " << d.describe();
            }
}

TEST_F(GpuTest, OverprintMatchesTheCpu) {
    // PDF 32000-1 §11.7.4 in NChannel output: a spot painted with overprint leaves the process
    // inks under it; a DeviceCMYK paint with OPM 1 leaves the inks whose components are 0, with
    // OPM 0 only the spots; one of them with a blend mode and alpha.
    for (auto format : {render::PixelFormat::kNChannel8, render::PixelFormat::kNChannel16}) {
        dl::DisplayListBuilder b({0, 0, 64, 64});
        dl::PathBuilder page;
        page.rect(0, 0, 64, 64);
        b.fillPath(b.addPath(page), 0, dl::FillRule::kNonZero, cmyk(b, 0.2f, 0.5f, 0.1f, 0.3f));
        const uint32_t space = addSeparation(b, "Spot Green", {0.8f, 0, 0.9f, 0.1f});
        const float tint[1] = {0.6f};
        dl::PathBuilder bar;
        bar.rect(0, 20, 64, 12);
        b.fillPath(b.addPath(bar), 0, dl::FillRule::kNonZero, b.addSolidPaint(space, tint));
        auto paint = [&](uint32_t paintSpace, std::vector<float> color, uint8_t mode, float alpha,
                         dl::BlendMode blend = dl::BlendMode::kNormal) {
            dl::Paint p;
            p.space = paintSpace;
            p.overprint = true;
            p.overprintMode = mode;
            p.alpha = alpha;
            p.blend = blend;
            return b.addPaint(p, color);
        };
        b.fillPath(b.addPath(star(16, 16, 14)), 0, dl::FillRule::kNonZero,
                   paint(space, {0.9f}, 0, 1.0f));
        b.fillPath(b.addPath(star(44, 24, 18)), 0, dl::FillRule::kNonZero,
                   paint(dl::kDeviceCMYK, {0.7f, 0, 0.4f, 0}, 1, 0.8f));
        b.fillPath(b.addPath(star(24, 46, 16)), 0, dl::FillRule::kNonZero,
                   paint(dl::kDeviceCMYK, {0, 0.6f, 0, 0.2f}, 0, 1.0f));
        b.fillPath(b.addPath(star(48, 50, 12)), 0, dl::FillRule::kNonZero,
                   paint(dl::kDeviceCMYK, {0.3f, 0, 0, 0.5f}, 1, 0.9f, dl::BlendMode::kMultiply));
        // In knockout groups, isolated and not: the kept inks keep the surface's, the others
        // knock out what the group painted before.
        for (bool isolated : {true, false}) {
            dl::Group knockout;
            knockout.knockout = true;
            knockout.isolated = isolated;
            b.beginGroup(b.addGroup(knockout));
            dl::PathBuilder first;
            first.rect(isolated ? 2 : 34, 2, 26, 16);
            b.fillPath(b.addPath(first), 0, dl::FillRule::kNonZero,
                       cmyk(b, 0, 0.7f, 0.2f, 0, 0.9f));
            b.fillPath(b.addPath(star(isolated ? 16 : 48, 12, 10)), 0, dl::FillRule::kNonZero,
                       paint(dl::kDeviceCMYK, {0.6f, 0, 0, 0.1f}, 1, 0.8f,
                             isolated ? dl::BlendMode::kNormal : dl::BlendMode::kScreen));
            b.endGroup();
        }
        Frame f;
        f.format = format;
        f.spots = {"Spot Green"};
        const GpuCpuDiff d = compare(finish(b), f);
        EXPECT_TRUE(d.passes(kAllowedDelta, kBudget)) << int(format) << ": " << d.describe();
    }
}

TEST_F(GpuTest, AliasedPaintsInsideAnAntialiasedClipMatchTheCpu) {
    // Paints with antialias off (SVG shape-rendering: crispEdges, PDF /AntiAlias false): a
    // pixel is painted in full when at least half of it is covered, while the clip around them
    // stays antialiased; one aliased paint blends, one is in a group.
    for (auto format :
         {render::PixelFormat::kRgba8Premultiplied, render::PixelFormat::kNChannel8}) {
        const bool nchannel = render::isNChannel(format);
        dl::DisplayListBuilder b({0, 0, 64, 64});
        auto paint = [&](float r, float g, float bl, float alpha, bool antialias,
                         dl::BlendMode blend = dl::BlendMode::kNormal) {
            dl::Paint p;
            p.space = nchannel ? dl::kDeviceCMYK : dl::kDeviceRGB;
            p.alpha = alpha;
            p.antialias = antialias;
            p.blend = blend;
            const std::vector<float> ink{1 - r, 1 - g, 1 - bl, 0}, color{r, g, bl};
            return b.addPaint(p, nchannel ? ink : color);
        };
        dl::PathBuilder page;
        page.rect(0, 0, 64, 64);
        b.fillPath(b.addPath(page), 0, dl::FillRule::kNonZero, paint(0.9f, 0.9f, 0.6f, 1, true));
        dl::PathBuilder clip;
        clip.ellipse(32, 32, 29.3f, 25.7f);
        b.pushClipPath(b.addPath(clip), 0, dl::FillRule::kNonZero);
        b.fillPath(b.addPath(star(22, 22, 20.4f)), 0, dl::FillRule::kEvenOdd,
                   paint(0.1f, 0.3f, 0.8f, 1, false));
        dl::PathBuilder slant;
        slant.moveTo(30.3f, 6.2f).lineTo(60.7f, 20.1f).lineTo(44.2f, 58.9f).close();
        b.fillPath(b.addPath(slant), 0, dl::FillRule::kNonZero,
                   paint(0.8f, 0.1f, 0.2f, 0.7f, false, dl::BlendMode::kMultiply));
        dl::Group g;
        g.opacity = 0.8f;
        b.beginGroup(b.addGroup(g));
        dl::PathBuilder box;
        box.rect(6.4f, 36.6f, 30.2f, 20.7f);
        b.fillPath(b.addPath(box), 0, dl::FillRule::kNonZero, paint(0.2f, 0.7f, 0.3f, 1, false));
        b.endGroup();
        b.popClip();
        Frame f;
        f.format = format;
        const GpuCpuDiff d = compare(finish(b), f);
        EXPECT_TRUE(d.passes(kAllowedDelta, kBudget)) << int(format) << ": " << d.describe();
    }
}

/// Mesh shadings (PDF 32000-1 §8.7.4.5.5 – §8.7.4.5.8) in `space`: a curved Coons patch that
/// folds over itself, filled through a star; free-form triangles with a function (t), at
/// alpha 0.8 with a blend mode; a tensor patch filling the page under a clip.
dl::DisplayList meshScene(uint32_t space, uint32_t components) {
    dl::DisplayListBuilder b({0, 0, 64, 64});
    auto corner = [&](int i) {
        std::vector<float> c(components);
        for (uint32_t k = 0; k < components; ++k)
            c[k] = float((i * 3 + int(k) * 5) % 7) / 6.0f;
        return c;
    };
    auto mesh = [&](dl::ShadingKind kind, std::vector<dl::Point> points, std::vector<float> colors,
                    float alpha, dl::BlendMode blend, uint32_t function = dl::kNone) {
        dl::Shading s;
        s.kind = kind;
        s.space = space;
        s.meshPoints = std::move(points);
        s.meshColors = std::move(colors);
        s.function = function;
        dl::Paint paint;
        paint.kind = dl::PaintKind::kShading;
        paint.alpha = alpha;
        paint.blend = blend;
        paint.shading = b.addShading(std::move(s));
        return b.addPaint(paint);
    };
    std::vector<float> corners;
    for (int i = 0; i < 4; ++i)
        for (float v : corner(i))
            corners.push_back(v);
    // p00 p01 p02 p03 p13 p23 p33 p32 p31 p30 p20 p10: a bulging, folded patch.
    const std::vector<dl::Point> coons = {{4, 4},   {10, 30}, {2, 50},  {8, 60}, {30, 70}, {44, 40},
                                          {58, 58}, {62, 36}, {40, 20}, {60, 6}, {40, 12}, {20, 2}};
    b.fillPath(b.addPath(star(32, 32, 30)), 0, dl::FillRule::kNonZero,
               mesh(dl::ShadingKind::kCoonsPatch, coons, corners, 1.0f, dl::BlendMode::kNormal));
    dl::SampledFunction f;
    f.inputs = 1;
    f.outputs = components;
    f.domain = {0, 1};
    f.size = {2};
    for (int i : {1, 2})
        for (float v : corner(i))
            f.samples.push_back(v);
    const uint32_t function = b.addFunction(std::move(f));
    dl::PathBuilder box;
    box.rect(30, 2, 32, 30);
    b.fillPath(b.addPath(box), 0, dl::FillRule::kNonZero,
               mesh(dl::ShadingKind::kFreeFormTriangles,
                    {{32, 4}, {62, 10}, {40, 30}, {62, 10}, {40, 30}, {60, 30}},
                    {0, 1, 0.3f, 1, 0.3f, 0.6f}, 0.8f, dl::BlendMode::kMultiply, function));
    dl::PathBuilder clip;
    clip.ellipse(20, 48, 16, 12);
    b.pushClipPath(b.addPath(clip), 0, dl::FillRule::kNonZero);
    std::vector<dl::Point> tensor = {{0, 34},  {0, 44},  {0, 54},  {0, 64},  {10, 64}, {20, 64},
                                     {30, 64}, {30, 54}, {30, 44}, {30, 34}, {20, 34}, {10, 34},
                                     {14, 40}, {8, 58},  {18, 50}, {22, 38}};
    std::vector<float> tensorCorners;
    for (int i = 2; i < 6; ++i)
        for (float v : corner(i))
            tensorCorners.push_back(v);
    b.fillShading(
        mesh(dl::ShadingKind::kTensorPatch, tensor, tensorCorners, 1.0f, dl::BlendMode::kNormal));
    b.popClip();
    return finish(b);
}

TEST_F(GpuTest, MeshShadingsMatchTheCpu) {
    // RGB meshes into RGB output and CMYK meshes into CMYK: conversions the vertex colors can
    // take before they are interpolated.
    for (auto format : {render::PixelFormat::kRgba8Premultiplied, render::PixelFormat::kNChannel8,
                        render::PixelFormat::kNChannel16}) {
        const bool nchannel = render::isNChannel(format);
        Frame f;
        f.format = format;
        const GpuCpuDiff d =
            compare(meshScene(nchannel ? dl::kDeviceCMYK : dl::kDeviceRGB, nchannel ? 4 : 3), f);
        EXPECT_TRUE(d.passes(kAllowedDelta, kBudget)) << int(format) << ": " << d.describe();
    }
    // An RGB mesh into CMYK goes through the ICC profile, which is not affine over its colors:
    // the CPU converts per pixel, the GPU says so by name.
    Frame f;
    f.format = render::PixelFormat::kNChannel8;
    std::vector<uint8_t> pixels;
    const Status s = renderInto(*sGpu, meshScene(dl::kDeviceRGB, 3), f, pixels);
    EXPECT_EQ(s.code(), ErrorCode::kUnsupported) << s.toString();
    EXPECT_NE(s.message().find("mesh"), std::string::npos) << s.toString();
}

TEST_F(GpuTest, AMeshIsShadedAsTheCpuShadesItAtEveryPixel) {
    // A patch larger than the page, then triangles with a function over half of it: no mesh
    // boundary inside the page but one straight edge, so every pixel is compared (no edge
    // probes) — smooth color is not hidden as edges. Direct colors and the table, RGB and CMYK.
    for (auto format :
         {render::PixelFormat::kRgba8Premultiplied, render::PixelFormat::kNChannel8}) {
        const bool nchannel = render::isNChannel(format);
        dl::DisplayListBuilder b({0, 0, 64, 64});
        const uint32_t n = nchannel ? 4 : 3;
        dl::Shading patch;
        patch.kind = dl::ShadingKind::kCoonsPatch;
        patch.space = nchannel ? dl::kDeviceCMYK : dl::kDeviceRGB;
        patch.meshPoints = {{-8, -8}, {-2, 20}, {-12, 50}, {-8, 72}, {20, 80}, {44, 66},
                            {72, 72}, {80, 40}, {66, 20},  {72, -8}, {40, -2}, {20, -14}};
        for (int i = 0; i < 4; ++i)
            for (uint32_t k = 0; k < n; ++k)
                patch.meshColors.push_back(float((i * 3 + int(k) * 5) % 7) / 6.0f);
        dl::Paint paint;
        paint.kind = dl::PaintKind::kShading;
        paint.shading = b.addShading(std::move(patch));
        b.fillShading(b.addPaint(paint));
        dl::SampledFunction f;
        f.inputs = 1;
        f.outputs = n;
        f.domain = {0, 1};
        f.size = {2};
        for (uint32_t k = 0; k < 2 * n; ++k)
            f.samples.push_back(float(k % 3) / 2.0f);
        dl::Shading triangles;
        triangles.kind = dl::ShadingKind::kFreeFormTriangles;
        triangles.space = nchannel ? dl::kDeviceCMYK : dl::kDeviceRGB;
        triangles.function = b.addFunction(std::move(f));
        triangles.meshPoints = {{32, -20}, {90, -20}, {32, 90}, {90, -20}, {32, 90}, {90, 90}};
        triangles.meshColors = {0, 0.3f, 0.6f, 0.3f, 0.6f, 1};
        dl::Paint ramp;
        ramp.kind = dl::PaintKind::kShading;
        ramp.shading = b.addShading(std::move(triangles));
        b.fillShading(b.addPaint(ramp));
        const dl::DisplayList list = finish(b);
        Frame frame;
        frame.format = format;
        std::vector<uint8_t> gpu, cpu;
        ASSERT_TRUE(renderInto(*sGpu, list, frame, gpu).isOk());
        ASSERT_TRUE(renderInto(*sCpu, list, frame, cpu).isOk());
        const GpuCpuDiff d = compareGpuCpu(gpu.data(), cpu.data(), {}, frame.width, frame.height,
                                           frame.channels(), 1, kAllowedDelta);
        // The triangles' edge at x = 32 and rounding at cell borders.
        EXPECT_TRUE(d.passes(kAllowedDelta, 0.03)) << int(format) << ": " << d.describe();
    }
}

/// Groups inside knockout groups (PDF 32000-1 §11.4.6): each knocks out by its shape. An
/// isolated knockout group holds an opacity group of two overlapping rectangles, a non-isolated
/// group whose element blends (the hard case: its backdrop is the knockout group's initial
/// one), and a group two levels down; a non-isolated knockout group holds a masked group with a
/// blend mode.
dl::DisplayList knockoutNestingScene(bool nchannel) {
    dl::DisplayListBuilder b({0, 0, 64, 64});
    auto color = [&](int i, float alpha, dl::BlendMode m = dl::BlendMode::kNormal) {
        const float v[4] = {0.12f * float(i % 6), 0.85f - 0.18f * float(i % 4),
                            0.25f + 0.2f * float(i % 3), 0.08f * float(i % 3)};
        return nchannel ? b.addSolidPaint(dl::kDeviceCMYK, v, alpha, m)
                        : b.addSolidPaint(dl::kDeviceRGB, v, alpha, m);
    };
    auto rect = [&](float x, float y, float w, float h, uint32_t paint) {
        dl::PathBuilder r;
        r.rect(x, y, w, h);
        b.fillPath(b.addPath(r), 0, dl::FillRule::kNonZero, paint);
    };
    for (int i = 0; i < 4; ++i)
        rect(0, 16.0f * float(i), 64, 16, color(i, i == 1 ? 0.6f : 1.0f));
    dl::Group knockout;
    knockout.knockout = true;
    knockout.isolated = true;
    b.beginGroup(b.addGroup(knockout));
    rect(2, 2, 30, 20, color(5, 0.8f));
    dl::Group opacity;
    opacity.opacity = 0.6f;
    b.beginGroup(b.addGroup(opacity));
    rect(10, 6, 16, 16, color(6, 1.0f));
    rect(18, 12, 16, 16, color(7, 0.7f));
    b.endGroup();
    dl::Group nonIsolated;
    nonIsolated.opacity = 0.9f;
    b.beginGroup(b.addGroup(nonIsolated));
    b.fillPath(b.addPath(star(24, 34, 12)), 0, dl::FillRule::kNonZero,
               color(8, 0.9f, dl::BlendMode::kMultiply));
    b.endGroup();
    dl::Group outer, inner;
    outer.opacity = 0.8f;
    inner.opacity = 0.7f;
    b.beginGroup(b.addGroup(outer));
    b.beginGroup(b.addGroup(inner));
    rect(4, 20, 14, 14, color(9, 1.0f));
    b.endGroup();
    rect(8, 26, 14, 10, color(10, 0.5f));
    b.endGroup();
    b.endGroup();
    knockout.isolated = false;
    b.beginGroup(b.addGroup(knockout));
    rect(36, 34, 24, 24, color(11, 0.6f, dl::BlendMode::kScreen));
    dl::SoftMask mask;
    mask.kind = dl::SoftMaskKind::kAlpha;
    mask.content = b.beginSubList();
    dl::PathBuilder disc;
    disc.ellipse(48, 46, 12, 10);
    const float black[1] = {0};
    b.fillPath(b.addPath(disc), 0, dl::FillRule::kNonZero,
               b.addSolidPaint(dl::kDeviceGray, black, 0.9f));
    b.endSubList();
    dl::Group masked;
    masked.softMask = b.addSoftMask(std::move(mask));
    masked.blend = dl::BlendMode::kDifference;
    b.beginGroup(b.addGroup(masked));
    rect(40, 38, 22, 20, color(12, 0.8f));
    b.endGroup();
    b.endGroup();
    return finish(b);
}

TEST_F(GpuTest, GroupsInsideKnockoutGroupsMatchTheCpu) {
    expectEveryFormatMatches(knockoutNestingScene);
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
