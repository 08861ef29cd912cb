#include "tessera/render/color_convert.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace tessera::render {
namespace {

float clamp01(float v) { return std::clamp(v, 0.0f, 1.0f); }

/// Visits the 2^inputs corners of the sample cell around `in`, accumulating weighted samples.
void interpolate(const dl::SampledFunction& f, const std::array<uint32_t, 8>& base,
                 const std::array<float, 8>& frac, std::span<float> out) {
    const uint32_t corners = 1u << f.inputs;
    for (uint32_t o = 0; o < f.outputs; ++o) out[o] = 0.0f;
    for (uint32_t corner = 0; corner < corners; ++corner) {
        float weight = 1.0f;
        size_t index = 0, stride = 1;
        for (uint32_t i = 0; i < f.inputs; ++i) {
            const bool high = (corner >> i) & 1u;
            const uint32_t coord = std::min(base[i] + (high ? 1u : 0u), f.size[i] - 1);
            weight *= high ? frac[i] : 1.0f - frac[i];
            index += coord * stride;
            stride *= f.size[i];
        }
        if (weight == 0.0f) continue;
        for (uint32_t o = 0; o < f.outputs; ++o) out[o] += weight * f.samples[index * f.outputs + o];
    }
}

} // namespace

void evaluateFunction(const dl::SampledFunction& f, std::span<const float> in, std::span<float> out) {
    // The validator caps inputs; 8 keeps the corner loop bounded even for odd data.
    std::array<uint32_t, 8> base{};
    std::array<float, 8> frac{};
    const uint32_t inputs = std::min<uint32_t>(f.inputs, 8);
    for (uint32_t i = 0; i < inputs; ++i) {
        const float d0 = f.domain[2 * i], d1 = f.domain[2 * i + 1];
        const float x = i < in.size() ? std::clamp(in[i], std::min(d0, d1), std::max(d0, d1)) : d0;
        const float t = d1 != d0 ? (x - d0) / (d1 - d0) * float(f.size[i] - 1) : 0.0f;
        const float fl = std::floor(t);
        base[i] = static_cast<uint32_t>(std::max(0.0f, fl));
        frac[i] = t - fl;
    }
    interpolate(f, base, frac, out);
}

void toDeviceRgb(const dl::DisplayList& list, uint32_t space, std::span<const float> c, float rgb[3]) {
    // Alternates of alternates are rejected by the validator, so this recursion is at most two
    // deep (Separation → ICC → device).
    const dl::ColorSpace& cs = list.colorSpace(space);
    switch (cs.kind) {
    case dl::ColorSpaceKind::kGray: rgb[0] = rgb[1] = rgb[2] = clamp01(c[0]); return;
    case dl::ColorSpaceKind::kRGB:
        for (int i = 0; i < 3; ++i) rgb[i] = clamp01(c[i]);
        return;
    case dl::ColorSpaceKind::kCMYK:
        // PDF 32000-1 §10.3.5: red = 1 − min(1, cyan + black), and so on.
        for (int i = 0; i < 3; ++i) rgb[i] = 1.0f - std::min(1.0f, clamp01(c[i]) + clamp01(c[3]));
        return;
    case dl::ColorSpaceKind::kSeparation:
    case dl::ColorSpaceKind::kDeviceN: {
        std::array<float, 32> alt{};
        evaluateFunction(list.data().functions[cs.tintTransform], c, alt);
        toDeviceRgb(list, cs.alternate, alt, rgb);
        return;
    }
    case dl::ColorSpaceKind::kICC: {
        const uint32_t byCount = cs.components == 1 ? dl::kDeviceGray
                                 : cs.components == 4 ? dl::kDeviceCMYK
                                                      : dl::kDeviceRGB;
        toDeviceRgb(list, cs.alternate != dl::kNone ? cs.alternate : byCount, c, rgb);
        return;
    }
    }
}

} // namespace tessera::render
