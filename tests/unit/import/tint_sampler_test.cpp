// Tint transform grids: sizes under the budget and limits, sample order, interpolation, and the
// test that keeps only the corners of a multilinear transform.
#include "tint_sampler.h"

#include <cmath>
#include <gtest/gtest.h>

namespace tessera::import {
namespace {

constexpr uint32_t kMaxSamples = 1u << 20; // dl::Limits::maxFunctionSamples' default

uint64_t power(uint64_t base, uint32_t exponent) {
    uint64_t p = 1;
    for (uint32_t i = 0; i < exponent; ++i)
        p *= base;
    return p;
}

TEST(TintSampler, GridSizePerColorantCount) {
    const std::vector<std::pair<uint32_t, uint32_t>> expected = {
        {1, 256}, {2, 256}, {3, 40}, {4, 16}, {5, 9},  {6, 6},  {7, 4},
        {8, 4},   {9, 3},   {10, 3}, {11, 2}, {16, 2}, {17, 2}, {18, 2}};
    for (const auto& [inputs, size] : expected)
        EXPECT_EQ(tintGridSize(inputs, 4, kMaxSamples), size) << inputs << " inputs";
    EXPECT_EQ(tintGridSize(19, 1, kMaxSamples), std::nullopt); // 2^19 > kMaxCornerGridPoints
    EXPECT_EQ(tintGridSize(32, 4, kMaxSamples), std::nullopt);
    EXPECT_EQ(tintGridSize(33, 4, kMaxSamples), std::nullopt);
    EXPECT_EQ(tintGridSize(0, 4, kMaxSamples), std::nullopt);
}

TEST(TintSampler, GridIsTheLargestWithinTheBudget) {
    // kTintSampleBudget at its limit and one past: k^n fits, (k+1)^n does not.
    for (uint32_t inputs = 2; inputs <= 16; ++inputs) {
        const uint32_t k = *tintGridSize(inputs, 1, kMaxSamples);
        EXPECT_LE(power(k, inputs), kTintSampleBudget) << inputs;
        if (k < kMaxTintGridSize) {
            EXPECT_GT(power(k + 1, inputs), kTintSampleBudget) << inputs;
        }
    }
}

TEST(TintSampler, GridRespectsMaxFunctionSamples) {
    EXPECT_EQ(tintGridSize(1, 4, 400), 100u);
    EXPECT_EQ(tintGridSize(1, 4, 8), 2u);
    EXPECT_EQ(tintGridSize(1, 4, 7), std::nullopt);
    EXPECT_EQ(tintGridSize(18, 4, kMaxSamples), 2u); // 2^18 × 4 = the limit exactly
    EXPECT_EQ(tintGridSize(18, 4, kMaxSamples - 1), std::nullopt);
}

TEST(TintSampler, FirstInputVariesFastest) {
    const dl::SampledFunction f = sampleTintGrid(2, 2, 3, [](const float* in, float* out) {
        out[0] = in[0];
        out[1] = in[1];
    });
    EXPECT_EQ(f.size, (std::vector<uint32_t>{3, 3}));
    EXPECT_EQ(f.domain, (std::vector<float>{0, 1, 0, 1}));
    ASSERT_EQ(f.samples.size(), 18u);
    // Point (1, 2) is sample 1 + 3 × 2 = 7.
    EXPECT_FLOAT_EQ(f.samples[14], 0.5f);
    EXPECT_FLOAT_EQ(f.samples[15], 1.0f);
}

TEST(TintSampler, InterpolationIsExactOnSamplesAndLinearBetween) {
    const dl::SampledFunction f =
        sampleTintGrid(1, 1, 3, [](const float* in, float* out) { out[0] = in[0] * in[0]; });
    float out = 0;
    const float at[] = {0.5f};
    interpolateSampled(f, at, &out);
    EXPECT_FLOAT_EQ(out, 0.25f);
    const float between[] = {0.75f};
    interpolateSampled(f, between, &out);
    EXPECT_FLOAT_EQ(out, 0.625f); // halfway between 0.25 and 1
    const float outside[] = {2.0f};
    interpolateSampled(f, outside, &out);
    EXPECT_FLOAT_EQ(out, 1.0f);
}

TEST(TintSampler, CornersReproduceMultilinearTransformsOnly) {
    const auto corners = [](uint32_t n, const TintEval& eval) {
        return cornersReproduce(sampleTintGrid(n, 1, 2, eval), eval);
    };
    // The subtractive ink model: 1 − ∏ (1 − 0.8 tᵢ).
    EXPECT_TRUE(corners(6, [](const float* in, float* out) {
        float paper = 1;
        for (int i = 0; i < 6; ++i)
            paper *= 1 - 0.8f * in[i];
        out[0] = 1 - paper;
    }));
    // An unclamped weighted sum.
    EXPECT_TRUE(corners(3, [](const float* in, float* out) {
        out[0] = 0.2f * in[0] + 0.3f * in[1] + 0.5f * in[2];
    }));
    // A clamped sum saturates inside the cube.
    EXPECT_FALSE(
        corners(2, [](const float* in, float* out) { out[0] = std::min(1.0f, in[0] + in[1]); }));
    // A curved tint of one colorant.
    EXPECT_FALSE(corners(4, [](const float* in, float* out) { out[0] = in[2] * in[2]; }));
}

} // namespace
} // namespace tessera::import
