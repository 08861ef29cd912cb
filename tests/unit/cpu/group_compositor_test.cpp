// The integer layer compositor (compositeLayerRow8) against the float one (compositeRow) it
// stands in for: every mode it takes, RGBA8 and NChannel8 with spots, random valid pixels.
#include "group_compositor.h"
#include "tessera/render/composite.h"
#include "tessera/render/composite_n.h"

#include <gtest/gtest.h>
#include <random>
#include <vector>

namespace tessera::cpu {
namespace {

/// A random valid surface pixel: premultiplied additive values P <= α, stored as P (RGBA) or
/// as Y = P + (1 − α) (NChannel).
std::vector<uint8_t> randomSurfacePixel(std::mt19937& rng, uint32_t channels, bool nchannel) {
    std::vector<uint8_t> p(channels);
    const uint32_t pick = rng() % 4;
    const uint32_t alpha = pick == 0 ? 0 : pick == 1 ? 255 : rng() % 256;
    p[channels - 1] = uint8_t(alpha);
    for (uint32_t c = 0; c + 1 < channels; ++c) {
        const uint32_t v = alpha == 0 ? 0 : rng() % (alpha + 1);
        p[c] = uint8_t(nchannel ? v + (255 - alpha) : v);
    }
    return p;
}

void compareModes(render::PixelFormat format, uint32_t channels) {
    const bool nchannel = render::isNChannel(format);
    const PixelCodec codec(format, channels);
    std::mt19937 rng(channels * 31 + (nchannel ? 1 : 0));
    for (int m = 0; m < 16; ++m) {
        const auto mode = dl::BlendMode(m);
        if (!hasIntegerBlend(mode)) continue;
        for (int trial = 0; trial < 4000; ++trial) {
            const auto layer = randomSurfacePixel(rng, channels, nchannel);
            const auto backdrop = randomSurfacePixel(rng, channels, nchannel);
            const uint32_t opacity = rng() % 3 == 0 ? 255 : rng() % 256;
            std::vector<uint8_t> fast = backdrop, reference = backdrop;
            compositeLayerRow8(codec, mode, fast.data(), layer.data(), 1, opacity);
            // The float path: the layer's P scaled by the opacity, shape 1.
            float src[64];
            codec.loadSurface(layer.data(), src);
            for (uint32_t c = 0; c < channels; ++c)
                src[c] *= float(opacity) / 255.0f;
            const float shape = 1.0f;
            SurfaceRow row;
            row.pixels = reference.data();
            compositeRow(codec, mode, row, 1, src, &shape);
            for (uint32_t c = 0; c < channels; ++c)
                ASSERT_NEAR(int(fast[c]), int(reference[c]), 2)
                    << "mode " << m << " channel " << c << " of " << channels << ", trial " << trial
                    << ", opacity " << opacity;
        }
    }
}

TEST(GroupCompositor, IntegerLayerCompositeMatchesTheFloatPathRgba) {
    compareModes(render::PixelFormat::kRgba8Premultiplied, 4);
}

TEST(GroupCompositor, IntegerLayerCompositeMatchesTheFloatPathCmykAndSpots) {
    compareModes(render::PixelFormat::kNChannel8, 5);
    compareModes(render::PixelFormat::kNChannel8, 7);
    compareModes(render::PixelFormat::kNChannel8, 12); // run-time channel count
}

TEST(GroupCompositor, AnUntouchedLayerPixelLeavesTheBackdrop) {
    const PixelCodec codec(render::PixelFormat::kNChannel8, 6);
    const uint8_t empty[6] = {255, 255, 255, 255, 255, 0};
    uint8_t dst[6] = {200, 90, 255, 31, 140, 230};
    const std::vector<uint8_t> before(dst, dst + 6);
    compositeLayerRow8(codec, dl::BlendMode::kMultiply, dst, empty, 1, 255);
    EXPECT_EQ(std::vector<uint8_t>(dst, dst + 6), before);
}

/// A random valid source pixel (premultiplied, source form: P for every format).
std::vector<uint8_t> randomSourcePixel(std::mt19937& rng, uint32_t channels) {
    std::vector<uint8_t> p(channels);
    const uint32_t alpha = rng() % 2 == 0 ? 255 : rng() % 256;
    p[channels - 1] = uint8_t(alpha);
    for (uint32_t c = 0; c + 1 < channels; ++c)
        p[c] = uint8_t(alpha == 0 ? 0 : rng() % (alpha + 1));
    return p;
}

/// compositePaintRow8 against compositeRow: a solid source through a random coverage, with a
/// mode into a plain row, or into an isolated knockout group's row.
void comparePaints(render::PixelFormat format, uint32_t channels, bool knockout) {
    const bool nchannel = render::isNChannel(format);
    const PixelCodec codec(format, channels);
    std::mt19937 rng(channels * 7 + (knockout ? 3 : 0));
    for (int m = 0; m < 16; ++m) {
        const auto mode = dl::BlendMode(m);
        SurfaceRow row;
        row.knockout = knockout;
        if (!hasIntegerPaint(mode, row, 0)) continue;
        for (int trial = 0; trial < 3000; ++trial) {
            const auto color = randomSourcePixel(rng, channels);
            const auto backdrop = randomSurfacePixel(rng, channels, nchannel);
            const uint8_t cover = uint8_t(rng() % 3 == 0 ? 255 : rng() % 256);
            std::vector<uint8_t> fast = backdrop, reference = backdrop;
            row.pixels = fast.data();
            compositePaintRow8(codec, mode, row, 1, color.data(), 0, &cover);
            float src[64];
            codec.loadSource(color.data(), src);
            const float f = float(cover) / 255.0f;
            for (uint32_t c = 0; c < channels; ++c)
                src[c] *= f;
            row.pixels = reference.data();
            compositeRow(codec, mode, row, 1, src, &f);
            for (uint32_t c = 0; c < channels; ++c)
                ASSERT_NEAR(int(fast[c]), int(reference[c]), 2)
                    << "mode " << m << (knockout ? " knockout" : "") << " channel " << c << " of "
                    << channels << ", trial " << trial << ", cover " << int(cover);
        }
    }
}

TEST(GroupCompositor, IntegerPaintsMatchTheFloatPath) {
    for (bool knockout : {false, true}) {
        comparePaints(render::PixelFormat::kRgba8Premultiplied, 4, knockout);
        comparePaints(render::PixelFormat::kNChannel8, 5, knockout);
        comparePaints(render::PixelFormat::kNChannel8, 7, knockout);
        comparePaints(render::PixelFormat::kNChannel8, 11, knockout);
    }
}

TEST(GroupCompositor, APaintRowGivesTheBytesOfTheScalarLoop) {
    // compositePaintRow8 over long rows (its vector loops with a cover byte per pixel; runs of
    // one cover, single cells and zero covers; solid and shaded sources), and a solid color's
    // SolidPaint8 cells and spans, against the scalar loop over the same pixels in surface
    // form with the same covers.
    struct Layout {
        render::PixelFormat format;
        uint32_t channels;
    };
    for (const Layout layout :
         {Layout{render::PixelFormat::kRgba8Premultiplied, 4},
          Layout{render::PixelFormat::kNChannel8, 5}, Layout{render::PixelFormat::kNChannel8, 7},
          Layout{render::PixelFormat::kNChannel8, 16},
          Layout{render::PixelFormat::kNChannel8, 17}}) {
        const uint32_t n = layout.channels;
        const bool nchannel = render::isNChannel(layout.format);
        const PixelCodec codec(layout.format, n);
        std::mt19937 rng(n * 5 + 1);
        for (int m = 0; m < 16; ++m) {
            const auto mode = dl::BlendMode(m);
            if (!hasIntegerBlend(mode)) continue;
            for (const bool shaded : {false, true})
                for (const uint32_t count : {1u, 3u, 13u, 70u, 600u}) {
                    std::vector<uint8_t> backdrop, source, surface, cover(count);
                    const auto solid = randomSourcePixel(rng, n);
                    for (uint32_t i = 0; i < count; ++i) {
                        const auto d = randomSurfacePixel(rng, n, nchannel);
                        backdrop.insert(backdrop.end(), d.begin(), d.end());
                        auto p = shaded ? randomSourcePixel(rng, n) : solid;
                        if (shaded || i == 0) source.insert(source.end(), p.begin(), p.end());
                        for (uint32_t c = 0; c + 1 < n && nchannel; ++c)
                            p[c] = uint8_t(p[c] + 255 - p[n - 1]); // Y = P + (1 − α)
                        surface.insert(surface.end(), p.begin(), p.end());
                        const uint32_t k = i % 97;
                        cover[i] = k < 60 ? 255 : k < 70 ? 0 : k < 80 ? 140 : uint8_t(rng() % 256);
                    }
                    std::vector<uint8_t> fast = backdrop, scalar = backdrop;
                    SurfaceRow row;
                    row.pixels = fast.data();
                    compositePaintRow8(codec, mode, row, count, source.data(), shaded ? n : 0,
                                       cover.data());
                    detail::compositeLayerRow8Scalar(codec, mode, scalar.data(), surface.data(),
                                                     count, 255, cover.data());
                    ASSERT_EQ(fast, scalar) << "mode " << m << ", " << n << " channels, " << count
                                            << " pixels" << (shaded ? ", shaded" : ", solid");
                    if (m == 0) {
                        // An isolated knockout group's element: the lerp by each cover.
                        std::vector<uint8_t> knocked = backdrop, reference = backdrop;
                        SurfaceRow knockout;
                        knockout.knockout = true;
                        knockout.pixels = knocked.data();
                        compositePaintRow8(codec, mode, knockout, count, source.data(),
                                           shaded ? n : 0, cover.data());
                        detail::compositeKnockoutRow8Scalar(codec, reference.data(), source.data(),
                                                            shaded ? n : 0, cover.data(), count);
                        ASSERT_EQ(knocked, reference)
                            << n << " channels, knockout, " << count << " pixels"
                            << (shaded ? ", shaded" : ", solid");
                        if (!shaded) {
                            // The same element as a SolidKnockout8 (what paints use).
                            std::vector<uint8_t> element = backdrop;
                            SolidKnockout8(codec, solid.data())
                                .cells(element.data(), cover.data(), count);
                            ASSERT_EQ(element, reference)
                                << n << " channels, SolidKnockout8, " << count << " pixels";
                        }
                    }
                    if (shaded) continue;
                    // The same color as a SolidPaint8: its cells, and its spans at one cover.
                    const SolidPaint8 paint(codec, mode, solid.data());
                    std::vector<uint8_t> cells = backdrop;
                    paint.cells(cells.data(), cover.data(), count);
                    ASSERT_EQ(cells, scalar) << "mode " << m << ", " << n << " channels, cells";
                    for (const uint8_t one : {uint8_t(255), uint8_t(97), uint8_t(0)}) {
                        std::vector<uint8_t> span = backdrop, reference = backdrop;
                        const std::vector<uint8_t> covers(count, one);
                        paint.span(span.data(), count, one);
                        detail::compositeLayerRow8Scalar(codec, mode, reference.data(),
                                                         surface.data(), count, 255, covers.data());
                        ASSERT_EQ(span, reference)
                            << "mode " << m << ", " << n << " channels, span at " << int(one);
                    }
                }
        }
    }
}

TEST(GroupCompositor, OnlyPlainRowsTakeTheIntegerPaint) {
    float alpha[1] = {0}, shape[1] = {0};
    const uint8_t backdrop[4] = {0, 0, 0, 0};
    SurfaceRow plain, withAlpha, withShape, overBackdrop;
    withAlpha.alpha = alpha;
    withShape.shape = shape;
    overBackdrop.knockout = true;
    overBackdrop.backdrop = backdrop;
    EXPECT_TRUE(hasIntegerPaint(dl::BlendMode::kMultiply, plain, 0));
    EXPECT_FALSE(hasIntegerPaint(dl::BlendMode::kSoftLight, plain, 0));
    EXPECT_FALSE(hasIntegerPaint(dl::BlendMode::kMultiply, plain, 1)); // overprint
    EXPECT_FALSE(hasIntegerPaint(dl::BlendMode::kMultiply, withAlpha, 0));
    EXPECT_FALSE(hasIntegerPaint(dl::BlendMode::kMultiply, withShape, 0));
    EXPECT_FALSE(hasIntegerPaint(dl::BlendMode::kNormal, overBackdrop, 0));
    SurfaceRow isolatedKnockout;
    isolatedKnockout.knockout = true;
    EXPECT_TRUE(hasIntegerPaint(dl::BlendMode::kColorBurn, isolatedKnockout, 0));
}

TEST(GroupCompositor, ARowGivesTheBytesOfTheScalarLoop) {
    // Rows go eight pixels (RGBA) or sixteen bytes (NChannel, up to 16 channels) at a time
    // where the CPU has the vector instructions for it, their last pixels padded: the bytes of
    // the scalar loop, for every mode, with runs of empty layer pixels in between.
    std::mt19937 rng(5);
    constexpr auto kNChannel8 = render::PixelFormat::kNChannel8;
    for (const auto& [format, channels] :
         {std::pair{render::PixelFormat::kRgba8Premultiplied, 4u}, std::pair{kNChannel8, 5u},
          std::pair{kNChannel8, 6u}, std::pair{kNChannel8, 7u}, std::pair{kNChannel8, 9u},
          std::pair{kNChannel8, 16u}, std::pair{kNChannel8, 17u}}) {
        const bool nchannel = render::isNChannel(format);
        const PixelCodec codec(format, channels);
        for (int m = 0; m < 16; ++m) {
            const auto mode = dl::BlendMode(m);
            if (!hasIntegerBlend(mode)) continue;
            for (int trial = 0; trial < 50; ++trial) {
                const uint32_t count = 1 + rng() % 70;
                // A run of pixels the group did not paint, long enough to hold eight.
                const uint32_t holeStart = rng() % count, holeEnd = holeStart + rng() % 20;
                std::vector<uint8_t> layer, backdrop;
                for (uint32_t i = 0; i < count; ++i) {
                    auto l = randomSurfacePixel(rng, channels, nchannel);
                    if (i >= holeStart && i < holeEnd) {
                        std::fill(l.begin(), l.end(), uint8_t(nchannel ? 255 : 0));
                        l.back() = 0;
                    }
                    const auto d = randomSurfacePixel(rng, channels, nchannel);
                    layer.insert(layer.end(), l.begin(), l.end());
                    backdrop.insert(backdrop.end(), d.begin(), d.end());
                }
                const uint32_t opacity = rng() % 2 == 0 ? 255 : rng() % 256;
                std::vector<uint8_t> row = backdrop, single = backdrop;
                compositeLayerRow8(codec, mode, row.data(), layer.data(), count, opacity);
                detail::compositeLayerRow8Scalar(codec, mode, single.data(), layer.data(), count,
                                                 opacity);
                ASSERT_EQ(row, single)
                    << "mode " << m << ", " << channels << " channels, " << count << " pixels";
            }
        }
    }
}

TEST(GroupCompositor, AFullyCoveredKnockoutRunIsTheElementsLerpAtFullShape) {
    std::mt19937 rng(9);
    // Runs shorter and longer than fill's pattern (512 bytes: 128 RGBA pixels, 102 of CMYK,
    // 8 of 64 channels), and at a multiple of it.
    for (uint32_t channels : {4u, 5u, 8u, 64u}) {
        const auto format = channels == 4 ? render::PixelFormat::kRgba8Premultiplied
                                          : render::PixelFormat::kNChannel8;
        const PixelCodec codec(format, channels);
        for (const uint32_t count : {5u, 8u, 16u, 130u, 700u}) {
            for (int trial = 0; trial < 40; ++trial) {
                const auto color = randomSourcePixel(rng, channels);
                std::vector<uint8_t> filled, lerped;
                for (uint32_t i = 0; i < count; ++i) {
                    const auto d = randomSurfacePixel(rng, channels, channels != 4);
                    filled.insert(filled.end(), d.begin(), d.end());
                }
                lerped = filled;
                std::vector<uint8_t> celled = filled;
                const SolidKnockout8 element(codec, color.data());
                element.fill(filled.data(), count);
                const std::vector<uint8_t> cover(count, 255);
                SurfaceRow row;
                row.knockout = true;
                row.pixels = lerped.data();
                compositePaintRow8(codec, dl::BlendMode::kNormal, row, count, color.data(), 0,
                                   cover.data());
                ASSERT_EQ(filled, lerped) << channels << " channels, " << count << " pixels";
                element.cells(celled.data(), cover.data(), count);
                ASSERT_EQ(celled, lerped) << channels << " channels, " << count << " pixels";
            }
        }
    }
}

TEST(GroupCompositor, ANormalLayerGivesTheBytesOfTheImageComposite) {
    // The Normal layer composite stands in for compositeSrcOverImage in RGBA: the same bytes.
    std::mt19937 rng(13);
    const PixelCodec codec(render::PixelFormat::kRgba8Premultiplied, 4);
    for (int trial = 0; trial < 300; ++trial) {
        const uint32_t count = 1 + rng() % 90;
        std::vector<uint8_t> layer, backdrop;
        for (uint32_t i = 0; i < count; ++i) {
            auto l = randomSurfacePixel(rng, 4, false);
            if (i % 20 < 9) std::fill(l.begin(), l.end(), uint8_t(0)); // unpainted runs
            const auto d = randomSurfacePixel(rng, 4, false);
            layer.insert(layer.end(), l.begin(), l.end());
            backdrop.insert(backdrop.end(), d.begin(), d.end());
        }
        const uint32_t opacity = rng() % 2 == 0 ? 255 : rng() % 256;
        std::vector<uint8_t> fast = backdrop, reference = backdrop;
        compositeLayerRow8(codec, dl::BlendMode::kNormal, fast.data(), layer.data(), count,
                           opacity);
        render::compositeSrcOverImage(reference.data(), layer.data(), count, opacity);
        ASSERT_EQ(fast, reference) << "trial " << trial << ", " << count << " pixels";
    }
}

TEST(GroupCompositor, AComplementedLayerRowGivesTheBytesOfTheScalarComposite) {
    // A Normal group's NChannel8 layer over its backdrop goes sixteen bytes at a time where the
    // CPU has the vector instructions for it: the bytes of compositeComplementedLayerN.
    std::mt19937 rng(17);
    for (const uint32_t channels : {5u, 6u, 7u, 9u, 16u, 17u}) {
        for (int trial = 0; trial < 300; ++trial) {
            const uint32_t count = 1 + rng() % 90;
            std::vector<uint8_t> layer, backdrop;
            for (uint32_t i = 0; i < count; ++i) {
                auto l = randomSurfacePixel(rng, channels, true);
                if (i % 20 < 9) { // unpainted runs: no ink, alpha 0
                    std::fill(l.begin(), l.end(), uint8_t(255));
                    l.back() = 0;
                }
                const auto d = randomSurfacePixel(rng, channels, true);
                layer.insert(layer.end(), l.begin(), l.end());
                backdrop.insert(backdrop.end(), d.begin(), d.end());
            }
            const uint32_t opacity = rng() % 2 == 0 ? 255 : rng() % 256;
            std::vector<uint8_t> fast = backdrop, reference = backdrop;
            compositeComplementedLayerRow8(fast.data(), layer.data(), count, channels, opacity);
            render::compositeComplementedLayerN<uint8_t>(reference.data(), layer.data(), count,
                                                         channels, opacity);
            ASSERT_EQ(fast, reference)
                << channels << " channels, trial " << trial << ", " << count << " pixels";
        }
    }
}

} // namespace
} // namespace tessera::cpu
