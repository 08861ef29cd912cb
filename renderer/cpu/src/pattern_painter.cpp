#include "tessera/cpu/pattern_painter.h"

#include "tessera/scene/pattern_period.h"
#include "tile_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

namespace tessera::cpu {
namespace {

/// Copies of the cell composited into one period at most (a BBox many steps wide).
constexpr uint64_t kMaxCopies = 4096;

template <typename T> T load(const uint8_t* p) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    return v;
}

template <typename T> void store(uint8_t* p, float v) {
    const T s = T(std::lround(v));
    std::memcpy(p, &s, sizeof(T));
}

/// `src` over `dst`, premultiplied readback pixels of `samples` samples of T (alpha last).
template <typename T> void over(uint8_t* dst, const uint8_t* src, uint32_t samples, float max) {
    const float alpha = float(load<T>(src + (samples - 1) * sizeof(T))) / max;
    if (alpha <= 0.0f) return;
    for (uint32_t s = 0; s < samples; ++s) {
        const float d = float(load<T>(dst + s * sizeof(T)));
        store<T>(dst + s * sizeof(T),
                 std::min(max, float(load<T>(src + s * sizeof(T))) + (1.0f - alpha) * d));
    }
}

/// Readback (premultiplied ink) → source form (premultiplied complement α − α·ink) in place;
/// for an uncolored pattern, `color` × the pixel's alpha instead.
template <typename T>
void toSource(uint8_t* pixel, uint32_t samples, bool nchannel, const uint8_t* color, float max) {
    const float alpha = float(load<T>(pixel + (samples - 1) * sizeof(T)));
    if (color != nullptr) {
        for (uint32_t s = 0; s < samples; ++s)
            store<T>(pixel + s * sizeof(T), float(load<T>(color + s * sizeof(T))) * alpha / max);
        return;
    }
    if (!nchannel) return;
    for (uint32_t s = 0; s + 1 < samples; ++s)
        store<T>(pixel + s * sizeof(T),
                 std::max(0.0f, alpha - float(load<T>(pixel + s * sizeof(T)))));
}

template <typename T> void scale(uint8_t* pixel, uint32_t samples, float factor) {
    for (uint32_t s = 0; s < samples; ++s)
        store<T>(pixel + s * sizeof(T), float(load<T>(pixel + s * sizeof(T))) * factor);
}

Status patternError(const std::string& what) {
    return {ErrorCode::kLimitExceeded, "tiling pattern: " + what};
}

} // namespace

Result<std::unique_ptr<scene::RowSource>>
CpuPatternPainter::build(const dl::DisplayList& list, const dl::Paint& paint,
                         const render::RenderOptions& options, const render::PixelLayout& layout,
                         const uint8_t* color) const {
    const dl::TilingPattern& pattern = list.data().patterns[paint.pattern];
    const dl::Affine cellToDevice = pattern.matrix.then(options.pageToDevice);
    const dl::Rect& bbox = pattern.bbox;
    const float bboxWidth = bbox.x1 - bbox.x0, bboxHeight = bbox.y1 - bbox.y0;
    if (!cellToDevice.isFinite() || cellToDevice.determinant() == 0 ||
        !std::isfinite(cellToDevice.determinant()) || !(pattern.xStep > 0) ||
        !(pattern.yStep > 0) || !(bboxWidth > 0) || !(bboxHeight > 0))
        return std::unique_ptr<scene::RowSource>(); // paints nothing (degenerate)
    // One period's raster at about the device resolution along each cell axis, a whole number
    // of raster pixels per step so that copies land on pixel boundaries.
    const float perX = std::hypot(cellToDevice.a, cellToDevice.b);
    const float perY = std::hypot(cellToDevice.c, cellToDevice.d);
    double stepX = std::max(1.0, std::round(double(pattern.xStep) * perX));
    double stepY = std::max(1.0, std::round(double(pattern.yStep) * perY));
    if (stepX * stepY > double(kMaxPeriodPixels)) {
        const double shrink = std::sqrt(double(kMaxPeriodPixels) / (stepX * stepY));
        stepX = std::max(1.0, std::floor(stepX * shrink));
        stepY = std::max(1.0, std::floor(stepY * shrink));
    }
    const auto periodW = uint32_t(stepX), periodH = uint32_t(stepY);
    const float sx = float(stepX / pattern.xStep), sy = float(stepY / pattern.yStep);
    // The cell within its BBox, rendered once (cell → raster: BBox origin at 0, scaled).
    const double cellW = std::ceil(double(bboxWidth) * sx),
                 cellH = std::ceil(double(bboxHeight) * sy);
    const double copiesX = std::ceil(cellW / stepX) + 1, copiesY = std::ceil(cellH / stepY) + 1;
    if (cellW * cellH > double(kMaxPeriodPixels) * 4)
        return patternError("the cell's BBox (" + std::to_string(uint64_t(cellW)) + "x" +
                            std::to_string(uint64_t(cellH)) + " px) is over " +
                            std::to_string(kMaxPeriodPixels * 4) + " pixels");
    if (copiesX * copiesY > double(kMaxCopies))
        return patternError("the BBox spans more than " + std::to_string(kMaxCopies) + " steps");
    const auto width = uint32_t(std::max(1.0, cellW)), height = uint32_t(std::max(1.0, cellH));
    render::RenderOptions cellOptions = options;
    cellOptions.width = width;
    cellOptions.height = height;
    cellOptions.region = {};
    cellOptions.displaySpace.clear();
    cellOptions.pageToDevice =
        dl::Affine::translate(-bbox.x0, -bbox.y0).then(dl::Affine::scale(sx, sy));
    auto geometry = scene::SceneGeometry::buildCell(list, pattern.cell, cellOptions, layout, mPool,
                                                    mStrokers, *this);
    if (!geometry) return geometry.status();
    const render::RenderTarget probe{layout.format, 0, 0, 0, nullptr, layout.spots};
    const auto pixelBytes = uint32_t(probe.bytesPerPixel());
    const uint32_t samples = probe.channels();
    std::vector<uint8_t> cell(size_t(width) * height * pixelBytes);
    const render::RenderTarget target{
        layout.format, width, height, size_t(width) * pixelBytes, cell.data(), layout.spots};
    constexpr uint32_t kTile = 256;
    scene::PreparedScene prepared;
    prepared.prepare(**geometry, {0, 0, width, height}, kTile);
    TileRenderer tiles;
    for (uint32_t t = 0; t < prepared.tileColumns() * prepared.tileRows(); ++t)
        tiles.render(prepared, t, target, kTile, options.antialias);
    // The period: every copy of the cell that overlaps it, later steps over earlier.
    const bool wide = layout.format == render::PixelFormat::kNChannel16;
    const float max = wide ? 65535.0f : 255.0f;
    std::vector<uint8_t> period(size_t(periodW) * periodH * pixelBytes, 0);
    for (uint32_t y = 0; y < periodH; ++y)
        for (uint32_t x = 0; x < periodW; ++x) {
            uint8_t* dst = period.data() + (size_t(y) * periodW + x) * pixelBytes;
            // Cell pixel (x + k·step, y + l·step) is the copy k steps left, l steps down.
            const uint32_t ks = x < width ? (width - 1 - x) / periodW : 0;
            const uint32_t ls = y < height ? (height - 1 - y) / periodH : 0;
            if (x >= width || y >= height) continue;
            for (int64_t l = ls; l >= 0; --l)
                for (int64_t k = ks; k >= 0; --k) {
                    const size_t u = x + size_t(k) * periodW, v = y + size_t(l) * periodH;
                    const uint8_t* src = cell.data() + (v * width + u) * pixelBytes;
                    if (wide)
                        over<uint16_t>(dst, src, samples, max);
                    else
                        over<uint8_t>(dst, src, samples, max);
                }
        }
    const bool nchannel = render::isNChannel(layout.format);
    const float alpha = std::clamp(paint.alpha, 0.0f, 1.0f);
    for (size_t p = 0; p < size_t(periodW) * periodH; ++p) {
        uint8_t* pixel = period.data() + p * pixelBytes;
        if (wide) {
            toSource<uint16_t>(pixel, samples, nchannel, color, max);
            if (color == nullptr && alpha < 1.0f) scale<uint16_t>(pixel, samples, alpha);
        } else {
            toSource<uint8_t>(pixel, samples, nchannel, color, max);
            if (color == nullptr && alpha < 1.0f) scale<uint8_t>(pixel, samples, alpha);
        }
    }
    const dl::Affine deviceToPeriod = cellToDevice.inverse().then(cellOptions.pageToDevice);
    return std::unique_ptr<scene::RowSource>(new scene::PatternPeriod(
        std::move(period), periodW, periodH, pixelBytes, wide, deviceToPeriod));
}

} // namespace tessera::cpu
