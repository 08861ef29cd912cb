#include "tessera/render/color_convert.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace tessera::render {
namespace {

float clamp01(float v) { return std::clamp(v, 0.0f, 1.0f); }

/// The most function inputs evaluated: a DeviceN of dl::Limits' default maxColorants.
constexpr uint32_t kMaxInputs = 32;

/// Multilinear interpolation over the cell around `in`: only inputs that fall between two
/// samples (fraction > 0) double the corners visited, so a DeviceN tint with most colorants at
/// 0 or on a sample costs a few corners, not 2^inputs.
void interpolate(const dl::SampledFunction& f, const std::array<uint32_t, kMaxInputs>& base,
                 const std::array<float, kMaxInputs>& frac, uint32_t inputs, std::span<float> out) {
    std::array<size_t, kMaxInputs> strides{};
    size_t stride = 1, origin = 0;
    for (uint32_t i = 0; i < inputs; ++i) {
        strides[i] = stride;
        origin += size_t(base[i]) * stride;
        stride *= f.size[i];
    }
    std::array<uint32_t, kMaxInputs> active{};
    uint32_t activeCount = 0;
    for (uint32_t i = 0; i < inputs; ++i)
        if (frac[i] > 0.0f && base[i] + 1 < f.size[i]) active[activeCount++] = i;
    const uint32_t outputs = std::min<uint32_t>(f.outputs, uint32_t(out.size()));
    for (uint32_t o = 0; o < outputs; ++o)
        out[o] = 0.0f;
    const uint64_t corners = uint64_t(1) << activeCount;
    for (uint64_t corner = 0; corner < corners; ++corner) {
        float weight = 1.0f;
        size_t index = origin;
        for (uint32_t k = 0; k < activeCount; ++k) {
            const uint32_t i = active[k];
            const bool high = (corner >> k) & 1u;
            weight *= high ? frac[i] : 1.0f - frac[i];
            if (high) index += strides[i];
        }
        if (weight == 0.0f) continue;
        for (uint32_t o = 0; o < outputs; ++o)
            out[o] += weight * f.samples[index * f.outputs + o];
    }
}

} // namespace

void evaluateFunction(const dl::SampledFunction& f, std::span<const float> in,
                      std::span<float> out) {
    // Inputs beyond kMaxInputs (more than any valid display list has) read as their domain's
    // start, i.e. sample 0.
    std::array<uint32_t, kMaxInputs> base{};
    std::array<float, kMaxInputs> frac{};
    const uint32_t inputs = std::min(f.inputs, kMaxInputs);
    for (uint32_t i = 0; i < inputs; ++i) {
        const float d0 = f.domain[2 * i], d1 = f.domain[2 * i + 1];
        const float x = i < in.size() ? std::clamp(in[i], std::min(d0, d1), std::max(d0, d1)) : d0;
        const float t = d1 != d0 ? (x - d0) / (d1 - d0) * float(f.size[i] - 1) : 0.0f;
        const float fl = std::floor(t);
        base[i] = std::min(static_cast<uint32_t>(std::max(0.0f, fl)), f.size[i] - 1);
        frac[i] = t - fl;
    }
    interpolate(f, base, frac, inputs, out);
}

void toDeviceRgb(const dl::DisplayList& list, uint32_t space, std::span<const float> c,
                 float rgb[3]) {
    // Alternates of alternates are rejected by the validator, so this recursion is at most two
    // deep (Separation → ICC → device).
    const dl::ColorSpace& cs = list.colorSpace(space);
    switch (cs.kind) {
    case dl::ColorSpaceKind::kGray: rgb[0] = rgb[1] = rgb[2] = clamp01(c[0]); return;
    case dl::ColorSpaceKind::kRGB:
        for (int i = 0; i < 3; ++i)
            rgb[i] = clamp01(c[i]);
        return;
    case dl::ColorSpaceKind::kCMYK:
        // PDF 32000-1 §10.3.5: red = 1 − min(1, cyan + black), and so on.
        for (int i = 0; i < 3; ++i)
            rgb[i] = 1.0f - std::min(1.0f, clamp01(c[i]) + clamp01(c[3]));
        return;
    case dl::ColorSpaceKind::kSeparation:
    case dl::ColorSpaceKind::kDeviceN: {
        std::array<float, 32> alt{};
        evaluateFunction(list.data().functions[cs.tintTransform], c, alt);
        toDeviceRgb(list, cs.alternate, alt, rgb);
        return;
    }
    case dl::ColorSpaceKind::kICC: {
        const uint32_t byCount = cs.components == 1   ? dl::kDeviceGray
                                 : cs.components == 4 ? dl::kDeviceCMYK
                                                      : dl::kDeviceRGB;
        toDeviceRgb(list, cs.alternate != dl::kNone ? cs.alternate : byCount, c, rgb);
        return;
    }
    }
}

} // namespace tessera::render
