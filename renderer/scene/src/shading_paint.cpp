#include "tessera/scene/shading_paint.h"

#include "tessera/render/color_convert.h"
#include "tessera/scene/working_pixel.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tessera::scene {
namespace {

/// Entries of the 1-D table over s in [0, 1]: a full-range gradient steps by a quarter of an
/// 8-bit level between neighbours.
constexpr uint32_t kAxialEntries = 1024;
/// Entries per side of the function-based table (bilinear between them).
constexpr uint32_t kFunctionEntries = 128;

Status unsupportedShading(const dl::Shading& s) {
    return {ErrorCode::kUnsupported, std::string("shading (") + dl::shadingKindName(s.kind) +
                                         ") is not drawn by the cpu or gpu backend yet (issue #6)"};
}

/// Shading color at function input(s) `in` as a working pixel.
void shadeEntry(const dl::DisplayList& list, const dl::Shading& shading, const float* in,
                uint32_t inputs, const render::ColorConverter& converter, float alpha,
                render::PixelFormat format, uint8_t* out) {
    // The validator makes the function's outputs the space's components (at most 32).
    float components[64] = {};
    const dl::SampledFunction& f = list.data().functions[shading.function];
    render::evaluateFunction(f, std::span<const float>(in, inputs),
                             std::span<float>(components, std::min<uint32_t>(f.outputs, 64)));
    const uint32_t n = list.colorSpace(shading.space).components;
    float inks[render::kMaxOutputInks];
    converter.convert(shading.space, std::span<const float>(components, n),
                      std::span<float>(inks, converter.output().inks()));
    toWorkingPixel(inks, converter.output().inks(), alpha, format, out);
}

/// out = a + (b − a)·w per sample, rounded, for working pixels of T.
template <typename T>
void lerpPixel(const uint8_t* a, const uint8_t* b, float w, uint32_t samples, uint8_t* out) {
    const T* pa = reinterpret_cast<const T*>(a);
    const T* pb = reinterpret_cast<const T*>(b);
    T* po = reinterpret_cast<T*>(out);
    for (uint32_t c = 0; c < samples; ++c)
        po[c] = T(float(pa[c]) + (float(pb[c]) - float(pa[c])) * w + 0.5f);
}

void lerp(const uint8_t* a, const uint8_t* b, float w, uint32_t pixelBytes, bool wide,
          uint8_t* out) {
    if (wide)
        lerpPixel<uint16_t>(a, b, w, pixelBytes / 2, out);
    else
        lerpPixel<uint8_t>(a, b, w, pixelBytes, out);
}

} // namespace

Result<ShadingPaint> ShadingPaint::build(const dl::DisplayList& list, const dl::Paint& paint,
                                         const dl::Affine& pageToDevice,
                                         const render::ColorConverter& converter,
                                         render::PixelFormat format, uint32_t pixelBytes) {
    const dl::Shading& s = list.data().shadings[paint.shading];
    ShadingPaint out;
    switch (s.kind) {
    case dl::ShadingKind::kFunction: out.mKind = Kind::kFunction; break;
    case dl::ShadingKind::kAxial: out.mKind = Kind::kAxial; break;
    case dl::ShadingKind::kRadial: out.mKind = Kind::kRadial; break;
    default: return unsupportedShading(s);
    }
    const dl::Affine shadingToDevice = list.transform(paint.transform).then(pageToDevice);
    out.mDeviceToShading = shadingToDevice.inverse();
    out.mPixelBytes = pixelBytes;
    out.mWide = format == render::PixelFormat::kNChannel16;
    out.mCoords = s.coords;
    out.mExtend = s.extend;
    out.mDomain = s.domain;
    out.mHasBBox = !s.bbox.isEmpty();
    out.mBBox = s.bbox;
    out.mDeviceBounds = out.mHasBBox ? shadingToDevice.mapRect(s.bbox) : dl::Rect::empty();
    const float alpha = std::clamp(paint.alpha, 0.0f, 1.0f);
    if (out.mKind == Kind::kFunction) {
        out.mShadingToDomain = s.functionMatrix.inverse();
        out.mTableSize = kFunctionEntries;
        out.mTable.resize(size_t(kFunctionEntries) * kFunctionEntries * pixelBytes);
        for (uint32_t j = 0; j < kFunctionEntries; ++j)
            for (uint32_t i = 0; i < kFunctionEntries; ++i) {
                const float in[2] = {
                    s.domain[0] + (s.domain[1] - s.domain[0]) * float(i) / (kFunctionEntries - 1),
                    s.domain[2] + (s.domain[3] - s.domain[2]) * float(j) / (kFunctionEntries - 1)};
                shadeEntry(list, s, in, 2, converter, alpha, format,
                           out.mTable.data() + (size_t(j) * kFunctionEntries + i) * pixelBytes);
            }
    } else {
        out.mTableSize = kAxialEntries;
        out.mTable.resize(size_t(kAxialEntries) * pixelBytes);
        for (uint32_t i = 0; i < kAxialEntries; ++i) {
            // t = t0 + s·(t1 − t0) (§8.7.4.5.3, §8.7.4.5.4).
            const float t =
                s.domain[0] + (s.domain[1] - s.domain[0]) * float(i) / (kAxialEntries - 1);
            shadeEntry(list, s, &t, 1, converter, alpha, format,
                       out.mTable.data() + size_t(i) * pixelBytes);
        }
    }
    return out;
}

float ShadingPaint::radialS(float px, float py) const {
    // §8.7.4.5.4: circles c(s) = c0 + s·(c1 − c0), r(s) = r0 + s·(r1 − r0); the point lies on
    // the circle where |p − c(s)| = r(s), i.e. a·s² − 2·b·s + c = 0 with the terms below. Of the
    // roots, the largest s with r(s) >= 0 inside [0, 1] — or beyond an end that Extend allows —
    // wins (later circles paint over earlier ones).
    const float x0 = mCoords[0], y0 = mCoords[1], r0 = mCoords[2];
    const float cdx = mCoords[3] - x0, cdy = mCoords[4] - y0, dr = mCoords[5] - r0;
    const float pdx = px - x0, pdy = py - y0;
    const float a = cdx * cdx + cdy * cdy - dr * dr;
    const float b = pdx * cdx + pdy * cdy + r0 * dr;
    const float c = pdx * pdx + pdy * pdy - r0 * r0;
    auto allowed = [&](float s) {
        return r0 + s * dr >= 0 && (s >= 0 || mExtend[0]) && (s <= 1 || mExtend[1]);
    };
    const float nan = std::numeric_limits<float>::quiet_NaN();
    if (std::fabs(a) < 1e-6f * std::max(1.0f, cdx * cdx + cdy * cdy + dr * dr)) {
        if (b == 0) return nan;
        const float s = c / (2 * b);
        return allowed(s) ? s : nan;
    }
    const float disc = b * b - a * c;
    if (disc < 0) return nan;
    const float root = std::sqrt(disc);
    float s1 = (b + root) / a, s2 = (b - root) / a;
    if (s1 < s2) std::swap(s1, s2);
    if (allowed(s1)) return s1;
    if (allowed(s2)) return s2;
    return nan;
}

const uint8_t* ShadingPaint::entry1d(float s) const {
    const float clamped = std::clamp(s, 0.0f, 1.0f);
    const auto i = uint32_t(std::lround(clamped * float(mTableSize - 1)));
    return mTable.data() + size_t(i) * mPixelBytes;
}

void ShadingPaint::shadeRow(float x, float y, uint32_t count, uint8_t* out) const {
    dl::Point p = mDeviceToShading.apply({x + 0.5f, y + 0.5f});
    const dl::Point step = mDeviceToShading.applyLinear({1, 0});
    for (uint32_t i = 0; i < count; ++i, p.x += step.x, p.y += step.y) {
        uint8_t* dst = out + size_t(i) * mPixelBytes;
        if (mHasBBox && (p.x < mBBox.x0 || p.x > mBBox.x1 || p.y < mBBox.y0 || p.y > mBBox.y1)) {
            std::memset(dst, 0, mPixelBytes);
            continue;
        }
        if (mKind == Kind::kAxial) {
            // §8.7.4.5.3: s = ((p − p0)·(p1 − p0)) / |p1 − p0|².
            const float dx = mCoords[2] - mCoords[0], dy = mCoords[3] - mCoords[1];
            const float len2 = dx * dx + dy * dy;
            const float s = len2 > 0 ? ((p.x - mCoords[0]) * dx + (p.y - mCoords[1]) * dy) / len2
                                     : std::numeric_limits<float>::quiet_NaN();
            if (!(s >= 0 || mExtend[0]) || !(s <= 1 || mExtend[1]) || std::isnan(s)) {
                std::memset(dst, 0, mPixelBytes);
                continue;
            }
            std::memcpy(dst, entry1d(s), mPixelBytes);
        } else if (mKind == Kind::kRadial) {
            const float s = radialS(p.x, p.y);
            if (std::isnan(s))
                std::memset(dst, 0, mPixelBytes);
            else
                std::memcpy(dst, entry1d(s), mPixelBytes);
        } else {
            // §8.7.4.5.2: the function's domain is mapped to shading space by Matrix.
            const dl::Point d = mShadingToDomain.apply(p);
            const float u = (d.x - mDomain[0]) / (mDomain[1] - mDomain[0]);
            const float v = (d.y - mDomain[2]) / (mDomain[3] - mDomain[2]);
            if (!(u >= 0 && u <= 1 && v >= 0 && v <= 1)) {
                std::memset(dst, 0, mPixelBytes);
                continue;
            }
            const float fu = u * float(mTableSize - 1), fv = v * float(mTableSize - 1);
            const uint32_t i0 = std::min(uint32_t(fu), mTableSize - 2);
            const uint32_t j0 = std::min(uint32_t(fv), mTableSize - 2);
            const float wu = fu - float(i0), wv = fv - float(j0);
            auto at = [&](uint32_t i, uint32_t j) {
                return mTable.data() + (size_t(j) * mTableSize + i) * mPixelBytes;
            };
            uint8_t top[160], bottom[160];
            lerp(at(i0, j0), at(i0 + 1, j0), wu, mPixelBytes, mWide, top);
            lerp(at(i0, j0 + 1), at(i0 + 1, j0 + 1), wu, mPixelBytes, mWide, bottom);
            lerp(top, bottom, wv, mPixelBytes, mWide, dst);
        }
    }
}

} // namespace tessera::scene
