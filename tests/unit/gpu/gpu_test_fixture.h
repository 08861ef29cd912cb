#pragma once
// What the GPU tests share (gpu_test.cpp, gpu_transparency_test.cpp): one GPU renderer on
// llvmpipe and one CPU renderer per run, compare() of the two with gpu_compare.h's edge probes,
// and small display-list builders.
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

constexpr uint32_t kAllowedDelta = 2; // issue #5: 2/255 outside edge pixels

/// llvmpipe, unless TESSERA_GPU_TEST_DEVICE says otherwise (tests/bench/gpu-check.sh runs these
/// tests on a real GPU with "hardware").
inline gpu::DevicePreference testDevice() {
    const char* name = std::getenv("TESSERA_GPU_TEST_DEVICE");
    auto parsed = gpu::parseDevicePreference(name ? name : "software");
    return parsed ? *parsed : gpu::DevicePreference::kSoftware;
}
inline bool onLlvmpipe() { return testDevice() == gpu::DevicePreference::kSoftware; }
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

    inline static gpu::GpuRenderer* sGpu = nullptr;
    inline static render::Renderer* sCpu = nullptr;
};

inline dl::DisplayList finish(dl::DisplayListBuilder& b) {
    auto list = b.build();
    EXPECT_TRUE(list.isOk()) << list.status().toString();
    return std::move(list).value();
}

inline uint32_t rgb(dl::DisplayListBuilder& b, float r, float g, float bl, float alpha = 1.0f) {
    const float c[3] = {r, g, bl};
    return b.addSolidPaint(dl::kDeviceRGB, c, alpha);
}

inline uint32_t cmyk(dl::DisplayListBuilder& b, float c, float m, float y, float k,
                     float alpha = 1.0f) {
    const float v[4] = {c, m, y, k};
    return b.addSolidPaint(dl::kDeviceCMYK, v, alpha);
}

/// An axial shading paint along `line` (x0, y0, x1, y1) from RGB `from` to `to`, unextended.
inline uint32_t axialPaint(dl::DisplayListBuilder& b, std::array<float, 4> line,
                           std::array<float, 3> from, std::array<float, 3> to, float alpha = 1.0f,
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
inline dl::PathBuilder star(float cx, float cy, float r) {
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
inline dl::DisplayList mixedScene(bool nchannel, const std::vector<std::string>& spots = {}) {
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

} // namespace tessera::testing
