// N-channel Normal compositing: bit-exact with the RGBA8 path at 4 channels, exact formulas at
// 8 and 16 bits, and the complemented-storage equivalence of paper §5.1.
#include "tessera/render/composite.h"
#include "tessera/render/composite_n.h"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <random>
#include <vector>

namespace tessera::render {
namespace {

/// A random valid premultiplied pixel of `channels` samples (alpha last) of max value `max`.
template <typename T>
std::vector<T> randomPixel(std::mt19937& rng, uint32_t channels, uint32_t max) {
    std::vector<T> p(channels);
    const uint32_t alpha = rng() % (max + 1);
    p[channels - 1] = T(alpha);
    for (uint32_t c = 0; c + 1 < channels; ++c)
        p[c] = T(alpha == 0 ? 0 : rng() % (alpha + 1));
    return p;
}

TEST(CompositeN, ALongSolidSpanGivesTheBytesOfItsPixelsOneByOne) {
    // Spans go 32 bytes at a time where the CPU has the vector instructions for it; the mask
    // path, one pixel at a time at the same coverage, is the reference. Spans of one paint
    // share a pattern across coverages, as a rasterized row does.
    std::mt19937 rng(23);
    for (const uint32_t channels : {5u, 7u, 16u}) {
        for (int trial = 0; trial < 300; ++trial) {
            const auto src = randomPixel<uint8_t>(rng, channels, 255);
            SolidSpanPattern<uint8_t> pattern;
            for (int span = 0; span < 4; ++span) {
                const uint32_t count = 1 + rng() % 200;
                const uint32_t coverage = rng() % 3 == 0 ? 255 : rng() % 256;
                std::vector<uint8_t> fast, reference;
                for (uint32_t i = 0; i < count; ++i) {
                    const auto d = randomPixel<uint8_t>(rng, channels, 255);
                    fast.insert(fast.end(), d.begin(), d.end());
                }
                reference = fast;
                compositeSrcOverSolidSpanN<uint8_t>(fast.data(), count, channels, src.data(),
                                                    coverage, pattern);
                const std::vector<uint8_t> cover(count, uint8_t(coverage));
                compositeSrcOverSolidMaskN<uint8_t>(reference.data(), cover.data(), count, channels,
                                                    src.data());
                ASSERT_EQ(fast, reference)
                    << channels << " channels, " << count << " pixels at coverage " << coverage;
            }
        }
    }
}

TEST(CompositeN, AMaskRunGivesTheFormulasBytesAndWritesNothingPastIt) {
    // The mask path goes a pixel a step where the CPU has the vector instructions for it, with
    // steps wider than a pixel; the per-sample formula is the reference, and the bytes after
    // the run must stay as they were.
    std::mt19937 rng(41);
    for (uint32_t channels = 2; channels <= 18; ++channels) {
        for (int trial = 0; trial < 200; ++trial) {
            const auto src = randomPixel<uint8_t>(rng, channels, 255);
            const uint32_t count = 1 + rng() % 40;
            std::vector<uint8_t> fast, cover(count);
            for (uint32_t i = 0; i < count; ++i) {
                const auto d = randomPixel<uint8_t>(rng, channels, 255);
                fast.insert(fast.end(), d.begin(), d.end());
                const uint32_t kind = rng() % 4;
                cover[i] = uint8_t(kind == 0 ? 0 : kind == 1 ? 255 : rng() % 256);
            }
            for (int guard = 0; guard < 32; ++guard)
                fast.push_back(uint8_t(rng()));
            std::vector<uint8_t> reference = fast;
            for (uint32_t i = 0; i < count; ++i) {
                uint8_t* p = reference.data() + size_t(i) * channels;
                const uint32_t inverse = 255 - div255(src[channels - 1] * cover[i]);
                for (uint32_t c = 0; c < channels; ++c)
                    p[c] = uint8_t(div255(src[c] * cover[i]) + div255(p[c] * inverse));
            }
            compositeSrcOverSolidMaskN<uint8_t>(fast.data(), cover.data(), count, channels,
                                                src.data());
            ASSERT_EQ(fast, reference) << channels << " channels, " << count << " pixels";
        }
    }
}

#if defined(__AVX2__)
TEST(CompositeN, VectorDiv255IsTheScalarOneForEveryProduct) {
    // div255x16 and div255x8 take the high half of one multiply; composite.h's div255 is the
    // reference, for every 16-bit input a caller can give (products up to 255 * 255) and past.
    for (uint32_t x0 = 0; x0 <= 65407; x0 += 16) {
        alignas(32) uint16_t in[16], out16[16], out8[8];
        for (uint32_t i = 0; i < 16; ++i)
            in[i] = uint16_t(std::min(x0 + i, 65407u));
        _mm256_store_si256(reinterpret_cast<__m256i*>(out16),
                           detail::div255x16(_mm256_load_si256(reinterpret_cast<__m256i*>(in))));
        _mm_store_si128(reinterpret_cast<__m128i*>(out8),
                        detail::div255x8(_mm_load_si128(reinterpret_cast<__m128i*>(in))));
        for (uint32_t i = 0; i < 16; ++i) {
            ASSERT_EQ(out16[i], div255(in[i])) << in[i];
            if (i < 8) {
                ASSERT_EQ(out8[i], div255(in[i])) << in[i];
            }
        }
    }
}
#endif

TEST(CompositeN, FourChannels8BitEqualTheRgbaPathExactly) {
    std::mt19937 rng(7);
    for (int trial = 0; trial < 20000; ++trial) {
        const auto src = randomPixel<uint8_t>(rng, 4, 255);
        const auto dst = randomPixel<uint8_t>(rng, 4, 255);
        const uint32_t coverage = rng() % 256;
        std::vector<uint8_t> a = dst, b = dst, c = dst, d = dst;
        compositeSrcOverSolidSpan(a.data(), 1, src.data(), coverage);
        compositeSrcOverSolidSpanN<uint8_t>(b.data(), 1, 4, src.data(), coverage);
        ASSERT_EQ(a, b) << "span, trial " << trial;
        const uint8_t cov = uint8_t(coverage);
        compositeSrcOverSolidMask(c.data(), &cov, 1, src.data());
        compositeSrcOverSolidMaskN<uint8_t, 4>(d.data(), &cov, 1, 4, src.data());
        ASSERT_EQ(c, d) << "mask, trial " << trial;
        std::vector<uint8_t> e = dst, f = dst;
        compositeSrcOverImage(e.data(), src.data(), 1, coverage);
        compositeSrcOverImageN<uint8_t>(f.data(), src.data(), 1, 4, coverage);
        ASSERT_EQ(e, f) << "image, trial " << trial;
    }
}

TEST(CompositeN, SixteenBitFollowsTheFormulaToRounding) {
    // r = s·cov + (1 − a_s·cov)·d, in [0, 1], for every channel.
    std::mt19937 rng(11);
    for (int trial = 0; trial < 20000; ++trial) {
        const uint32_t channels = 5 + rng() % 4;
        const auto src = randomPixel<uint16_t>(rng, channels, 65535);
        const auto dst = randomPixel<uint16_t>(rng, channels, 65535);
        const uint32_t coverage = rng() % 256;
        std::vector<uint16_t> out = dst;
        compositeSrcOverSolidSpanN<uint16_t>(out.data(), 1, channels, src.data(), coverage);
        const double cov = coverage / 255.0, as = src[channels - 1] / 65535.0;
        for (uint32_t c = 0; c < channels; ++c) {
            const double expected = src[c] / 65535.0 * cov + (1 - as * cov) * dst[c] / 65535.0;
            ASSERT_NEAR(out[c] / 65535.0, expected, 2.5 / 65535.0) << "trial " << trial;
        }
        // Valid premultiplied in, valid premultiplied out.
        for (uint32_t c = 0; c + 1 < channels; ++c)
            ASSERT_LE(out[c], out[channels - 1]);
    }
}

TEST(CompositeN, CompileTimeAndRunTimeChannelCountsAgree) {
    std::mt19937 rng(3);
    for (int trial = 0; trial < 2000; ++trial) {
        const auto src = randomPixel<uint8_t>(rng, 5, 255);
        std::vector<uint8_t> coverage(8), a(40), b(40);
        for (auto& v : coverage)
            v = uint8_t(rng());
        for (uint32_t i = 0; i < 8; ++i) {
            const auto d = randomPixel<uint8_t>(rng, 5, 255);
            std::copy(d.begin(), d.end(), a.begin() + i * 5);
        }
        b = a;
        compositeSrcOverSolidMaskN<uint8_t, 5>(a.data(), coverage.data(), 8, 5, src.data());
        compositeSrcOverSolidMaskN<uint8_t, 0>(b.data(), coverage.data(), 8, 5, src.data());
        ASSERT_EQ(a, b);
    }
}

TEST(CompositeN, ComplementedStorageEqualsCompositingInk) {
    // Paper §5.1: the destination stores Y = 1 − a·ink, the source comes as S = a·(1 − ink);
    // compositing with the additive formula and reading back 1 − Y gives what compositing
    // premultiplied ink a·ink directly gives.
    std::mt19937 rng(5);
    auto q = [](double v) { return uint16_t(std::lround(v * 65535.0)); };
    for (int trial = 0; trial < 5000; ++trial) {
        const double inkS = (rng() % 1001) / 1000.0, inkD = (rng() % 1001) / 1000.0;
        const uint32_t aS = rng() % 65536, aD = rng() % 65536, coverage = rng() % 256;
        const double as = aS / 65535.0, ad = aD / 65535.0;
        const uint16_t src[2] = {q(as * (1 - inkS)), uint16_t(aS)};
        uint16_t dst[2] = {q(1 - ad * inkD), uint16_t(aD)};
        compositeSrcOverSolidSpanN<uint16_t>(dst, 1, 2, src, coverage);
        const double cov = coverage / 255.0;
        const double inkOut = as * cov * inkS + (1 - as * cov) * ad * inkD; // premultiplied ink
        ASSERT_NEAR((65535 - dst[0]) / 65535.0, inkOut, 4.0 / 65535.0) << "trial " << trial;
        ASSERT_NEAR(dst[1] / 65535.0, as * cov + (1 - as * cov) * ad, 3.0 / 65535.0);
    }
}

TEST(CompositeN, ComplementedLayerCompositesAsItsInk) {
    // A layer holding Y_L = 1 − a_L·ink_L over a backdrop Y_d, at opacity o: the readback is
    // o·a_L·ink_L + (1 − o·a_L)·a_d·ink_d.
    std::mt19937 rng(9);
    auto q = [](double v) { return uint8_t(std::lround(v * 255.0)); };
    for (int trial = 0; trial < 5000; ++trial) {
        const double inkL = (rng() % 256) / 255.0, inkD = (rng() % 256) / 255.0;
        const uint32_t aL = rng() % 256, aD = rng() % 256, opacity = rng() % 256;
        const double al = aL / 255.0, ad = aD / 255.0, o = opacity / 255.0;
        const uint8_t layer[2] = {q(1 - al * inkL), uint8_t(aL)};
        uint8_t dst[2] = {q(1 - ad * inkD), uint8_t(aD)};
        compositeComplementedLayerN<uint8_t>(dst, layer, 1, 2, opacity);
        const double inkOut = o * al * inkL + (1 - o * al) * ad * inkD;
        ASSERT_NEAR((255 - dst[0]) / 255.0, inkOut, 2.5 / 255.0) << "trial " << trial;
    }
    // An untouched layer pixel (Y = 1, α = 0) leaves the backdrop exactly.
    const uint8_t clear[3] = {255, 255, 0};
    uint8_t dst[3] = {100, 30, 200};
    compositeComplementedLayerN<uint8_t>(dst, clear, 1, 3, 255);
    EXPECT_EQ(dst[0], 100);
    EXPECT_EQ(dst[1], 30);
    EXPECT_EQ(dst[2], 200);
}

TEST(CompositeN, TransparentSourceLeavesDestinationAlone) {
    const uint8_t clear[6] = {0, 0, 0, 0, 0, 0};
    uint8_t dst[12] = {10, 20, 30, 40, 50, 60, 1, 2, 3, 4, 5, 60};
    const std::vector<uint8_t> before(dst, dst + 12);
    compositeSrcOverSolidSpanN<uint8_t>(dst, 2, 6, clear, 255);
    EXPECT_EQ(std::vector<uint8_t>(dst, dst + 12), before);
    const uint16_t opaque[3] = {65535, 0, 65535};
    uint16_t d16[3] = {100, 200, 300};
    compositeSrcOverSolidSpanN<uint16_t>(d16, 1, 3, opaque, 255);
    EXPECT_EQ(d16[0], 65535);
    EXPECT_EQ(d16[1], 0);
    EXPECT_EQ(d16[2], 65535);
}

TEST(CompositeN, AKeptSpanPatternGivesTheBytesOfFreshSpans) {
    // One paint's spans share a pattern: whatever the order of coverages and lengths (shorter
    // and longer than the pattern), each span equals the span composited on its own.
    std::mt19937 rng(23);
    for (uint32_t channels : {3u, 5u, 7u, 9u}) {
        const auto src = randomPixel<uint8_t>(rng, channels, 255);
        SolidSpanPattern<uint8_t> kept;
        for (int span = 0; span < 200; ++span) {
            const uint32_t count = 1 + rng() % 80;
            const uint32_t coverage = rng() % 3 == 0 ? 255 : rng() % 256;
            std::vector<uint8_t> dst;
            for (uint32_t i = 0; i < count; ++i) {
                const auto p = randomPixel<uint8_t>(rng, channels, 255);
                dst.insert(dst.end(), p.begin(), p.end());
            }
            std::vector<uint8_t> fresh = dst, perPixel = dst;
            compositeSrcOverSolidSpanN<uint8_t>(fresh.data(), count, channels, src.data(),
                                                coverage);
            // The mask path composites pixel by pixel, with no pattern at all.
            const std::vector<uint8_t> cover(count, uint8_t(coverage));
            compositeSrcOverSolidMaskN<uint8_t>(perPixel.data(), cover.data(), count, channels,
                                                src.data());
            compositeSrcOverSolidSpanN<uint8_t>(dst.data(), count, channels, src.data(), coverage,
                                                kept);
            ASSERT_EQ(dst, fresh) << channels << " channels, span " << span;
            ASSERT_EQ(dst, perPixel) << channels << " channels, span " << span;
        }
    }
}

} // namespace
} // namespace tessera::render
