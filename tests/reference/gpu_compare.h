#pragma once
// GPU vs CPU comparison (issue #5 tolerances): the two backends' images are compared outside the
// edge pixels — pixels a path's boundary crosses, where MSAA samples and analytic coverage give
// different values. An edge pixel is one where any of the CPU's "probe" renders differ from its
// antialiased render: its aliased render, and aliased renders with the page shifted by half a
// pixel each way (a pixel whose sampled value is the same under every shift has no boundary
// through it), grown by one pixel. Analytic coverage alone cannot tell: where the winding is 2
// over part of a pixel, its accumulated area can read as full coverage. Outside the edges every
// channel must agree within `maxDelta`, except a budget (fraction) of those pixels.

#include "tessera/render/render_target.h"
#include "tessera/render/renderer.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

namespace tessera::testing {

/// The CPU renders whose differences from its antialiased render mark the edge pixels: aliased,
/// and aliased with the page shifted by half a pixel four ways.
inline std::vector<render::RenderOptions> edgeProbeOptions(const render::RenderOptions& options) {
    const float shifts[5][2] = {{0, 0}, {-0.5f, -0.5f}, {0.5f, -0.5f}, {-0.5f, 0.5f}, {0.5f, 0.5f}};
    std::vector<render::RenderOptions> probes;
    for (const auto& shift : shifts) {
        render::RenderOptions probe = options;
        probe.antialias = false;
        probe.pageToDevice = options.pageToDevice.then(dl::Affine{1, 0, 0, 1, shift[0], shift[1]});
        probes.push_back(probe);
    }
    return probes;
}

struct GpuCpuDiff {
    uint64_t pixels = 0;     ///< compared (non-edge) pixels
    uint64_t edgePixels = 0; ///< skipped
    uint64_t over = 0;       ///< compared pixels with a channel delta > maxDelta
    uint32_t maxDelta = 0;   ///< largest channel delta over the compared pixels (8-bit units)
    uint32_t worstX = 0, worstY = 0;
    bool passes(uint32_t allowed, double budget) const {
        return maxDelta <= allowed || double(over) <= budget * double(pixels);
    }
    std::string describe() const {
        std::ostringstream s;
        s << "max delta " << maxDelta << " at (" << worstX << "," << worstY << "), " << over
          << " of " << pixels << " compared pixels over, " << edgePixels << " edge pixels skipped";
        return s.str();
    }
};

/// Images as rows of `channels` samples of `bytesPerSample` (1 or 2) bytes, `width` × `height`.
/// 16-bit deltas are compared in 8-bit units (delta / 257).
inline GpuCpuDiff compareGpuCpu(const uint8_t* gpu, const uint8_t* cpuAa,
                                const std::vector<const uint8_t*>& probes, uint32_t width,
                                uint32_t height, uint32_t channels, uint32_t bytesPerSample,
                                uint32_t allowed) {
    auto sample = [&](const uint8_t* image, size_t pixel, uint32_t c) -> uint32_t {
        const size_t at = (pixel * channels + c) * bytesPerSample;
        if (bytesPerSample == 2) return uint32_t(image[at]) | uint32_t(image[at + 1]) << 8;
        return image[at];
    };
    const uint32_t unit = bytesPerSample == 2 ? 257 : 1;
    std::vector<uint8_t> edge(size_t(width) * height, 0);
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x) {
            const size_t p = size_t(y) * width + x;
            bool differs = false;
            // By more than the tolerance: the CPU's aliased and antialiased paths may round a
            // composite differently by a step or two where no boundary is near.
            for (const uint8_t* probe : probes)
                for (uint32_t c = 0; c < channels && !differs; ++c)
                    differs = std::abs(int32_t(sample(cpuAa, p, c)) -
                                       int32_t(sample(probe, p, c))) > int32_t(allowed * unit);
            if (!differs) continue;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int64_t nx = int64_t(x) + dx, ny = int64_t(y) + dy;
                    if (nx >= 0 && ny >= 0 && nx < width && ny < height)
                        edge[size_t(ny) * width + size_t(nx)] = 1;
                }
        }
    GpuCpuDiff d;
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x) {
            const size_t p = size_t(y) * width + x;
            if (edge[p]) {
                ++d.edgePixels;
                continue;
            }
            ++d.pixels;
            uint32_t worst = 0;
            for (uint32_t c = 0; c < channels; ++c) {
                const uint32_t a = sample(gpu, p, c), b = sample(cpuAa, p, c);
                worst = std::max(worst, uint32_t(std::abs(int32_t(a) - int32_t(b))));
            }
            worst = (worst + unit / 2) / unit;
            if (worst > allowed) ++d.over;
            if (worst > d.maxDelta) {
                d.maxDelta = worst;
                d.worstX = x;
                d.worstY = y;
            }
        }
    return d;
}

} // namespace tessera::testing
