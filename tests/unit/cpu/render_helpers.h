#pragma once
// Test helpers: build small display lists and render them on the CPU backend.

#include "tessera/cpu/cpu_renderer.h"
#include "tessera/dl/builder.h"

#include <gtest/gtest.h>
#include <string>
#include <vector>

namespace tessera::testing {

/// Renders `list` into `target` (width × height) on a fresh CPU renderer; expects success.
inline void renderCpuInto(const dl::DisplayList& list, const render::RenderTarget& target,
                          uint32_t width, uint32_t height, uint32_t threads = 1,
                          uint32_t tileSize = 256, dl::Affine pageToDevice = {}) {
    auto renderer = cpu::createCpuRenderer(threads);
    render::RenderOptions options;
    options.width = width;
    options.height = height;
    options.pageToDevice = pageToDevice;
    options.tileSize = tileSize;
    options.threads = threads;
    const Status status = renderer->render(list, target, options);
    EXPECT_TRUE(status.isOk()) << status.toString();
}

inline render::RgbaImage renderCpu(const dl::DisplayList& list, uint32_t width, uint32_t height,
                                   uint32_t threads = 1, uint32_t tileSize = 256,
                                   dl::Affine pageToDevice = {}) {
    render::RgbaImage image(width, height);
    renderCpuInto(list, image.target(), width, height, threads, tileSize, pageToDevice);
    return image;
}

/// As renderCpu, into NChannel output (CMYK + `spots`, `depth` bits).
inline render::NChannelImage renderCpuNChannel(const dl::DisplayList& list, uint32_t width,
                                               uint32_t height, std::vector<std::string> spots,
                                               uint32_t depth = 8, uint32_t tileSize = 256,
                                               uint32_t threads = 1) {
    render::NChannelImage image(width, height, std::move(spots), depth);
    renderCpuInto(list, image.target(), width, height, threads, tileSize);
    return image;
}

/// Sum of alpha over the image divided by 255: the covered area in pixels.
inline double coveredArea(const render::RgbaImage& image) {
    double sum = 0;
    for (size_t i = 3; i < image.sizeBytes(); i += 4)
        sum += image.data()[i];
    return sum / 255.0;
}

inline dl::DisplayList fillList(const dl::PathBuilder& path, dl::FillRule rule, float r = 0,
                                float g = 0, float b = 0, float w = 100, float h = 100) {
    dl::DisplayListBuilder builder({0, 0, w, h});
    const float color[3] = {r, g, b};
    builder.fillPath(builder.addPath(path), 0, rule, builder.addSolidPaint(dl::kDeviceRGB, color));
    auto list = builder.build();
    EXPECT_TRUE(list.isOk()) << list.status().toString();
    return std::move(list).value();
}

/// A Separation space for spot `name` whose alternate is DeviceCMYK, tinting linearly from
/// no ink to `cmykAtFullTint`.
inline uint32_t addSeparation(dl::DisplayListBuilder& b, const std::string& name,
                              std::vector<float> cmykAtFullTint) {
    dl::SampledFunction tint;
    tint.inputs = 1;
    tint.outputs = 4;
    tint.domain = {0, 1};
    tint.size = {2};
    tint.samples = {0, 0, 0, 0};
    tint.samples.insert(tint.samples.end(), cmykAtFullTint.begin(), cmykAtFullTint.end());
    dl::ColorSpace cs;
    cs.kind = dl::ColorSpaceKind::kSeparation;
    cs.components = 1;
    cs.colorants = {name};
    cs.alternate = dl::kDeviceCMYK;
    cs.tintTransform = b.addFunction(std::move(tint));
    return b.addColorSpace(std::move(cs));
}

} // namespace tessera::testing
