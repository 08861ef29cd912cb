#include "tessera/scene/pattern_period.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace tessera::scene {
namespace {

float wrap(float v, uint32_t n) {
    const float w = v - std::floor(v / float(n)) * float(n);
    return w >= float(n) ? 0.0f : w;
}

} // namespace

void PatternPeriod::shadeRow(float x, float y, uint32_t count, uint8_t* out) const {
    for (uint32_t i = 0; i < count; ++i) {
        const dl::Point p = mDeviceToPeriod.apply({x + float(i) + 0.5f, y + 0.5f});
        sample(p.x, p.y, out + size_t(i) * mPixelBytes);
    }
}

void PatternPeriod::sample(float px, float py, uint8_t* out) const {
    const float x = wrap(px, mWidth), y = wrap(py, mHeight);
    const float fx = x - std::floor(x), fy = y - std::floor(y);
    if (std::fabs(fx - 0.5f) < kOnCentre && std::fabs(fy - 0.5f) < kOnCentre) {
        const uint32_t ix = std::min(uint32_t(x), mWidth - 1);
        const uint32_t iy = std::min(uint32_t(y), mHeight - 1);
        std::memcpy(out, at(ix, iy), mPixelBytes);
        return;
    }
    // Bilinear between the four texel centres around the point, wrapping at the edges.
    const float sx = x - 0.5f, sy = y - 0.5f;
    const float x0f = std::floor(sx), y0f = std::floor(sy);
    const float wx = sx - x0f, wy = sy - y0f;
    const uint32_t x0 = uint32_t(int64_t(x0f) + mWidth) % mWidth, x1 = (x0 + 1) % mWidth;
    const uint32_t y0 = uint32_t(int64_t(y0f) + mHeight) % mHeight, y1 = (y0 + 1) % mHeight;
    if (mWide)
        blend<uint16_t>(at(x0, y0), at(x1, y0), at(x0, y1), at(x1, y1), wx, wy, out);
    else
        blend<uint8_t>(at(x0, y0), at(x1, y0), at(x0, y1), at(x1, y1), wx, wy, out);
}

template <typename T>
void PatternPeriod::blend(const uint8_t* a, const uint8_t* b, const uint8_t* c, const uint8_t* d,
                          float wx, float wy, uint8_t* out) const {
    const uint32_t samples = mPixelBytes / sizeof(T);
    for (uint32_t s = 0; s < samples; ++s) {
        T va, vb, vc, vd;
        std::memcpy(&va, a + s * sizeof(T), sizeof(T));
        std::memcpy(&vb, b + s * sizeof(T), sizeof(T));
        std::memcpy(&vc, c + s * sizeof(T), sizeof(T));
        std::memcpy(&vd, d + s * sizeof(T), sizeof(T));
        const float top = float(va) + (float(vb) - float(va)) * wx;
        const float bottom = float(vc) + (float(vd) - float(vc)) * wx;
        const T v = T(top + (bottom - top) * wy + 0.5f);
        std::memcpy(out + s * sizeof(T), &v, sizeof(T));
    }
}

} // namespace tessera::scene
