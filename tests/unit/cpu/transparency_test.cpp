// The PDF transparency model on the CPU backend (PDF 32000-1:2008 §11.3 – §11.4): blend modes
// over backdrops, the paper backdrop, isolated and non-isolated groups, knockout groups, nested
// groups, group opacity, in RGB and NChannel at 8 and 16 bits. Expected values are computed by
// hand from the spec's formulas (in the comments).
#include "render_helpers.h"
#include "tessera/render/color_manager.h"
#include "tessera/render/stroke.h"
#include "tessera/scene/prepared_scene.h"
#include "tessera/scene/thread_pool.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace tessera::testing {
namespace {

constexpr uint32_t kSize = 32;
using dl::BlendMode;

/// A page of kSize × kSize built from rectangles and groups.
class Page {
  public:
    explicit Page(bool paper = false) { mBuilder.setPaperBackdrop(paper); }

    Page& rect(float x, float y, float w, float h, std::vector<float> color, float alpha = 1.0f,
               BlendMode blend = BlendMode::kNormal, uint32_t space = dl::kDeviceRGB) {
        dl::PathBuilder path;
        path.rect(x, y, w, h);
        dl::Paint paint;
        paint.space = space;
        paint.alpha = alpha;
        paint.blend = blend;
        mBuilder.fillPath(mBuilder.addPath(path), 0, dl::FillRule::kNonZero,
                          mBuilder.addPaint(paint, color));
        return *this;
    }
    Page& all(std::vector<float> color, float alpha = 1.0f, BlendMode blend = BlendMode::kNormal,
              uint32_t space = dl::kDeviceRGB) {
        return rect(0, 0, kSize, kSize, std::move(color), alpha, blend, space);
    }
    /// `space`: the group's blending color space (§11.3.4), kNone = its parent's.
    Page& begin(bool isolated, bool knockout = false, BlendMode blend = BlendMode::kNormal,
                float opacity = 1.0f, uint32_t space = dl::kNone) {
        dl::Group g;
        g.isolated = isolated;
        g.knockout = knockout;
        g.blend = blend;
        g.opacity = opacity;
        g.colorSpace = space;
        mBuilder.beginGroup(mBuilder.addGroup(g));
        return *this;
    }
    Page& end() {
        mBuilder.endGroup();
        return *this;
    }
    Page& clip(float x, float y, float w, float h) {
        dl::PathBuilder path;
        path.rect(x, y, w, h);
        mBuilder.pushClipPath(mBuilder.addPath(path), 0, dl::FillRule::kNonZero);
        return *this;
    }
    Page& unclip() {
        mBuilder.popClip();
        return *this;
    }
    uint32_t addSpace(dl::ColorSpace cs) { return mBuilder.addColorSpace(std::move(cs)); }
    dl::DisplayListBuilder& builder() { return mBuilder; }

    dl::DisplayList build() {
        auto list = mBuilder.build();
        EXPECT_TRUE(list.isOk()) << list.status().toString();
        return std::move(list).value();
    }

  private:
    dl::DisplayListBuilder mBuilder{{0, 0, float(kSize), float(kSize)}};
};

/// Premultiplied RGBA of pixel (x, y) in [0, 1].
std::array<float, 4> rgba(const render::RgbaImage& image, uint32_t x, uint32_t y) {
    const uint8_t* p = image.data() + (size_t(y) * image.width() + x) * 4;
    return {p[0] / 255.0f, p[1] / 255.0f, p[2] / 255.0f, p[3] / 255.0f};
}

void expectRgba(const render::RgbaImage& image, uint32_t x, uint32_t y, std::array<float, 4> want,
                float tolerance = 1.5f / 255.0f) {
    const auto got = rgba(image, x, y);
    for (int c = 0; c < 4; ++c)
        EXPECT_NEAR(got[c], want[c], tolerance) << "channel " << c << " at " << x << "," << y;
}

render::RgbaImage render(const dl::DisplayList& list, uint32_t tileSize = 256) {
    return renderCpu(list, kSize, kSize, 1, tileSize);
}

render::NChannelImage renderN(const dl::DisplayList& list, std::vector<std::string> spots = {},
                              uint32_t depth = 8) {
    return renderCpuNChannel(list, kSize, kSize, std::move(spots), depth);
}

void expectInks(const render::NChannelImage& image, uint32_t x, uint32_t y, std::vector<float> want,
                float tolerance = 1.5f / 255.0f) {
    ASSERT_EQ(want.size(), image.channels());
    for (uint32_t c = 0; c < image.channels(); ++c)
        EXPECT_NEAR(image.sample(x, y, c), want[c], tolerance)
            << image.channelName(c) << " at " << x << "," << y;
}

TEST(Transparency, MultiplyOverAnOpaqueBackdrop) {
    // B = cb·cs: 0.8 × 0.5 = 0.4 where the source covers; the backdrop elsewhere.
    const auto list = Page()
                          .all({0.8f, 0.8f, 0.8f})
                          .rect(0, 0, 16, kSize, {0.5f, 0.25f, 1}, 1, BlendMode::kMultiply)
                          .build();
    const auto image = render(list);
    expectRgba(image, 4, 4, {0.4f, 0.2f, 0.8f, 1});
    expectRgba(image, 24, 4, {0.8f, 0.8f, 0.8f, 1});
}

TEST(Transparency, SemiTransparentScreenUsesTheBasicFormula) {
    // §11.3.6 with αb = 1, αs = 0.5: cr = 0.5·cb + 0.5·B, B = cb + cs − cb·cs.
    // cb = 0.2, cs = 0.6: B = 0.68, cr = 0.44.
    const auto list =
        Page().all({0.2f, 0.2f, 0.2f}).all({0.6f, 0.6f, 0.6f}, 0.5f, BlendMode::kScreen).build();
    expectRgba(render(list), 10, 10, {0.44f, 0.44f, 0.44f, 1});
}

TEST(Transparency, BlendingOverTransparentIsTheSource) {
    // αb = 0: the blend term vanishes and the source composites as Normal.
    const auto list = Page().all({0.3f, 0.6f, 0.9f}, 0.5f, BlendMode::kDifference).build();
    expectRgba(render(list), 5, 5, {0.15f, 0.3f, 0.45f, 0.5f});
}

TEST(Transparency, DifferenceOnPaperInvertsAndThePaperIsRemoved) {
    // On paper the page group blends with opaque white: |1 − cs| = (0, 1, 1) for red. The
    // output holds what the page paints (alpha 1 where painted, 0 elsewhere), so it shows the
    // same over white as the paper does.
    const auto list =
        Page(true).rect(0, 0, 16, kSize, {1, 0, 0}, 1, BlendMode::kDifference).build();
    const auto image = render(list);
    expectRgba(image, 4, 4, {0, 1, 1, 1});
    expectRgba(image, 24, 4, {0, 0, 0, 0});
    // Without paper (SVG's transparent canvas) the same list is plain red.
    const auto onCanvas =
        Page(false).rect(0, 0, 16, kSize, {1, 0, 0}, 1, BlendMode::kDifference).build();
    expectRgba(render(onCanvas), 4, 4, {1, 0, 0, 1});
}

TEST(Transparency, PaperWithSemiTransparentMultiplyKeepsAlpha) {
    // Multiply over white paper at α 0.5: Pn = 0.5·1 + 0.5·(1·cs); with αg = 0.5 the paper's
    // share (1 − αg)·1 is removed: Pg = 0.5·cs, alpha 0.5 — Normal's result, as multiply over
    // white is the source.
    const auto list = Page(true).all({0.4f, 0.8f, 0.2f}, 0.5f, BlendMode::kMultiply).build();
    expectRgba(render(list), 7, 7, {0.2f, 0.4f, 0.1f, 0.5f});
}

TEST(Transparency, NonIsolatedGroupBlendsWithTheBackdropIsolatedDoesNot) {
    // Backdrop blue. Inside a non-isolated group, Multiply of yellow sees the blue: black.
    // Inside an isolated group it sees transparency: yellow, then composited Normal over blue.
    auto scene = [](bool isolated) {
        return Page()
            .all({0, 0, 1})
            .begin(isolated)
            .rect(0, 0, 16, kSize, {1, 1, 0}, 1, BlendMode::kMultiply)
            .end()
            .build();
    };
    expectRgba(render(scene(false)), 4, 4, {0, 0, 0, 1});
    expectRgba(render(scene(true)), 4, 4, {1, 1, 0, 1});
    expectRgba(render(scene(true)), 24, 4, {0, 0, 1, 1});
}

TEST(Transparency, NonIsolatedGroupOpacityAppliesToTheGroupsOwnResult) {
    // Backdrop gray 0.8; a non-isolated group of opacity 0.5 multiplies gray 0.5 onto it:
    // Pn = 0.4, αg = 1, so Pg = 0.4 − 0 = 0.4; composited at 0.5: 0.5·0.4 + 0.5·0.8 = 0.6.
    const auto list = Page()
                          .all({0.8f, 0.8f, 0.8f})
                          .begin(false, false, BlendMode::kNormal, 0.5f)
                          .all({0.5f, 0.5f, 0.5f}, 1, BlendMode::kMultiply)
                          .end()
                          .build();
    expectRgba(render(list), 3, 3, {0.6f, 0.6f, 0.6f, 1});
}

TEST(Transparency, NonIsolatedGroupRemovesASemiTransparentBackdrop) {
    // Backdrop red at α 0.5; a non-isolated group multiplies green at α 0.5 over it. Inside: Pn =
    // (1 − .5)·Pb + (1 − .5)·Ps + .25·B, with Pb = (.5, 0, 0), Ps = (0, .5, 0), B(cb, cs) = (0, 0,
    // 0): Pn = (.25, .25, 0), αn = .75, αg = .5. Removal: Pg = Pn − (1 − αg)·Pb = (0, .25, 0), α
    // .5. Composited Normal over the backdrop: (0, .25, 0) + .5·(.5, 0, 0) = (.25, .25, 0), α .75 —
    // the same as painting in place.
    const auto list = Page()
                          .all({1, 0, 0}, 0.5f)
                          .begin(false)
                          .all({0, 1, 0}, 0.5f, BlendMode::kMultiply)
                          .end()
                          .build();
    expectRgba(render(list), 9, 9, {0.25f, 0.25f, 0, 0.75f});
    const auto inPlace =
        Page().all({1, 0, 0}, 0.5f).all({0, 1, 0}, 0.5f, BlendMode::kMultiply).build();
    expectRgba(render(inPlace), 9, 9, {0.25f, 0.25f, 0, 0.75f});
}

TEST(Transparency, GroupBlendModeCompositesTheResult) {
    // An isolated group of two Normal rects, composited with Multiply over gray 0.5:
    // where the group is white, 0.5; where it is (1, 0, 0), (0.5, 0, 0).
    const auto list = Page()
                          .all({0.5f, 0.5f, 0.5f})
                          .begin(true, false, BlendMode::kMultiply)
                          .rect(0, 0, 16, kSize, {1, 1, 1})
                          .rect(16, 0, 16, kSize, {1, 0, 0})
                          .end()
                          .build();
    const auto image = render(list);
    expectRgba(image, 4, 4, {0.5f, 0.5f, 0.5f, 1});
    expectRgba(image, 20, 4, {0.5f, 0, 0, 1});
}

TEST(Transparency, KnockoutOverlapShowsOnlyTheLastElement) {
    // Over white, red α .5 at x < 20 and blue α .5 at x ≥ 12. In a knockout group the overlap
    // shows blue alone over the group's transparent backdrop: (0, 0, .5) α .5, then over
    // white: (.5, .5, 1). Without knockout blue composites over red: (.5, .25, .75).
    auto scene = [](bool knockout) {
        return Page()
            .all({1, 1, 1})
            .begin(true, knockout)
            .rect(0, 0, 20, kSize, {1, 0, 0}, 0.5f)
            .rect(12, 0, 20, kSize, {0, 0, 1}, 0.5f)
            .end()
            .build();
    };
    const auto knocked = render(scene(true));
    expectRgba(knocked, 16, 4, {0.5f, 0.5f, 1, 1});
    expectRgba(knocked, 4, 4, {1, 0.5f, 0.5f, 1});
    expectRgba(render(scene(false)), 16, 4, {0.5f, 0.25f, 0.75f, 1});
}

TEST(Transparency, ATransparentObjectKnocksOut) {
    // α 0 paints nothing, but in a knockout group its shape still replaces what is under it.
    const auto list = Page()
                          .begin(true, true)
                          .all({1, 0, 0})
                          .rect(0, 0, 16, kSize, {0, 1, 0}, 0.0f)
                          .end()
                          .build();
    const auto image = render(list);
    expectRgba(image, 4, 4, {0, 0, 0, 0});
    expectRgba(image, 24, 4, {1, 0, 0, 1});
}

TEST(Transparency, AClippedKnockoutElementKnocksOutByCoverageTimesClip) {
    // An isolated knockout group over white: opaque red, then opaque blue at 8 <= x < 30
    // through a clip at x >= 10.5. Column 10 is half in the clip, so blue's shape there is .5:
    // half red, half blue, opaque: (.5, 0, .5). Columns 11..19 are blue; 8, 9 and past the clip
    // red. In CMYK the same: red (0, 1, 1, 0), blue (1, 1, 0, 0), half of each (.5, 1, .5, 0),
    // opaque.
    auto scene = [](uint32_t space, std::vector<float> red, std::vector<float> blue) {
        return Page()
            .all({1, 1, 1})
            .begin(true, true)
            .all(red, 1, BlendMode::kNormal, space)
            .clip(10.5f, 0, 10, kSize)
            .rect(8, 0, 22, kSize, blue, 1, BlendMode::kNormal, space)
            .unclip()
            .end()
            .build();
    };
    const auto rgb = render(scene(dl::kDeviceRGB, {1, 0, 0}, {0, 0, 1}));
    expectRgba(rgb, 9, 4, {1, 0, 0, 1});
    expectRgba(rgb, 10, 4, {0.5f, 0, 0.5f, 1});
    expectRgba(rgb, 15, 4, {0, 0, 1, 1});
    expectRgba(rgb, 25, 4, {1, 0, 0, 1});
    const auto cmyk = renderN(scene(dl::kDeviceCMYK, {0, 1, 1, 0}, {1, 1, 0, 0}));
    expectInks(cmyk, 9, 4, {0, 1, 1, 0, 1});
    expectInks(cmyk, 10, 4, {0.5f, 1, 0.5f, 0, 1});
    expectInks(cmyk, 15, 4, {1, 1, 0, 0, 1});
    expectInks(cmyk, 25, 4, {0, 1, 1, 0, 1});
}

TEST(Transparency, NonIsolatedKnockoutCompositesElementsWithItsInitialBackdrop) {
    // Backdrop gray .5; a non-isolated knockout group: red Multiply, then (overlapping) green
    // Multiply. Each is multiplied with the initial backdrop, not with the other:
    // overlap = (0, .5, 0); red alone = (.5, 0, 0).
    const auto list = Page()
                          .all({0.5f, 0.5f, 0.5f})
                          .begin(false, true)
                          .rect(0, 0, 20, kSize, {1, 0, 0}, 1, BlendMode::kMultiply)
                          .rect(12, 0, 20, kSize, {0, 1, 0}, 1, BlendMode::kMultiply)
                          .end()
                          .build();
    const auto image = render(list);
    expectRgba(image, 16, 4, {0, 0.5f, 0, 1});
    expectRgba(image, 4, 4, {0.5f, 0, 0, 1});
    expectRgba(image, 28, 4, {0, 0.5f, 0, 1});
}

TEST(Transparency, NonIsolatedGroupInsideAKnockoutGroupStartsFromItsBackdrop) {
    // White backdrop; a non-isolated knockout group holds opaque red, then a non-isolated
    // group that multiplies gray .5. The inner group's backdrop is the knockout group's
    // initial backdrop (white), not the red: multiply gives gray .5, which knocks out the red.
    // (Starting from the red would give (.5, 0, 0).)
    const auto list = Page()
                          .all({1, 1, 1})
                          .begin(false, true)
                          .rect(0, 0, kSize, kSize, {1, 0, 0})
                          .begin(false)
                          .rect(0, 0, 16, kSize, {0.5f, 0.5f, 0.5f}, 1, BlendMode::kMultiply)
                          .end()
                          .end()
                          .build();
    const auto image = render(list);
    expectRgba(image, 4, 4, {0.5f, 0.5f, 0.5f, 1});
    expectRgba(image, 24, 4, {1, 0, 0, 1});
}

TEST(Transparency, AGroupInAKnockoutGroupKnocksOutByItsShape) {
    // An isolated knockout group: opaque red, then a group whose element is blue at α .5.
    // The group is one element of shape 1 and alpha .5: it replaces the red — (0, 0, .5) α .5.
    const auto list = Page()
                          .begin(true, true)
                          .all({1, 0, 0})
                          .begin(true)
                          .rect(0, 0, 16, kSize, {0, 0, 1}, 0.5f)
                          .end()
                          .end()
                          .build();
    const auto image = render(list);
    expectRgba(image, 4, 4, {0, 0, 0.5f, 0.5f});
    expectRgba(image, 24, 4, {1, 0, 0, 1});
}

TEST(Transparency, IsolatedGroupWithABlendInsideIsNotDrawnInPlace) {
    // An opaque, Normal, isolated group is still not trivial when something inside blends:
    // Screen of gray .5 over transparent is gray .5, not screen over the red backdrop.
    const auto list = Page()
                          .all({1, 0, 0})
                          .begin(true)
                          .all({0.5f, 0.5f, 0.5f}, 1, BlendMode::kScreen)
                          .end()
                          .build();
    expectRgba(render(list), 4, 4, {0.5f, 0.5f, 0.5f, 1});
}

TEST(Transparency, ALayerStartsTransparentWhereOnlyAGroupInsideItPaints) {
    // Layers are made ready only where something paints into them, and reused: the first
    // group leaves red in the layer buffer. In the second, the left half is painted by the
    // group itself; the right half only by a non-isolated group inside it, whose backdrop is
    // the outer layer there, which must read as transparent (not the red left behind): the
    // inner Multiply over transparent is its source, gray .5.
    const auto list = Page()
                          .all({1, 1, 1})
                          .begin(true, false, BlendMode::kNormal, 0.5f)
                          .all({1, 0, 0})
                          .end()
                          .begin(true, false, BlendMode::kNormal, 0.5f)
                          .rect(0, 0, 16, kSize, {0, 0, 1})
                          .begin(false, false, BlendMode::kMultiply)
                          .rect(16, 0, 16, kSize, {0.5f, 0.5f, 0.5f}, 1, BlendMode::kMultiply)
                          .end()
                          .end()
                          .build();
    for (const uint32_t tile : {256u, 16u}) {
        const auto image = render(list, tile);
        // Over the pink page (1, .5, .5): blue at .5 on the left, gray .5 at .5 on the right.
        expectRgba(image, 4, 4, {0.5f, 0.25f, 0.75f, 1});
        expectRgba(image, 24, 4, {0.75f, 0.5f, 0.5f, 1});
    }
}

TEST(Transparency, NestedGroupsAndTilesAgree) {
    // Nested non-isolated, knockout and blended groups rendered with 16-pixel tiles and with one
    // tile give the same bytes: nothing depends on where tiles split the page.
    Page page(true);
    page.all({0.9f, 0.7f, 0.2f})
        .begin(false, false, BlendMode::kOverlay, 0.8f)
        .rect(2, 2, 20, 20, {0.2f, 0.4f, 0.9f}, 0.7f, BlendMode::kColorDodge)
        .begin(false, true)
        .rect(6, 6, 20, 12, {1, 0, 0}, 0.6f, BlendMode::kHue)
        .rect(10, 3, 8, 25, {0, 1, 0.5f}, 0.5f, BlendMode::kLuminosity)
        .end()
        .end();
    const auto list = page.build();
    const auto whole = render(list, 256);
    const auto tiled = render(list, 16);
    EXPECT_EQ(0, std::memcmp(whole.data(), tiled.data(), whole.sizeBytes()));
}

TEST(Transparency, CmykMultiplyDarkensInk) {
    // In CMYK the complements blend (§11.3.4): Multiply of magenta .5 over cyan .5 adds ink,
    // C = 1 − (1 − .5)·1 = .5, M = .5.
    const auto list = Page()
                          .all({0.5f, 0, 0, 0}, 1, BlendMode::kNormal, dl::kDeviceCMYK)
                          .all({0, 0.5f, 0, 0}, 1, BlendMode::kMultiply, dl::kDeviceCMYK)
                          .build();
    for (uint32_t depth : {8u, 16u})
        expectInks(renderN(list, {}, depth), 5, 5, {0.5f, 0.5f, 0, 0, 1});
}

TEST(Transparency, CmykScreenLightensInk) {
    // Screen on the complements: 1 − ink = .6 + .5 − .3 = .8 → ink .2.
    const auto list = Page()
                          .all({0.4f, 0, 0, 0}, 1, BlendMode::kNormal, dl::kDeviceCMYK)
                          .all({0.5f, 0, 0, 0}, 1, BlendMode::kScreen, dl::kDeviceCMYK)
                          .build();
    expectInks(renderN(list), 5, 5, {0.2f, 0, 0, 0, 1});
}

TEST(Transparency, CmykNonSeparableModesTakeKFromBackdropOrSource) {
    // §11.3.5.3 for CMYK: K is the backdrop's under Hue, Saturation and Color, the source's
    // under Luminosity. Gray inks (C = M = Y = 0) keep the RGB triple white either way.
    auto scene = [](BlendMode mode) {
        return Page()
            .all({0, 0, 0, 0.2f}, 1, BlendMode::kNormal, dl::kDeviceCMYK)
            .all({0, 0, 0, 0.6f}, 1, mode, dl::kDeviceCMYK)
            .build();
    };
    expectInks(renderN(scene(BlendMode::kLuminosity)), 5, 5, {0, 0, 0, 0.6f, 1});
    expectInks(renderN(scene(BlendMode::kColor)), 5, 5, {0, 0, 0, 0.2f, 1});
    expectInks(renderN(scene(BlendMode::kHue)), 5, 5, {0, 0, 0, 0.2f, 1});
}

TEST(Transparency, SpotsBlendOnlyWithWhitePreservingModes) {
    // Spot "Orange" .5 under a spot .3 source: Multiply blends the complements,
    // 1 − (.5·.7) = .65; Difference is not white-preserving, so the spot uses Normal: .3.
    // The process inks (none in either) blend with the mode: Multiply keeps no ink, and
    // Difference of two complements 1 is 0 — full ink, as the formula gives in CMYK.
    auto scene = [](BlendMode mode) {
        Page page;
        const uint32_t orange = addSeparation(page.builder(), "Orange", {0, 0.5f, 1, 0});
        page.all({0.5f}, 1, BlendMode::kNormal, orange).all({0.3f}, 1, mode, orange);
        return page.build();
    };
    expectInks(renderN(scene(BlendMode::kMultiply), {"Orange"}), 5, 5, {0, 0, 0, 0, 0.65f, 1});
    expectInks(renderN(scene(BlendMode::kDifference), {"Orange"}), 5, 5, {1, 1, 1, 1, 0.3f, 1});
}

TEST(Transparency, NChannelNonIsolatedGroupMatchesTheRgbMath) {
    // The same group structure in CMYK as NonIsolatedGroupOpacityAppliesToTheGroupsOwnResult,
    // in ink: backdrop K .2 (complement .8), Multiply K .5 (complement .5) in a non-isolated
    // group at .5: complement .6, K .4.
    const auto list = Page()
                          .all({0, 0, 0, 0.2f}, 1, BlendMode::kNormal, dl::kDeviceCMYK)
                          .begin(false, false, BlendMode::kNormal, 0.5f)
                          .all({0, 0, 0, 0.5f}, 1, BlendMode::kMultiply, dl::kDeviceCMYK)
                          .end()
                          .build();
    for (uint32_t depth : {8u, 16u})
        expectInks(renderN(list, {}, depth), 5, 5, {0, 0, 0, 0.4f, 1});
}

TEST(Transparency, PaperInNChannelKeepsInksAndAlpha) {
    // Difference of C .3 on paper inverts every ink: complements |1 − .7| = .3 → C .7, and
    // |1 − 1| = 0 → M, Y, K 1 (Difference is not white-preserving); painted, so alpha 1.
    const auto list =
        Page(true)
            .rect(0, 0, 16, kSize, {0.3f, 0, 0, 0}, 1, BlendMode::kDifference, dl::kDeviceCMYK)
            .build();
    const auto image = renderN(list);
    expectInks(image, 4, 4, {0.7f, 1, 1, 1, 1});
    expectInks(image, 24, 4, {0, 0, 0, 0, 0});
}

TEST(Transparency, ColorDodgeAndColorBurnTakeThePdf2EdgeCases) {
    // pdf-differences/ColorBurn-ColorDodge: blue over a red stripe. ISO 32000-2 (and Adobe's
    // 2009 supplement) make ColorDodge(0, 1) = 0 and ColorBurn(1, 0) = 1, so the red stays red;
    // the 2008 formulas gave magenta.
    for (BlendMode mode : {BlendMode::kColorDodge, BlendMode::kColorBurn}) {
        const auto list = Page().all({1, 0, 0}).all({0, 0, 1}, 1, mode).build();
        expectRgba(render(list), 5, 5, {1, 0, 0, 1});
    }
}

TEST(Transparency, GroupsNestToTheLimit) {
    // maxNestingDepth non-trivial groups (knockout ones, and isolated ones inside them) render;
    // one more is refused by the validator with the limit's name.
    const uint32_t limit = dl::Limits{}.maxNestingDepth;
    for (uint32_t depth : {limit, limit + 1}) {
        Page page;
        for (uint32_t i = 0; i < depth; ++i)
            page.begin(i % 2 == 0, i % 3 == 0);
        page.all({0, 0, 1});
        for (uint32_t i = 0; i < depth; ++i)
            page.end();
        auto list = page.builder().build();
        if (depth == limit) {
            ASSERT_TRUE(list.isOk()) << list.status().toString();
            expectRgba(render(*list), 5, 5, {0, 0, 1, 1});
        } else {
            ASSERT_FALSE(list.isOk());
            EXPECT_NE(list.status().message().find("maxNestingDepth"), std::string::npos)
                << list.status().message();
        }
    }
}

// ---- Blending color space (§11.3.4) ----------------------------------------------------------

/// Opens an isolated group whose blending space is `space`.
void beginGroupIn(Page& page, uint32_t space, BlendMode blend = BlendMode::kNormal,
                  float opacity = 1.0f) {
    page.begin(true, false, blend, opacity, space);
}

/// DeviceRGB `rgb` in the default CMYK output, as ink amounts.
std::vector<float> cmykOf(const dl::DisplayList& list, std::vector<float> rgb) {
    render::OutputSpace output;
    output.process = render::OutputSpace::Process::kCmyk;
    auto converter = render::ColorConverter::create(list, output);
    EXPECT_TRUE(converter.isOk());
    std::vector<float> inks(4);
    (*converter)->convert(dl::kDeviceRGB, rgb, inks);
    return inks;
}

TEST(BlendingSpace, AnRgbGroupBlendsInRgbInCmykOutput) {
    // Red, then green under Multiply, in a DeviceRGB group: RGB's Multiply gives black, which
    // the output profile makes rich black. Blending the two CMYK conversions instead (ink adds
    // under Multiply) gives no black ink at all.
    for (const uint32_t depth : {8u, 16u}) {
        Page page;
        page.rect(24, 0, 8, kSize, {0, 0, 1, 0}, 1, BlendMode::kNormal, dl::kDeviceCMYK);
        beginGroupIn(page, dl::kDeviceRGB, BlendMode::kNormal, 0.5f);
        page.rect(0, 0, 16, kSize, {1, 0, 0})
            .rect(8, 0, 16, kSize, {0, 1, 0}, 1, BlendMode::kMultiply);
        page.end();
        const auto list = page.build();
        const auto image = renderN(list, {}, depth);
        const std::vector<float> black = cmykOf(list, {0, 0, 0}), red = cmykOf(list, {1, 0, 0});
        // The group at opacity .5 over transparent: half of each.
        expectInks(image, 12, 4, {black[0] / 2, black[1] / 2, black[2] / 2, black[3] / 2, 0.5f},
                   2.5f / 255.0f);
        expectInks(image, 4, 4, {red[0] / 2, red[1] / 2, red[2] / 2, red[3] / 2, 0.5f},
                   2.5f / 255.0f);
        // Beside the group the page's yellow band is as it was.
        expectInks(image, 28, 4, {0, 0, 1, 0, 1});
    }
}

TEST(BlendingSpace, AGroupDrawnInPlaceKeepsItsInks) {
    // A Normal, opaque group whose contents do not blend is drawn in place: black text in an RGB
    // page group stays K only (no round trip through RGB into rich black).
    Page page;
    beginGroupIn(page, dl::kDeviceRGB);
    page.rect(0, 0, 16, kSize, {0, 0, 0, 1}, 1, BlendMode::kNormal, dl::kDeviceCMYK);
    page.end();
    expectInks(renderN(page.build()), 4, 4, {0, 0, 0, 1, 1});
}

TEST(BlendingSpace, AnRgbGroupPaintingASpotBlendsInTheInks) {
    // §11.7.3 keeps spot colorants out of a process blending space: the group that paints the
    // output's spot stays in the inks, and the spot plate keeps its ink.
    Page page;
    const uint32_t orange = addSeparation(page.builder(), "Orange", {0, 0.5f, 1, 0});
    beginGroupIn(page, dl::kDeviceRGB);
    page.rect(0, 0, 16, kSize, {1}, 1, BlendMode::kNormal, orange)
        .rect(8, 0, 16, kSize, {0, 0, 0, 0.5f}, 1, BlendMode::kMultiply, dl::kDeviceCMYK);
    page.end();
    const auto image = renderN(page.build(), {"Orange"});
    expectInks(image, 12, 4, {0, 0, 0, 0.5f, 1, 1});
}

TEST(BlendingSpace, AnRgbGroupThatOverprintsBlendsInTheInks) {
    // Overprint acts on the device's inks (§11.7.4): with OPM 1 the magenta paint's C of 0
    // leaves the cyan under it, which a group blended in RGB would not.
    Page page;
    beginGroupIn(page, dl::kDeviceRGB);
    page.rect(0, 0, 16, kSize, {1, 0, 0, 0}, 1, BlendMode::kNormal, dl::kDeviceCMYK)
        .rect(24, 0, 8, kSize, {0, 1, 0}, 1, BlendMode::kMultiply); // keeps the group a layer
    dl::Paint magenta;
    magenta.space = dl::kDeviceCMYK;
    magenta.overprint = true;
    magenta.overprintMode = 1;
    dl::PathBuilder band;
    band.rect(8, 0, 16, kSize);
    const std::vector<float> components{0, 1, 0, 0};
    page.builder().fillPath(page.builder().addPath(band), 0, dl::FillRule::kNonZero,
                            page.builder().addPaint(magenta, components));
    page.end();
    expectInks(renderN(page.build()), 12, 4, {1, 1, 0, 0, 1});
}

TEST(BlendingSpace, AGroupInAKnockoutGroupStaysInTheInks) {
    // An element of a knockout group knocks out by its shape, which its content gives as it is
    // drawn: an RGB group there blends in the inks, the same bytes as without a blending space.
    auto scene = [](uint32_t space) {
        Page page;
        page.begin(true, true);
        page.all({1, 0, 0, 0}, 0.8f, BlendMode::kNormal, dl::kDeviceCMYK);
        page.begin(true, false, BlendMode::kNormal, 1.0f, space);
        page.rect(0, 0, 16, kSize, {1, 0, 0}, 0.7f)
            .rect(8, 0, 16, kSize, {0, 1, 0}, 0.7f, BlendMode::kMultiply);
        page.end().end();
        return renderN(page.build());
    };
    const auto inRgb = scene(dl::kDeviceRGB), inInks = scene(dl::kNone);
    EXPECT_EQ(0, std::memcmp(inRgb.data(), inInks.data(), size_t(kSize) * kSize * 5));
    // The knockout shows: the group replaced the cyan under it.
    EXPECT_LT(inRgb.sample(12, 4, 0), 0.5f);
}

TEST(BlendingSpace, GroupsPastTheLimitBlendInTheInks) {
    // kMaxRgbSubScenes + 1 RGB groups, one a column: red, then green under Multiply. The first
    // kMaxRgbSubScenes blend in RGB (rich black: K ink), the one past the limit in the inks
    // (the two conversions' inks multiplied: no K).
    const auto columns = uint32_t(scene::kMaxRgbSubScenes + 1);
    dl::DisplayListBuilder b({0, 0, float(columns), 4});
    const float red[3] = {1, 0, 0}, green[3] = {0, 1, 0};
    dl::Paint multiply;
    multiply.space = dl::kDeviceRGB;
    multiply.blend = BlendMode::kMultiply;
    const uint32_t redPaint = b.addSolidPaint(dl::kDeviceRGB, red, 1.0f);
    const uint32_t greenPaint = b.addPaint(multiply, green);
    for (uint32_t x = 0; x < columns; ++x) {
        dl::Group g;
        g.isolated = true;
        g.colorSpace = dl::kDeviceRGB;
        b.beginGroup(b.addGroup(g));
        dl::PathBuilder column;
        column.rect(float(x), 0, 1, 4);
        const uint32_t path = b.addPath(column);
        b.fillPath(path, 0, dl::FillRule::kNonZero, redPaint);
        b.fillPath(path, 0, dl::FillRule::kNonZero, greenPaint);
        b.endGroup();
    }
    auto list = b.build();
    ASSERT_TRUE(list.isOk()) << list.status().toString();
    const auto image = renderCpuNChannel(*list, columns, 4, {});
    EXPECT_GT(image.sample(0, 1, 3), 0.5f);
    EXPECT_GT(image.sample(columns - 2, 1, 3), 0.5f);
    EXPECT_LT(image.sample(columns - 1, 1, 3), 0.1f);
}

TEST(BlendingSpace, MasksPastTheLimitAreCompositedInTheInks) {
    // kMaxRgbSubScenes + 1 luminosity masks of gray groups, one a column, each of green
    // content: the first kMaxRgbSubScenes give Lum = .59 (in RGB), the one past the limit the
    // luminosity of green's CMYK (about .70).
    const auto columns = uint32_t(scene::kMaxRgbSubScenes + 1);
    dl::DisplayListBuilder b({0, 0, float(columns), 4});
    const float green[3] = {0, 1, 0}, black[4] = {0, 0, 0, 1};
    const uint32_t greenPaint = b.addSolidPaint(dl::kDeviceRGB, green, 1.0f);
    const uint32_t blackPaint = b.addSolidPaint(dl::kDeviceCMYK, black, 1.0f);
    for (uint32_t x = 0; x < columns; ++x) {
        dl::PathBuilder column;
        column.rect(float(x), 0, 1, 4);
        const uint32_t path = b.addPath(column);
        dl::SoftMask mask;
        mask.kind = dl::SoftMaskKind::kLuminosity;
        mask.content = b.beginSubList();
        b.fillPath(path, 0, dl::FillRule::kNonZero, greenPaint);
        b.endSubList();
        dl::Group g;
        g.softMask = b.addSoftMask(std::move(mask));
        b.beginGroup(b.addGroup(g));
        b.fillPath(path, 0, dl::FillRule::kNonZero, blackPaint);
        b.endGroup();
    }
    auto list = b.build();
    ASSERT_TRUE(list.isOk()) << list.status().toString();
    const auto image = renderCpuNChannel(*list, columns, 4, {});
    EXPECT_NEAR(image.sample(0, 1, 3), 0.59f, 1.5f / 255.0f);
    EXPECT_NEAR(image.sample(columns - 2, 1, 3), 0.59f, 1.5f / 255.0f);
    EXPECT_GT(image.sample(columns - 1, 1, 3), 0.65f);
}

TEST(BlendingSpace, AnRgbGroupIsClippedByTheClipInForce) {
    // A triangle: its bounds hold the whole tile, so only the clip's coverage keeps the group
    // out of the lower right.
    Page page;
    dl::PathBuilder clip;
    clip.moveTo(0, 0);
    clip.lineTo(kSize, 0);
    clip.lineTo(0, kSize);
    clip.close();
    page.builder().pushClipPath(page.builder().addPath(clip), 0, dl::FillRule::kNonZero);
    beginGroupIn(page, dl::kDeviceRGB);
    page.all({1, 0, 0}).all({0, 1, 0}, 1, BlendMode::kMultiply);
    page.end();
    page.builder().popClip();
    const auto list = page.build();
    const auto image = renderN(list);
    const std::vector<float> black = cmykOf(list, {0, 0, 0});
    expectInks(image, 4, 4, {black[0], black[1], black[2], black[3], 1}, 2.5f / 255.0f);
    expectInks(image, 26, 20, {0, 0, 0, 0, 0});
}

// ---- Soft masks (§11.6.5) --------------------------------------------------------------------

/// A sampled 1-in 1-out function through (0, a) and (1, b).
uint32_t linearFunction(dl::DisplayListBuilder& b, float a, float z) {
    dl::SampledFunction f;
    f.inputs = 1;
    f.outputs = 1;
    f.domain = {0, 1};
    f.size = {2};
    f.samples = {a, z};
    return b.addFunction(std::move(f));
}

/// Opens a group masked by a soft mask whose content is `content` (drawn into the mask's
/// sub-list); the caller paints the group's elements and ends it.
template <typename Content>
void beginMasked(Page& page, dl::SoftMaskKind kind, Content content,
                 std::vector<float> backdrop = {}, uint32_t transfer = dl::kNone,
                 float opacity = 1.0f, uint32_t groupSpace = dl::kDeviceGray) {
    dl::DisplayListBuilder& b = page.builder();
    dl::SoftMask mask;
    mask.kind = kind;
    mask.content = b.beginSubList();
    content(page);
    b.endSubList();
    mask.backdropSpace = groupSpace; // BC's space is the mask group's (§11.6.5.2)
    mask.backdrop = std::move(backdrop);
    mask.transfer = transfer;
    dl::Group g;
    g.softMask = b.addSoftMask(std::move(mask));
    g.opacity = opacity;
    b.beginGroup(b.addGroup(g));
}

TEST(SoftMask, AlphaMaskIsTheContentsAlpha) {
    // Mask content: opaque at x < 16, α .5 at x ≥ 16 (rows y < 16 only); the masked red is
    // scaled by it: red, half red, nothing where the mask has no content.
    Page page;
    beginMasked(page, dl::SoftMaskKind::kAlpha, [](Page& p) {
        p.rect(0, 0, 16, 16, {0, 0, 0}).rect(16, 0, 16, 16, {0, 0, 0}, 0.5f);
    });
    page.all({1, 0, 0}).end();
    const auto image = render(page.build());
    expectRgba(image, 4, 4, {1, 0, 0, 1});
    expectRgba(image, 20, 4, {0.5f, 0, 0, 0.5f});
    expectRgba(image, 4, 24, {0, 0, 0, 0});
}

TEST(SoftMask, LuminosityMaskOverItsBackdropColor) {
    // White content at x < 16 over BC: the mask is 1 there, and lum(BC) elsewhere — 0 for the
    // default black, .5 for gray .5.
    for (const auto& [backdrop, outside] :
         std::vector<std::pair<std::vector<float>, float>>{{{}, 0.0f}, {{0.5f}, 0.5f}}) {
        Page page;
        beginMasked(
            page, dl::SoftMaskKind::kLuminosity,
            [](Page& p) {
                p.rect(0, 0, 16, kSize, {1, 1, 1});
            },
            backdrop);
        page.all({0, 0, 1}).end();
        const auto image = render(page.build());
        expectRgba(image, 4, 4, {0, 0, 1, 1});
        expectRgba(image, 24, 4, {0, 0, outside, outside});
    }
}

TEST(SoftMask, LuminosityIsWeightedRgb) {
    // Content green over black: Lum = .59 (§11.3.5.3's weights).
    Page page;
    beginMasked(page, dl::SoftMaskKind::kLuminosity, [](Page& p) { p.all({0, 1, 0}); });
    page.all({1, 1, 1}).end();
    expectRgba(render(page.build()), 8, 8, {0.59f, 0.59f, 0.59f, 0.59f});
}

TEST(SoftMask, CssLuminanceUsesRec709Weights) {
    // SVG masks (CSS Masking §7.2): green over black gives .7154, red .2125, blue .0721.
    for (const auto& [color, weight] : {std::pair<std::array<float, 3>, float>{{0, 1, 0}, 0.7154f},
                                        {{1, 0, 0}, 0.2125f},
                                        {{0, 0, 1}, 0.0721f}}) {
        Page page;
        beginMasked(page, dl::SoftMaskKind::kLuminance, [c = color](Page& p) {
            p.all({c[0], c[1], c[2]});
        });
        page.all({1, 1, 1}).end();
        expectRgba(render(page.build()), 8, 8, {weight, weight, weight, weight});
    }
}

TEST(SoftMask, TransferFunctionMapsTheMask) {
    // TR(x) = 1 − x inverts an alpha mask: painted content masks out, empty masks in.
    Page page;
    const uint32_t invert = linearFunction(page.builder(), 1, 0);
    beginMasked(
        page, dl::SoftMaskKind::kAlpha,
        [](Page& p) {
            p.rect(0, 0, 16, kSize, {0, 0, 0});
        },
        {}, invert);
    page.all({1, 0, 0}).end();
    const auto image = render(page.build());
    expectRgba(image, 4, 4, {0, 0, 0, 0});
    expectRgba(image, 24, 4, {1, 0, 0, 1});
}

TEST(SoftMask, MaskAndGroupOpacityMultiply) {
    // Luminosity .5 (gray content) × group opacity .5 = .25.
    Page page;
    beginMasked(
        page, dl::SoftMaskKind::kLuminosity,
        [](Page& p) {
            p.all({0.5f, 0.5f, 0.5f});
        },
        {}, dl::kNone, 0.5f);
    page.all({1, 1, 1}).end();
    expectRgba(render(page.build()), 8, 8, {0.25f, 0.25f, 0.25f, 0.25f});
}

TEST(SoftMask, MaskContentMayItselfBeMaskedAndBlend) {
    // The mask's content is a group masked by an alpha mask (x < 16) holding white, and a
    // Multiply by gray .5 over all of it: the outer mask is lum = 1·.5 at x < 16, 0 (black
    // · .5) elsewhere.
    Page page;
    beginMasked(page, dl::SoftMaskKind::kLuminosity, [](Page& p) {
        beginMasked(p, dl::SoftMaskKind::kAlpha, [](Page& q) {
            q.rect(0, 0, 16, kSize, {0, 0, 0});
        });
        p.all({1, 1, 1}).end().all({0.5f, 0.5f, 0.5f}, 1, BlendMode::kMultiply);
    });
    page.all({1, 0, 0}).end();
    const auto image = render(page.build());
    expectRgba(image, 4, 4, {0.5f, 0, 0, 0.5f});
    expectRgba(image, 24, 4, {0, 0, 0, 0});
}

TEST(SoftMask, CmykLuminosityMaskAndTiles) {
    // In NChannel the mask's content is CMYK: no ink over the black BC reads as white, so the
    // mask is 1 where the content paints and lum(black) = 0 elsewhere.
    Page page;
    beginMasked(page, dl::SoftMaskKind::kLuminosity, [](Page& p) {
        p.rect(0, 0, 16, kSize, {0, 0, 0, 0}, 1, BlendMode::kNormal, dl::kDeviceCMYK);
    });
    page.all({0, 0, 0, 0.5f}, 1, BlendMode::kNormal, dl::kDeviceCMYK).end();
    const auto list = page.build();
    const auto image = renderN(list);
    expectInks(image, 4, 4, {0, 0, 0, 0.5f, 1});
    expectInks(image, 24, 4, {0, 0, 0, 0, 0});
    // The same in RGB with 16-pixel tiles as with one tile.
    EXPECT_EQ(0, std::memcmp(render(list, 16).data(), render(list, 256).data(),
                             size_t(kSize) * kSize * 4));
}

TEST(SoftMask, NChannelLuminosityOfAnRgbGroupIsTakenInRgb) {
    // A gray or RGB mask group is composited in RGB even when the page is CMYK (§11.6.5.2: in
    // the group's color space): green content over black BC gives Lum = .59, not the
    // luminosity of green's CMYK (about .70 through the output profile); gray .5 gives .5.
    // CSS luminance (SVG masks) weighs green .7154.
    for (const auto& [kind, green] : {std::pair{dl::SoftMaskKind::kLuminosity, 0.59f},
                                      std::pair{dl::SoftMaskKind::kLuminance, 0.7154f}}) {
        for (const uint32_t space : {dl::kDeviceGray, dl::kDeviceRGB}) {
            Page page;
            beginMasked(
                page, kind,
                [](Page& p) {
                    p.rect(0, 0, 8, kSize, {0, 1, 0})
                        .rect(8, 0, 8, kSize, {0.5f}, 1, BlendMode::kNormal, dl::kDeviceGray);
                },
                space == dl::kDeviceRGB ? std::vector<float>{0, 0, 0} : std::vector<float>{},
                dl::kNone, 1.0f, space);
            page.all({0, 0, 0, 1}, 1, BlendMode::kNormal, dl::kDeviceCMYK).end();
            const auto image = renderN(page.build());
            expectInks(image, 4, 4, {0, 0, 0, green, green});
            expectInks(image, 12, 4, {0, 0, 0, 0.5f, 0.5f}, 2.5f / 255.0f);
            expectInks(image, 24, 4, {0, 0, 0, 0, 0});
        }
    }
}

TEST(SoftMask, NChannelLuminosityOfACmykGroupIsTheDeviceCmykFormula) {
    // A CMYK mask group stays in the inks: Y = .30 (1 − C)(1 − K) + .59 (1 − M)(1 − K) +
    // .11 (1 − Y)(1 − K) (§11.6.5.2's DeviceCMYK formula) of C .5, K .2 over BC K = 1.
    Page page;
    beginMasked(
        page, dl::SoftMaskKind::kLuminosity,
        [](Page& p) {
            p.rect(0, 0, 16, kSize, {0.5f, 0, 0, 0.2f}, 1, BlendMode::kNormal, dl::kDeviceCMYK);
        },
        {0, 0, 0, 1}, dl::kNone, 1.0f, dl::kDeviceCMYK);
    page.all({0, 0, 0, 1}, 1, BlendMode::kNormal, dl::kDeviceCMYK).end();
    const auto image = renderN(page.build());
    const float y = 0.3f * 0.5f * 0.8f + 0.59f * 0.8f + 0.11f * 0.8f;
    expectInks(image, 4, 4, {0, 0, 0, y, y});
    expectInks(image, 24, 4, {0, 0, 0, 0, 0});
}

// ---- Overprint (§11.7.4) ---------------------------------------------------------------------

/// Backdrop: full cyan at x < 16 and spot "Orange" 1 at x ≥ 16; then `top` painted over the
/// whole page with overprint `op` and OPM `mode`.
dl::DisplayList overprintScene(bool spotOnTop, bool op, uint8_t mode) {
    Page page;
    const uint32_t orange = addSeparation(page.builder(), "Orange", {0, 0.5f, 1, 0});
    page.rect(0, 0, 16, kSize, {1, 0, 0, 0}, 1, BlendMode::kNormal, dl::kDeviceCMYK)
        .rect(16, 0, 16, kSize, {1}, 1, BlendMode::kNormal, orange);
    dl::Paint paint;
    paint.space = spotOnTop ? orange : dl::kDeviceCMYK;
    paint.overprint = op;
    paint.overprintMode = mode;
    const std::vector<float> color =
        spotOnTop ? std::vector<float>{0.5f} : std::vector<float>{0, 1, 0, 0};
    dl::PathBuilder all;
    all.rect(0, 0, kSize, kSize);
    page.builder().fillPath(page.builder().addPath(all), 0, dl::FillRule::kNonZero,
                            page.builder().addPaint(paint, color));
    return page.build();
}

TEST(Overprint, OffKnocksOutEveryOtherInk) {
    const auto image = renderN(overprintScene(false, false, 0), {"Orange"});
    expectInks(image, 4, 4, {0, 1, 0, 0, 0, 1});
    expectInks(image, 24, 4, {0, 1, 0, 0, 0, 1});
}

TEST(Overprint, DeviceCmykWithOpm0PaintsAllProcessInksAndKeepsSpots) {
    // OPM 0: all four process components are named (the zero C knocks out the cyan); the
    // spot plate is not named and keeps its ink.
    const auto image = renderN(overprintScene(false, true, 0), {"Orange"});
    expectInks(image, 4, 4, {0, 1, 0, 0, 0, 1});
    expectInks(image, 24, 4, {0, 1, 0, 0, 1, 1});
}

TEST(Overprint, DeviceCmykWithOpm1LeavesZeroComponents) {
    // OPM 1: a component of 0 leaves its plate: cyan and magenta print together.
    const auto image = renderN(overprintScene(false, true, 1), {"Orange"});
    expectInks(image, 4, 4, {1, 1, 0, 0, 0, 1});
    expectInks(image, 24, 4, {0, 1, 0, 0, 1, 1});
}

TEST(Overprint, ASpotOverprintsProcessInks) {
    // A Separation names only its own plate: the cyan under it stays.
    const auto image = renderN(overprintScene(true, true, 0), {"Orange"});
    expectInks(image, 4, 4, {1, 0, 0, 0, 0.5f, 1});
    expectInks(image, 24, 4, {0, 0, 0, 0, 0.5f, 1});
    const auto knocked = renderN(overprintScene(true, false, 0), {"Orange"});
    expectInks(knocked, 4, 4, {0, 0, 0, 0, 0.5f, 1});
}

TEST(Overprint, OverTransparentAndInRgbItChangesNothingVisible) {
    // Over nothing the kept plates stay empty; RGB output ignores overprint.
    Page page;
    dl::Paint paint;
    paint.space = dl::kDeviceCMYK;
    paint.overprint = true;
    paint.overprintMode = 1;
    dl::PathBuilder all;
    all.rect(0, 0, kSize, kSize);
    page.all({0, 0, 1, 0}, 1, BlendMode::kNormal, dl::kDeviceCMYK);
    page.builder().fillPath(page.builder().addPath(all), 0, dl::FillRule::kNonZero,
                            page.builder().addPaint(paint, std::vector<float>{0, 1, 0, 0}));
    const auto list = page.build();
    expectInks(renderN(list), 4, 4, {0, 1, 1, 0, 1});
    const auto rgb = render(list);
    Page plain;
    plain.all({0, 0, 1, 0}, 1, BlendMode::kNormal, dl::kDeviceCMYK)
        .all({0, 1, 0, 0}, 1, BlendMode::kNormal, dl::kDeviceCMYK);
    EXPECT_EQ(0, std::memcmp(rgb.data(), render(plain.build()).data(), rgb.sizeBytes()));
}

// ---- Groups of one paint (SceneGeometry::foldGroup) ------------------------------------------

/// `list` prepared for the CPU backend (kSize × kSize) into `layout`.
std::shared_ptr<const scene::SceneGeometry> prepare(const dl::DisplayList& list,
                                                    render::PixelLayout layout = {}) {
    scene::ThreadPool pool(1);
    std::vector<std::unique_ptr<render::Stroker>> strokers;
    render::RenderOptions options;
    options.width = options.height = kSize;
    auto built = scene::SceneGeometry::build(list, options, layout, pool, strokers);
    EXPECT_TRUE(built.isOk()) << built.status().toString();
    return built.isOk() ? std::move(built).value() : nullptr;
}

/// Whether every group of `geometry`'s main list is drawn without a layer.
bool noLayers(const scene::SceneGeometry& geometry) {
    for (uint32_t i = 0; i < geometry.mainSize(); ++i) {
        const scene::PreparedCommand& c = geometry.command(i);
        if (c.tag == dl::CommandTag::kBeginGroup && !c.elided) return false;
    }
    return geometry.groupNesting() == 0;
}

/// The first paint of `geometry`'s main list.
const scene::PreparedCommand& firstPaint(const scene::SceneGeometry& geometry) {
    for (uint32_t i = 0; i < geometry.mainSize(); ++i)
        if (geometry.command(i).tag == dl::CommandTag::kFillPath) return geometry.command(i);
    ADD_FAILURE() << "no paint";
    return geometry.command(0);
}

TEST(GroupPlan, AGroupOfOnePaintIsThatPaintWithTheGroupsModeAndOpacity) {
    // Isolated, opacity .5: the paint at alpha .8 × .5; its own Screen does not matter over
    // the transparent layer, the group's Multiply does.
    Page page;
    page.all({0, 1, 0}).begin(true, false, BlendMode::kMultiply, 0.5f);
    page.rect(2, 2, 9, 9, {1, 0, 0}, 0.8f, BlendMode::kScreen).end();
    auto geometry = prepare(page.build());
    ASSERT_TRUE(geometry);
    EXPECT_TRUE(noLayers(*geometry));
    const scene::PreparedCommand& paint = geometry->command(2);
    EXPECT_EQ(paint.blend, BlendMode::kMultiply);
    EXPECT_EQ(geometry->color(paint.paint)[3], 102); // .4 × 255
    // Nested groups of one paint fold one into the next: opacities multiply; knockout groups
    // and groups that paint nothing take no layer either.
    Page nested;
    nested.begin(true, false, BlendMode::kNormal, 0.5f).begin(true, true, BlendMode::kNormal, 0.5f);
    nested.begin(false).end().rect(2, 2, 9, 9, {1, 0, 0}).end().end();
    geometry = prepare(nested.build());
    ASSERT_TRUE(geometry);
    EXPECT_TRUE(noLayers(*geometry));
    EXPECT_EQ(geometry->color(firstPaint(*geometry).paint)[3], 64); // .25 × 255
    // A non-isolated Normal, opaque knockout group keeps its paint's own mode.
    Page knockout;
    knockout.all({0, 1, 0}).begin(false, true).rect(2, 2, 9, 9, {1, 0, 0}, 1, BlendMode::kScreen);
    geometry = prepare(knockout.end().build());
    ASSERT_TRUE(geometry);
    EXPECT_TRUE(noLayers(*geometry));
    EXPECT_EQ(geometry->command(2).blend, BlendMode::kScreen);
}

TEST(GroupPlan, GroupsWhoseResultIsNotOnePaintKeepTheirLayer) {
    auto layered = [](Page& page, render::PixelLayout layout = {}) {
        auto geometry = prepare(page.build(), std::move(layout));
        return geometry && !noLayers(*geometry);
    };
    Page two; // two paints: the second composites over the first inside the layer
    two.begin(true, false, BlendMode::kNormal, 0.5f).all({1, 0, 0}).all({0, 0, 1}, 0.5f).end();
    EXPECT_TRUE(layered(two));
    Page inKnockout; // an element of a knockout group knocks out by its shape, not its alpha
    inKnockout.begin(true, true).all({1, 0, 0}).begin(true, false, BlendMode::kNormal, 0.5f);
    inKnockout.rect(2, 2, 9, 9, {0, 0, 1}).end().end();
    EXPECT_TRUE(layered(inKnockout));
    Page masked; // a soft mask needs the group's result
    beginMasked(masked, dl::SoftMaskKind::kAlpha, [](Page& p) { p.rect(0, 0, 16, 16, {0, 0, 0}); });
    masked.all({1, 0, 0}).end();
    EXPECT_TRUE(layered(masked));
    Page blending; // non-isolated: the paint's Screen sees the backdrop, then the opacity
    blending.all({0, 1, 0}).begin(false, true, BlendMode::kNormal, 0.5f);
    blending.rect(2, 2, 9, 9, {1, 0, 0}, 1, BlendMode::kScreen).end();
    EXPECT_TRUE(layered(blending));
    Page rgb; // in NChannel output an RGB group's colors go through RGB
    rgb.begin(true, false, BlendMode::kMultiply, 1.0f, dl::kDeviceRGB).all({1, 0, 0}).end();
    EXPECT_TRUE(layered(rgb, {render::PixelFormat::kNChannel8, {}}));
    Page overprint; // overprint keeps the layer's inks, not the backdrop's
    overprint.begin(true, false, BlendMode::kNormal, 0.5f);
    dl::Paint paint;
    paint.space = dl::kDeviceCMYK;
    paint.overprint = true;
    paint.overprintMode = 1; // the zero components are not painted
    dl::PathBuilder all;
    all.rect(0, 0, kSize, kSize);
    overprint.builder().fillPath(
        overprint.builder().addPath(all), 0, dl::FillRule::kNonZero,
        overprint.builder().addPaint(paint, std::vector<float>{0, 1, 0, 0}));
    overprint.end();
    EXPECT_TRUE(layered(overprint, {render::PixelFormat::kNChannel8, {}}));
}

TEST(GroupPlan, AFoldedGroupDrawsWhatItsLayerDraws) {
    // Each group of one paint against the same group holding a second paint that covers no
    // pixel, which keeps its layer: every mode, opacity, isolation, knockout and inner mode, over a
    // backdrop with antialiased edges, in RGB and NChannel 8 and 16 bit. The two differ by
    // the layer's rounding only: at most 2 of 255 in 8 bits, 0.05 of 255 in 16.
    auto page = [](BlendMode mode, float opacity, bool isolated, bool knockout, BlendMode inner,
                   bool layer) {
        Page p(!isolated);
        p.rect(0, 0, 20, kSize, {0.9f, 0.6f, 0.1f}, 0.75f);
        p.begin(isolated, knockout, mode, opacity);
        p.rect(3.5f, 2.25f, 21, 17.5f, {0.2f, 0.5f, 0.8f}, 0.8f, inner);
        if (layer) p.rect(30, 30, 0, 0, {0, 0, 0}); // covers nothing, not even in knockout
        return p.end().build();
    };
    float worst8 = 0, worst16 = 0;
    for (int m = 0; m < dl::kBlendModeCount; ++m)
        for (float opacity : {1.0f, 0.6f})
            for (bool isolated : {true, false})
                for (bool knockout : {false, true})
                    for (BlendMode inner : {BlendMode::kNormal, BlendMode::kScreen}) {
                        const auto mode = BlendMode(m);
                        const auto folded = page(mode, opacity, isolated, knockout, inner, false);
                        const auto layered = page(mode, opacity, isolated, knockout, inner, true);
                        // The reference takes a layer, unless it is a trivial group.
                        const bool trivial =
                            mode == BlendMode::kNormal && opacity == 1.0f && !knockout;
                        ASSERT_TRUE(trivial || !noLayers(*prepare(layered)));
                        const std::string what =
                            "mode " + std::to_string(m) + " opacity " + std::to_string(opacity) +
                            (isolated ? " isolated" : " non-isolated") +
                            (knockout ? " knockout" : "") + " inner " + std::to_string(int(inner));
                        const auto a = render(folded), b = render(layered);
                        for (size_t i = 0; i < a.sizeBytes(); ++i)
                            worst8 = std::max(worst8, std::abs(float(a.data()[i]) - b.data()[i]));
                        for (uint32_t depth : {8u, 16u}) {
                            const auto x = renderN(folded, {}, depth),
                                       y = renderN(layered, {}, depth);
                            for (uint32_t py = 0; py < kSize; ++py)
                                for (uint32_t px = 0; px < kSize; ++px)
                                    for (uint32_t c = 0; c < x.channels(); ++c) {
                                        const float d =
                                            std::abs(x.sample(px, py, c) - y.sample(px, py, c)) *
                                            255.0f;
                                        (depth == 8 ? worst8 : worst16) =
                                            std::max(depth == 8 ? worst8 : worst16, d);
                                        ASSERT_LE(d, depth == 8 ? 2.0f : 0.05f)
                                            << what << " depth " << depth << " at " << px << ","
                                            << py << " channel " << c;
                                    }
                        }
                        ASSERT_LE(worst8, 2.0f) << what;
                    }
    std::printf("largest difference: %.2f of 255 (8-bit), %.3f (16-bit)\n", worst8, worst16);
}

} // namespace
} // namespace tessera::testing
