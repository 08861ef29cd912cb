#include "tessera/render/composite.h"

#include <gtest/gtest.h>

#include <array>
#include <random>
#include <vector>

namespace tessera::render {
namespace {

using Pixel = std::array<uint8_t, 4>;

/// Reference: PDF §11.3.3 Normal in premultiplied form, each product rounded to nearest.
Pixel reference(Pixel dst, Pixel src, uint32_t coverage) {
    auto round255 = [](uint32_t x) { return (2 * x + 255) / 510; }; // floor(x / 255 + 1/2)
    Pixel scaled, out;
    for (int i = 0; i < 4; ++i) scaled[i] = static_cast<uint8_t>(round255(src[i] * coverage));
    for (int i = 0; i < 4; ++i) {
        out[i] = static_cast<uint8_t>(scaled[i] + round255(dst[i] * (255u - scaled[3])));
    }
    return out;
}

Pixel composite(Pixel dst, Pixel src, uint32_t coverage) {
    compositeSrcOverSolid(dst.data(), src.data(), coverage);
    return dst;
}

TEST(Composite, Div255RoundsExactly) {
    for (uint32_t x = 0; x <= 255 * 255; ++x) {
        ASSERT_EQ(div255(x), (2 * x + 255) / 510) << x;
    }
    EXPECT_EQ(div255(255 * 255), 255u);
    EXPECT_EQ(div255(127), 0u);
    EXPECT_EQ(div255(128), 1u);
}

TEST(Composite, KnownValues) {
    const Pixel dst{200, 100, 50, 255}, red{255, 0, 0, 255}, clear{0, 0, 0, 0};
    EXPECT_EQ(composite(dst, red, 255), red);          // opaque, full coverage: replace
    EXPECT_EQ(composite(dst, red, 0), dst);            // no coverage: unchanged
    EXPECT_EQ(composite(dst, clear, 255), dst);        // transparent source: unchanged
    // Half-transparent premultiplied grey (64, 64, 64, 128) over white: 64 + 255·127/255.
    EXPECT_EQ(composite(Pixel{255, 255, 255, 255}, Pixel{64, 64, 64, 128}, 255),
              (Pixel{191, 191, 191, 255}));
    // Opaque black at coverage 128 over white: 255 - 128 = 127 in colour, alpha stays 255.
    EXPECT_EQ(composite(Pixel{255, 255, 255, 255}, Pixel{0, 0, 0, 255}, 128),
              (Pixel{127, 127, 127, 255}));
    // Over a transparent destination the result is the scaled source.
    EXPECT_EQ(composite(clear, Pixel{100, 50, 0, 200}, 51), (Pixel{20, 10, 0, 40}));
}

TEST(Composite, MatchesReferenceOnRandomPixels) {
    std::mt19937 rng(7);
    for (int i = 0; i < 200000; ++i) {
        Pixel src, dst;
        src[3] = static_cast<uint8_t>(rng() % 256);
        for (int c = 0; c < 3; ++c) src[c] = static_cast<uint8_t>(rng() % (src[3] + 1u));
        for (int c = 0; c < 4; ++c) dst[c] = static_cast<uint8_t>(rng() % 256);
        const uint32_t coverage = i % 3 == 0 ? (i % 2 ? 255 : 0) : rng() % 256;
        ASSERT_EQ(composite(dst, src, coverage), reference(dst, src, coverage)) << i;
    }
}

TEST(Composite, SpanAndMaskMatchThePixelFunction) {
    std::mt19937 rng(11);
    const uint32_t count = 37; // not a multiple of the vector width
    for (int trial = 0; trial < 200; ++trial) {
        Pixel src;
        src[3] = trial % 4 == 0 ? 255 : static_cast<uint8_t>(rng() % 256);
        for (int c = 0; c < 3; ++c) src[c] = static_cast<uint8_t>(rng() % (src[3] + 1u));
        std::vector<uint8_t> dst(4 * count), coverage(count);
        for (auto& b : dst) b = static_cast<uint8_t>(rng() % 256);
        for (auto& c : coverage) c = static_cast<uint8_t>(rng() % 4 == 0 ? 255 : rng() % 256);
        const uint32_t spanCoverage = trial % 5 == 0 ? 255 : (trial % 7 == 0 ? 0 : rng() % 256);

        std::vector<uint8_t> span = dst, mask = dst, expectSpan = dst, expectMask = dst;
        compositeSrcOverSolidSpan(span.data(), count, src.data(), spanCoverage);
        compositeSrcOverSolidMask(mask.data(), coverage.data(), count, src.data());
        for (uint32_t i = 0; i < count; ++i) {
            compositeSrcOverSolid(&expectSpan[4 * i], src.data(), spanCoverage);
            compositeSrcOverSolid(&expectMask[4 * i], src.data(), coverage[i]);
        }
        ASSERT_EQ(span, expectSpan) << trial;
        ASSERT_EQ(mask, expectMask) << trial;
    }
}

TEST(Composite, OpaqueFullCoverageSpanIsAFill) {
    std::vector<uint8_t> dst(4 * 9, 77);
    const uint8_t src[4] = {1, 2, 3, 255};
    compositeSrcOverSolidSpan(dst.data(), 8, src, 255);
    for (int i = 0; i < 8; ++i) {
        EXPECT_EQ(dst[4 * i + 0], 1);
        EXPECT_EQ(dst[4 * i + 3], 255);
    }
    EXPECT_EQ(dst[32], 77); // past the span: untouched
}

} // namespace
} // namespace tessera::render
