#include "image_compare.h"

#include "tessera/dl/assert.h"

#include <algorithm>
#include <cstdlib>

namespace tessera::test {
namespace {

/// One premultiplied pixel, optionally composited over white (c + (255 − a); PDF 32000-1
/// §11.3.3's source-over with an opaque white backdrop, in premultiplied form).
struct Pixel {
    int c[4];
};

Pixel load(const uint8_t* p, bool overWhite) {
    if (!overWhite) return {{p[0], p[1], p[2], p[3]}};
    const int cover = 255 - p[3];
    return {{std::min(255, p[0] + cover), std::min(255, p[1] + cover), std::min(255, p[2] + cover),
             255}};
}

/// Largest channel delta of one pixel pair; adds the four deltas to `sum`.
uint32_t pixelDelta(const Pixel& a, const Pixel& b, uint64_t& sum) {
    uint32_t worst = 0;
    for (int k = 0; k < 4; ++k) {
        const auto delta = uint32_t(std::abs(a.c[k] - b.c[k]));
        sum += delta;
        worst = std::max(worst, delta);
    }
    return worst;
}

void checkSameSize(const render::RgbaImage& a, const render::RgbaImage& b) {
    TESSERA_CHECK(a.width() == b.width() && a.height() == b.height());
}

} // namespace

DiffStats compare(const render::RgbaImage& a, const render::RgbaImage& b, uint32_t threshold,
                  bool overWhite) {
    checkSameSize(a, b);
    DiffStats stats;
    stats.pixels = uint64_t(a.width()) * a.height();
    uint64_t sum = 0;
    const uint8_t* pa = a.data();
    const uint8_t* pb = b.data();
    for (uint64_t i = 0; i < stats.pixels; ++i, pa += 4, pb += 4) {
        const uint32_t worst = pixelDelta(load(pa, overWhite), load(pb, overWhite), sum);
        stats.maxDelta = std::max(stats.maxDelta, worst);
        if (worst > threshold) ++stats.pixelsOver;
    }
    if (stats.pixels != 0) stats.meanAbs = double(sum) / double(stats.pixels * 4);
    return stats;
}

render::RgbaImage diffImage(const render::RgbaImage& a, const render::RgbaImage& b,
                            uint32_t threshold, bool overWhite) {
    checkSameSize(a, b);
    render::RgbaImage out(a.width(), a.height());
    const uint64_t count = uint64_t(a.width()) * a.height();
    const uint8_t* pa = a.data();
    const uint8_t* pb = b.data();
    uint8_t* po = out.data();
    for (uint64_t i = 0; i < count; ++i, pa += 4, pb += 4, po += 4) {
        const Pixel x = load(pa, overWhite);
        uint64_t unused = 0;
        if (pixelDelta(x, load(pb, overWhite), unused) > threshold) {
            po[0] = 255, po[1] = 0, po[2] = 0, po[3] = 255;
            continue;
        }
        // Luma of `a` over white, squeezed into 200..255 so that red stands out.
        const Pixel w = load(pa, true);
        const int luma = (w.c[0] * 77 + w.c[1] * 150 + w.c[2] * 29) >> 8;
        const auto gray = uint8_t(200 + luma * 55 / 255);
        po[0] = po[1] = po[2] = gray;
        po[3] = 255;
    }
    return out;
}

render::RgbaImage flattenOverWhite(const render::RgbaImage& image) {
    render::RgbaImage out(image.width(), image.height());
    const uint64_t count = uint64_t(image.width()) * image.height();
    for (uint64_t i = 0; i < count; ++i) {
        const Pixel p = load(image.data() + i * 4, true);
        for (int k = 0; k < 4; ++k) out.data()[i * 4 + k] = uint8_t(p.c[k]);
    }
    return out;
}

} // namespace tessera::test
