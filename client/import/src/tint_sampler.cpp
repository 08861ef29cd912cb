#include "tint_sampler.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace tessera::import {
namespace {

/// Colorants of one DeviceN space at most (PDF's limit, FZ_MAX_COLORS, dl maxColorants).
constexpr uint32_t kMaxInputs = 32;

/// base^exponent, or UINT64_MAX once it passes `cap` (so it cannot overflow).
uint64_t cappedPower(uint64_t base, uint32_t exponent, uint64_t cap) {
    uint64_t p = 1;
    for (uint32_t i = 0; i < exponent; ++i) {
        p *= base;
        if (p > cap) return UINT64_MAX;
    }
    return p;
}

/// A fixed pseudo-random sequence in (0, 1): the probes are the same on every run.
class ProbeSequence {
  public:
    float next() {
        mState = mState * 6364136223846793005ull + 1442695040888963407ull;
        const auto top = static_cast<uint32_t>(mState >> 40); // 24 bits
        return (static_cast<float>(top) + 0.5f) / 16777216.0f;
    }

  private:
    uint64_t mState = 0x243F6A8885A308D3ull;
};

bool closeAt(const dl::SampledFunction& corners, const TintEval& eval, const float* in) {
    std::array<float, kMaxInputs> expected{}, got{};
    eval(in, expected.data());
    interpolateSampled(corners, in, got.data());
    for (uint32_t o = 0; o < corners.outputs; ++o)
        if (!(std::fabs(expected[o] - got[o]) <= kTintTolerance)) return false;
    return true;
}

} // namespace

std::optional<uint32_t> tintGridSize(uint32_t inputs, uint32_t outputs,
                                     uint32_t maxFunctionSamples) {
    if (inputs < 1 || inputs > kMaxInputs || outputs < 1) return std::nullopt;
    const uint64_t maxPoints = std::min<uint64_t>(kTintSampleBudget, maxFunctionSamples / outputs);
    for (uint32_t k = kMaxTintGridSize; k > 2; --k)
        if (cappedPower(k, inputs, maxPoints) <= maxPoints) return k;
    // Two points per input is the coarsest grid there is: allowed past the budget, not past
    // the display list's limit.
    const uint64_t maxCorners =
        std::min<uint64_t>(kMaxCornerGridPoints, maxFunctionSamples / outputs);
    if (cappedPower(2, inputs, maxCorners) <= maxCorners) return 2;
    return std::nullopt;
}

dl::SampledFunction sampleTintGrid(uint32_t inputs, uint32_t outputs, uint32_t perInput,
                                   const TintEval& eval) {
    dl::SampledFunction f;
    f.inputs = inputs;
    f.outputs = outputs;
    f.domain.reserve(2 * size_t{inputs});
    for (uint32_t i = 0; i < inputs; ++i) {
        f.domain.insert(f.domain.end(), {0.0f, 1.0f});
        f.size.push_back(perInput);
    }
    size_t total = 1;
    for (uint32_t i = 0; i < inputs; ++i)
        total *= perInput;
    f.samples.resize(total * outputs);
    std::array<float, kMaxInputs> in{};
    std::array<uint32_t, kMaxInputs> index{}; // grid coordinates, first input fastest
    const float step = 1.0f / static_cast<float>(perInput - 1);
    for (size_t k = 0; k < total; ++k) {
        for (uint32_t i = 0; i < inputs; ++i)
            in[i] = static_cast<float>(index[i]) * step;
        eval(in.data(), &f.samples[k * outputs]);
        for (uint32_t i = 0; i < inputs && ++index[i] == perInput; ++i)
            index[i] = 0;
    }
    return f;
}

void interpolateSampled(const dl::SampledFunction& f, const float* in, float* out) {
    // Inputs that sit exactly on a sample take no part in the corner loop, so the loop visits
    // 2^(inputs between samples) corners, not 2^inputs.
    std::array<uint32_t, kMaxInputs> base{}, active{};
    std::array<float, kMaxInputs> frac{};
    std::array<size_t, kMaxInputs> stride{};
    uint32_t activeCount = 0;
    size_t origin = 0, s = 1;
    const uint32_t inputs = std::min(f.inputs, kMaxInputs);
    for (uint32_t i = 0; i < inputs; ++i) {
        const float d0 = f.domain[2 * i], d1 = f.domain[2 * i + 1];
        const float x = std::isfinite(in[i]) ? std::clamp(in[i], d0, d1) : d0;
        const float t = d1 > d0 ? (x - d0) / (d1 - d0) * static_cast<float>(f.size[i] - 1) : 0.0f;
        base[i] = std::min(static_cast<uint32_t>(t), f.size[i] - 1);
        frac[i] = t - static_cast<float>(base[i]);
        stride[i] = s;
        origin += base[i] * s;
        if (frac[i] > 0.0f && base[i] + 1 < f.size[i]) active[activeCount++] = i;
        s *= f.size[i];
    }
    for (uint32_t o = 0; o < f.outputs; ++o)
        out[o] = 0.0f;
    for (uint64_t corner = 0; corner < (uint64_t{1} << activeCount); ++corner) {
        float weight = 1.0f;
        size_t index = origin;
        for (uint32_t a = 0; a < activeCount; ++a) {
            const uint32_t i = active[a];
            const bool high = (corner >> a) & 1u;
            weight *= high ? frac[i] : 1.0f - frac[i];
            if (high) index += stride[i];
        }
        for (uint32_t o = 0; o < f.outputs; ++o)
            out[o] += weight * f.samples[index * f.outputs + o];
    }
}

bool cornersReproduce(const dl::SampledFunction& corners, const TintEval& eval) {
    const uint32_t n = corners.inputs;
    std::array<float, kMaxInputs> in{};
    in.fill(0.5f);
    if (!closeAt(corners, eval, in.data())) return false;
    // One colorant at half tint over paper: catches a curved tint of each colorant alone.
    for (uint32_t i = 0; i < n; ++i) {
        in.fill(0.0f);
        in[i] = 0.5f;
        if (!closeAt(corners, eval, in.data())) return false;
    }
    // Mixed tints: catch interactions (a clamped sum saturating inside the cube).
    ProbeSequence probes;
    for (int p = 0; p < 16; ++p) {
        for (uint32_t i = 0; i < n; ++i)
            in[i] = probes.next();
        if (!closeAt(corners, eval, in.data())) return false;
    }
    return true;
}

} // namespace tessera::import
