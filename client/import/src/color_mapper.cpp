#include "color_mapper.h"

#include "mupdf_calls.h"

#include <algorithm>
#include <cmath>

namespace tessera::import {
namespace {

/// The display list samples tint transforms with at most this many inputs (dl validation) and
/// about this many grid points in all.
constexpr int kMaxTintInputs = 4;
constexpr double kTintGridPoints = 4096;

float clampUnit(float v) { return std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 0.0f; }

ColorMapping copyRoute(fz_colorspace* cs, uint32_t space, uint32_t components) {
    ColorMapping m;
    m.route = ColorMapping::Route::kCopy;
    m.space = space;
    m.components = components;
    m.source = cs;
    return m;
}

std::string spaceName(fz_context* ctx, fz_colorspace* cs) {
    const char* name = fz_colorspace_name(ctx, cs);
    return name && *name ? name : "unnamed";
}

/// Samples per input for an `inputs`-dimensional grid of about kTintGridPoints points: 256 for
/// one input, then 64, 16, 8.
uint32_t gridSize(int inputs) {
    const double perInput = std::floor(std::pow(kTintGridPoints, 1.0 / inputs) + 1e-9);
    return static_cast<uint32_t>(std::clamp(perInput, 2.0, 256.0));
}

} // namespace

ColorMapping ColorMapper::mapping(fz_colorspace* cs) {
    if (!cs) return copyRoute(nullptr, dl::kDeviceGray, 1);
    const auto it = mCache.find(cs);
    if (it != mCache.end()) return it->second;
    ColorMapping m = build(cs);
    fz_keep_colorspace(mCtx, cs); // released in release(); keeps the cache key unique
    mCache.emplace(cs, m);
    return m;
}

ColorMapping ColorMapper::build(fz_colorspace* cs) {
    switch (fz_colorspace_type(mCtx, cs)) {
    case FZ_COLORSPACE_GRAY: return copyRoute(cs, dl::kDeviceGray, 1);
    case FZ_COLORSPACE_RGB: return copyRoute(cs, dl::kDeviceRGB, 3);
    case FZ_COLORSPACE_BGR: {
        ColorMapping m = copyRoute(cs, dl::kDeviceRGB, 3);
        m.route = ColorMapping::Route::kSwapBgr;
        return m;
    }
    case FZ_COLORSPACE_CMYK: return copyRoute(cs, dl::kDeviceCMYK, 4);
    case FZ_COLORSPACE_SEPARATION: return buildSpecial(cs);
    case FZ_COLORSPACE_INDEXED: return buildIndexed(cs);
    case FZ_COLORSPACE_LAB:
    case FZ_COLORSPACE_NONE:
    default: return converted(cs, "color space " + spaceName(mCtx, cs) + " converted to RGB");
    }
}

ColorMapping ColorMapper::converted(fz_colorspace* cs, const std::string& warning) {
    ColorMapping m;
    m.route = ColorMapping::Route::kConvert;
    m.space = dl::kDeviceRGB;
    m.components = 3;
    m.source = cs;
    m.target = fz_device_rgb(mCtx);
    m.warning = warning;
    return m;
}

ColorMapping ColorMapper::buildSpecial(fz_colorspace* cs) {
    const int n = fz_colorspace_n(mCtx, cs);
    // A Separation/DeviceN space's alternate is u.separation.base (fitz/color.h). The union's
    // layout does not depend on FZ_ENABLE_ICC: `base` is its first member in every variant.
    fz_colorspace* base = cs->u.separation.base;
    ColorMapping alt = mapping(base);
    fz_colorspace* altFz = base;
    if (alt.route != ColorMapping::Route::kCopy || alt.space > dl::kDeviceCMYK) {
        altFz = fz_device_rgb(mCtx);
        alt = copyRoute(altFz, dl::kDeviceRGB, 3);
    }
    if (n < 1 || n > kMaxTintInputs) {
        ColorMapping m = converted(cs, "DeviceN with more than 4 colorants converted to its alternate");
        m.target = altFz;
        m.space = alt.space;
        m.components = alt.components;
        return m;
    }
    dl::ColorSpace space;
    space.kind = n == 1 ? dl::ColorSpaceKind::kSeparation : dl::ColorSpaceKind::kDeviceN;
    space.components = static_cast<uint32_t>(n);
    for (int i = 0; i < n; ++i) {
        const char* name = fz_colorspace_colorant(mCtx, cs, i);
        space.colorants.push_back(name ? name : "Colorant" + std::to_string(i));
    }
    space.alternate = alt.space;
    space.tintTransform = sampleTint(cs, n, altFz, static_cast<int>(alt.components));
    return copyRoute(cs, mBuilder.addColorSpace(std::move(space)), static_cast<uint32_t>(n));
}

uint32_t ColorMapper::sampleTint(fz_colorspace* cs, int inputs, fz_colorspace* target,
                                 int outputs) {
    dl::SampledFunction f;
    f.inputs = static_cast<uint32_t>(inputs);
    f.outputs = static_cast<uint32_t>(outputs);
    const uint32_t size = gridSize(inputs);
    uint32_t total = 1;
    for (int i = 0; i < inputs; ++i) {
        f.domain.insert(f.domain.end(), {0.0f, 1.0f});
        f.size.push_back(size);
        total *= size;
    }
    f.samples.reserve(size_t{total} * static_cast<size_t>(outputs));
    float in[FZ_MAX_COLORS] = {}, out[FZ_MAX_COLORS] = {};
    for (uint32_t k = 0; k < total; ++k) {
        // First input varies fastest (dl::SampledFunction's order).
        for (uint32_t i = 0, rest = k; i < f.inputs; ++i, rest /= size)
            in[i] = static_cast<float>(rest % size) / static_cast<float>(size - 1);
        convertColorNoThrow(mCtx, cs, in, target, out, outputs);
        for (int j = 0; j < outputs; ++j) f.samples.push_back(clampUnit(out[j]));
    }
    return mBuilder.addFunction(std::move(f));
}

ColorMapping ColorMapper::buildIndexed(fz_colorspace* cs) {
    fz_colorspace* base = cs->u.indexed.base;
    const ColorMapping baseMap = mapping(base);
    if (baseMap.route != ColorMapping::Route::kCopy || fz_colorspace_n(mCtx, base) > 4)
        return converted(cs, "color space " + spaceName(mCtx, cs) + " converted to RGB");
    ColorMapping m = baseMap;
    m.route = ColorMapping::Route::kIndexed;
    m.source = cs;
    return m;
}

void ColorMapper::apply(const ColorMapping& m, const float* in, float* out) {
    switch (m.route) {
    case ColorMapping::Route::kCopy:
        for (uint32_t i = 0; i < m.components; ++i) out[i] = clampUnit(in[i]);
        return;
    case ColorMapping::Route::kSwapBgr:
        out[0] = clampUnit(in[2]);
        out[1] = clampUnit(in[1]);
        out[2] = clampUnit(in[0]);
        return;
    case ColorMapping::Route::kIndexed: {
        // MuPDF passes an index i as i / 255 (fz_clamp_color) and stores the table as bytes.
        const int high = m.source->u.indexed.high;
        const long index = std::isfinite(in[0]) ? std::lround(in[0] * 255.0f) : 0;
        const auto i = static_cast<size_t>(std::clamp<long>(index, 0, high));
        const unsigned char* entry = m.source->u.indexed.lookup + i * m.components;
        for (uint32_t k = 0; k < m.components; ++k) out[k] = entry[k] / 255.0f;
        return;
    }
    case ColorMapping::Route::kConvert: {
        float tmp[FZ_MAX_COLORS] = {};
        convertColorNoThrow(mCtx, m.source, in, m.target, tmp, static_cast<int>(m.components));
        for (uint32_t i = 0; i < m.components; ++i) out[i] = clampUnit(tmp[i]);
        return;
    }
    }
}

DlColor ColorMapper::resolve(fz_colorspace* cs, const float* color) {
    const ColorMapping m = mapping(cs);
    DlColor out;
    out.space = m.space;
    out.components = m.components;
    if (!cs || !color) return out; // black in DeviceGray
    if (!m.warning.empty()) mWarnings.add(m.warning);
    apply(m, color, out.values.data());
    return out;
}

uint32_t ColorMapper::blendSpace(fz_colorspace* cs) {
    if (!cs) return dl::kNone;
    const ColorMapping m = mapping(cs);
    if (m.route == ColorMapping::Route::kIndexed || m.space > dl::kDeviceCMYK) return dl::kNone;
    return m.space;
}

void ColorMapper::release() {
    for (auto& [cs, m] : mCache) fz_drop_colorspace(mCtx, cs);
    mCache.clear();
}

} // namespace tessera::import
