// The GPU backend's transparency against the CPU reference (PDF 32000-1 §11.3 – §11.7, paper §6
// – §7): every blend mode, soft masks, tiling patterns, non-isolated, knockout and paper groups,
// groups inside knockout groups, overprint, aliased paints and mesh shadings.
#include "gpu_test_fixture.h"

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>

namespace tessera::testing {
namespace {

// ---- Blend modes and soft masks (PDF 32000-1 §11.3.5, §11.6.5; paper §6) ----

/// A backdrop of four colored, partly transparent bands; then, with `mode`, a solid paint, an
/// axial shading and (NChannel) a spot paint over it, and an isolated group with `mode`
/// holding two overlapping paints at opacity 0.8.
dl::DisplayList blendScene(dl::BlendMode mode, bool nchannel) {
    dl::DisplayListBuilder b({0, 0, 64, 64});
    auto color = [&](int i, float alpha, dl::BlendMode m) {
        const float v[4] = {0.15f * float(i % 5), 0.8f - 0.2f * float(i % 4),
                            0.3f + 0.15f * float(i % 3), 0.1f * float(i % 2)};
        return nchannel ? b.addSolidPaint(dl::kDeviceCMYK, v, alpha, m)
                        : b.addSolidPaint(dl::kDeviceRGB, v, alpha, m);
    };
    for (int i = 0; i < 4; ++i) {
        dl::PathBuilder band;
        band.rect(0, 16.0f * float(i), 64, 16);
        b.fillPath(b.addPath(band), 0, dl::FillRule::kNonZero,
                   color(i, i == 3 ? 0.6f : 1.0f, dl::BlendMode::kNormal));
    }
    b.fillPath(b.addPath(star(20, 20, 18)), 0, dl::FillRule::kNonZero, color(5, 0.9f, mode));
    dl::PathBuilder box;
    box.rect(34, 4, 26, 26);
    b.fillPath(b.addPath(box), 0, dl::FillRule::kNonZero,
               axialPaint(b, {30, 4, 60, 30}, {1, 0.2f, 0}, {0, 0.4f, 1}, 0.85f, mode));
    if (nchannel) {
        const uint32_t space = addSeparation(b, "Spot Orange", {0, 0.5f, 1, 0});
        const float tint[1] = {0.7f};
        dl::PathBuilder spot;
        spot.rect(4, 40, 20, 20);
        b.fillPath(b.addPath(spot), 0, dl::FillRule::kNonZero,
                   b.addSolidPaint(space, tint, 0.9f, mode));
    }
    dl::Group group;
    group.isolated = true;
    group.blend = mode;
    group.opacity = 0.8f;
    b.beginGroup(b.addGroup(group));
    dl::PathBuilder a, c;
    a.rect(28, 34, 20, 20);
    c.ellipse(46, 48, 14, 12);
    b.fillPath(b.addPath(a), 0, dl::FillRule::kNonZero, color(6, 1.0f, dl::BlendMode::kNormal));
    b.fillPath(b.addPath(c), 0, dl::FillRule::kNonZero, color(7, 0.7f, dl::BlendMode::kNormal));
    b.endGroup();
    return finish(b);
}

TEST_F(GpuTest, EveryBlendModeMatchesTheCpu) {
    for (int m = 0; m < dl::kBlendModeCount; ++m) {
        const auto mode = dl::BlendMode(m);
        for (auto format : {render::PixelFormat::kRgba8Premultiplied,
                            render::PixelFormat::kNChannel8, render::PixelFormat::kNChannel16}) {
            Frame f;
            f.format = format;
            const bool nchannel = render::isNChannel(format);
            if (nchannel) f.spots = {"Spot Orange"};
            const GpuCpuDiff d = compare(blendScene(mode, nchannel), f);
            EXPECT_TRUE(d.passes(kAllowedDelta, kBudget))
                << dl::blendModeName(mode) << " format " << int(format) << ": " << d.describe();
        }
    }
}

TEST_F(GpuTest, BlendModesAcrossSeveralFramebuffersMatchTheCpu) {
    // 22 spots: 9 layers, more than the 8 draw buffers, so a blend pass runs per framebuffer
    // and each reads its own layers of the backdrop copy.
    std::vector<std::string> spots;
    for (int i = 0; i < 22; ++i) {
        std::string name = "S"; // not "S" + to_string: GCC 12's -Wrestrict false positive
        name += std::to_string(i);
        spots.push_back(name);
    }
    for (auto mode : {dl::BlendMode::kMultiply, dl::BlendMode::kLuminosity}) {
        dl::DisplayListBuilder b({0, 0, 64, 64});
        for (int i = 0; i < 22; ++i) {
            const uint32_t space = addSeparation(b, spots[size_t(i)], {0.1f, 0.4f, 0.2f, 0});
            const float tint[1] = {0.2f + 0.03f * float(i)};
            dl::PathBuilder r;
            r.rect(float(i % 8) * 8, float(i / 8) * 20, 30, 24);
            b.fillPath(b.addPath(r), 0, dl::FillRule::kNonZero,
                       b.addSolidPaint(space, tint, 0.9f, i >= 11 ? mode : dl::BlendMode::kNormal));
        }
        b.fillPath(b.addPath(star(32, 32, 28)), 0, dl::FillRule::kNonZero,
                   cmyk(b, 0.2f, 0.6f, 0.1f, 0.3f, 0.8f));
        Frame f;
        f.format = render::PixelFormat::kNChannel8;
        f.spots = spots;
        const GpuCpuDiff d = compare(finish(b), f);
        EXPECT_TRUE(d.passes(kAllowedDelta, kBudget))
            << dl::blendModeName(mode) << ": " << d.describe();
    }
}

/// A group masked by a soft mask of `kind` whose content is a gradient-like set of gray bars,
/// a clipped disc and a nested masked group; the page has a clip in force around the masked
/// group (which must not clip the mask's content, §11.6.5.2, only the group).
dl::DisplayList softMaskScene(dl::SoftMaskKind kind, bool withTransfer, bool nchannel) {
    dl::DisplayListBuilder b({0, 0, 64, 64});
    dl::PathBuilder page;
    page.rect(0, 0, 64, 64);
    b.fillPath(b.addPath(page), 0, dl::FillRule::kNonZero,
               nchannel ? cmyk(b, 0, 0.1f, 0.4f, 0) : rgb(b, 0.9f, 0.85f, 0.5f));
    auto gray = [&](float v, float alpha) {
        const float c[1] = {v};
        return b.addSolidPaint(dl::kDeviceGray, c, alpha);
    };
    // The inner mask: a disc of white.
    dl::SoftMask inner;
    inner.kind = dl::SoftMaskKind::kAlpha;
    inner.content = b.beginSubList();
    dl::PathBuilder disc;
    disc.ellipse(44, 44, 12, 12);
    b.fillPath(b.addPath(disc), 0, dl::FillRule::kNonZero, gray(1, 0.8f));
    b.endSubList();
    const uint32_t innerMask = b.addSoftMask(std::move(inner));
    dl::SoftMask mask;
    mask.kind = kind;
    mask.content = b.beginSubList();
    for (int i = 0; i < 8; ++i) {
        dl::PathBuilder bar;
        bar.rect(float(i) * 8, 0, 8, 64);
        b.fillPath(b.addPath(bar), 0, dl::FillRule::kNonZero,
                   gray(float(i) / 7.0f, 0.5f + 0.06f * float(i)));
    }
    dl::PathBuilder clip;
    clip.rect(8, 8, 24, 24);
    b.pushClipPath(b.addPath(clip), 0, dl::FillRule::kNonZero);
    b.fillPath(b.addPath(star(20, 20, 16)), 0, dl::FillRule::kNonZero, gray(1, 1));
    b.popClip();
    dl::Group nested;
    nested.softMask = innerMask;
    b.beginGroup(b.addGroup(nested));
    b.fillPath(b.addPath(page), 0, dl::FillRule::kNonZero, gray(0.1f, 1));
    b.endGroup();
    b.endSubList();
    mask.backdropSpace = dl::kDeviceGray;
    if (kind == dl::SoftMaskKind::kLuminosity) mask.backdrop = {0.3f};
    if (kind == dl::SoftMaskKind::kLuminosity && nchannel) {
        // A CMYK group, composited in the output's inks by both backends (a gray or RGB one
        // is composited in RGB, which only the cpu backend does).
        mask.backdropSpace = dl::kDeviceCMYK;
        mask.backdrop = {0, 0, 0, 0.7f};
    }
    if (withTransfer) {
        dl::SampledFunction tr;
        tr.inputs = 1;
        tr.outputs = 1;
        tr.domain = {0, 1};
        tr.size = {3};
        tr.samples = {1, 0.2f, 0.7f};
        mask.transfer = b.addFunction(std::move(tr));
    }
    dl::PathBuilder window;
    window.ellipse(32, 32, 30, 28);
    b.pushClipPath(b.addPath(window), 0, dl::FillRule::kNonZero);
    dl::Group g;
    g.softMask = b.addSoftMask(std::move(mask));
    g.opacity = 0.9f;
    b.beginGroup(b.addGroup(g));
    b.fillPath(b.addPath(page), 0, dl::FillRule::kNonZero,
               nchannel ? cmyk(b, 0.8f, 0.2f, 0, 0.1f) : rgb(b, 0.1f, 0.3f, 0.9f));
    b.fillPath(b.addPath(star(40, 28, 20)), 0, dl::FillRule::kNonZero,
               nchannel ? cmyk(b, 0, 0.9f, 0.6f, 0, 0.7f) : rgb(b, 0.9f, 0.1f, 0.2f, 0.7f));
    b.endGroup();
    b.popClip();
    return finish(b);
}

TEST_F(GpuTest, SoftMasksMatchTheCpu) {
    for (auto kind :
         {dl::SoftMaskKind::kAlpha, dl::SoftMaskKind::kLuminosity, dl::SoftMaskKind::kLuminance})
        for (bool transfer : {false, true})
            for (auto format :
                 {render::PixelFormat::kRgba8Premultiplied, render::PixelFormat::kNChannel8,
                  render::PixelFormat::kNChannel16}) {
                Frame f;
                f.format = format;
                const bool nchannel = render::isNChannel(format);
                if (kind == dl::SoftMaskKind::kLuminance && nchannel) {
                    // Composited in RGB: refused by name (the daemon draws it on the cpu).
                    std::vector<uint8_t> pixels;
                    const Status s =
                        renderInto(*sGpu, softMaskScene(kind, transfer, nchannel), f, pixels);
                    EXPECT_EQ(s.code(), ErrorCode::kUnsupported) << s.toString();
                    continue;
                }
                const GpuCpuDiff d = compare(softMaskScene(kind, transfer, nchannel), f);
                EXPECT_TRUE(d.passes(kAllowedDelta, kBudget))
                    << "kind " << int(kind) << " transfer " << transfer << " format " << int(format)
                    << ": " << d.describe();
            }
}

TEST_F(GpuTest, ASoftMaskInsideClipsPastTheDepthLevelsMatchesTheCpu) {
    // 300 nested clips (past the 254 depth levels: a saved run), then a masked group inside
    // them: the mask's own saved run must not end the clips' run at its pops.
    dl::DisplayListBuilder b({0, 0, 64, 64});
    for (int i = 0; i < 300; ++i) {
        dl::PathBuilder clip;
        clip.rect(1.0f + 0.05f * float(i), 1.0f + 0.05f * float(i), 60, 60);
        b.pushClipPath(b.addPath(clip), 0, dl::FillRule::kNonZero);
    }
    dl::SoftMask mask;
    mask.kind = dl::SoftMaskKind::kAlpha;
    mask.content = b.beginSubList();
    dl::PathBuilder inner;
    inner.rect(10, 10, 30, 30);
    b.pushClipPath(b.addPath(inner), 0, dl::FillRule::kNonZero);
    b.fillPath(b.addPath(star(28, 28, 26)), 0, dl::FillRule::kNonZero, rgb(b, 0, 0, 0, 0.8f));
    b.popClip();
    b.endSubList();
    dl::Group g;
    g.softMask = b.addSoftMask(std::move(mask));
    b.beginGroup(b.addGroup(g));
    dl::PathBuilder all;
    all.rect(0, 0, 64, 64);
    b.fillPath(b.addPath(all), 0, dl::FillRule::kNonZero, rgb(b, 0.2f, 0.7f, 0.3f));
    b.endGroup();
    b.fillPath(b.addPath(star(40, 40, 20)), 0, dl::FillRule::kNonZero, rgb(b, 0.9f, 0.2f, 0.1f));
    for (int i = 0; i < 300; ++i)
        b.popClip();
    b.fillPath(b.addPath(star(50, 14, 12)), 0, dl::FillRule::kNonZero, rgb(b, 0.1f, 0.1f, 0.9f));
    dl::Limits limits;
    limits.maxNestingDepth = 1024;
    auto list = b.build(limits);
    ASSERT_TRUE(list.isOk()) << list.status().toString();
    const GpuCpuDiff d = compare(*list, Frame{});
    EXPECT_TRUE(d.passes(kAllowedDelta, kBudget)) << d.describe();
}

/// Tiling patterns (PDF 32000-1 §8.7.3): a colored cell with overlapping copies (BBox wider
/// than the step) under a rotation and scale, drawn with a blend mode; an uncolored cell
/// painted in two colors at integer alignment; a pattern at paint alpha 0.6 in a clip.
dl::DisplayList patternScene(bool nchannel) {
    dl::DisplayListBuilder b({0, 0, 64, 64});
    auto solid = [&](float r, float g, float bl, float alpha = 1.0f) {
        return nchannel ? cmyk(b, 1 - r, 1 - g, 1 - bl, 0, alpha) : rgb(b, r, g, bl, alpha);
    };
    dl::PathBuilder page;
    page.rect(0, 0, 64, 64);
    b.fillPath(b.addPath(page), 0, dl::FillRule::kNonZero, solid(0.95f, 0.9f, 0.7f));
    auto pattern = [&](auto cell, dl::Rect bbox, float step, dl::Affine matrix, bool colored) {
        dl::TilingPattern p;
        p.cell = b.beginSubList();
        cell();
        b.endSubList();
        p.bbox = bbox;
        p.xStep = p.yStep = step;
        p.matrix = matrix;
        p.colored = colored;
        return b.addPattern(p);
    };
    const uint32_t colored = pattern(
        [&] {
            // A steep gradient under the shapes: between texel centres the period is mixed
            // bilinearly, which interior pixels show.
            dl::PathBuilder cell;
            cell.rect(0, 0, 10, 9);
            b.fillPath(b.addPath(cell), 0, dl::FillRule::kNonZero,
                       axialPaint(b, {0, 0, 10, 0}, {1, 1, 0}, {0, 0.2f, 0.6f}));
            dl::PathBuilder r, c;
            r.rect(0, 0, 6, 6);
            c.ellipse(6, 6, 4, 3);
            b.fillPath(b.addPath(r), 0, dl::FillRule::kNonZero, solid(0.9f, 0.2f, 0.1f));
            b.fillPath(b.addPath(c), 0, dl::FillRule::kNonZero, solid(0.1f, 0.3f, 0.9f, 0.7f));
        },
        {0, 0, 10, 9}, 8, dl::Affine{1.3f, 0.5f, -0.5f, 1.3f, 3, 1}, true);
    const uint32_t stencil = pattern(
        [&] {
            dl::PathBuilder d;
            d.ellipse(4, 4, 3, 3);
            b.fillPath(b.addPath(d), 0, dl::FillRule::kNonZero, solid(0, 0, 0));
        },
        {0, 0, 8, 8}, 8, dl::Affine{}, false);
    auto patternPaint = [&](uint32_t id, float alpha, std::vector<float> color,
                            dl::BlendMode mode = dl::BlendMode::kNormal) {
        dl::Paint paint;
        paint.kind = dl::PaintKind::kPattern;
        paint.pattern = id;
        paint.alpha = alpha;
        paint.blend = mode;
        paint.space = nchannel ? dl::kDeviceCMYK : dl::kDeviceRGB;
        return b.addPaint(paint, color);
    };
    b.fillPath(b.addPath(star(24, 24, 22)), 0, dl::FillRule::kNonZero,
               patternPaint(colored, 1.0f, {}, dl::BlendMode::kMultiply));
    dl::PathBuilder left, right;
    left.rect(36, 2, 26, 28);
    right.rect(2, 40, 30, 22);
    const std::vector<float> green =
        nchannel ? std::vector<float>{0.8f, 0, 0.9f, 0.1f} : std::vector<float>{0.1f, 0.7f, 0.2f};
    const std::vector<float> violet =
        nchannel ? std::vector<float>{0.4f, 0.8f, 0, 0} : std::vector<float>{0.5f, 0.1f, 0.8f};
    b.fillPath(b.addPath(left), 0, dl::FillRule::kNonZero, patternPaint(stencil, 1.0f, green));
    b.fillPath(b.addPath(right), 0, dl::FillRule::kNonZero, patternPaint(stencil, 0.8f, violet));
    dl::PathBuilder clip;
    clip.ellipse(48, 48, 14, 12);
    b.pushClipPath(b.addPath(clip), 0, dl::FillRule::kNonZero);
    b.fillPath(b.addPath(page), 0, dl::FillRule::kNonZero, patternPaint(colored, 0.6f, {}));
    b.popClip();
    return finish(b);
}

TEST_F(GpuTest, TilingPatternsMatchTheCpu) { expectEveryFormatMatches(patternScene); }

TEST_F(GpuTest, APatternsPeriodIsSampledAsTheCpuSamplesIt) {
    // A rotated pattern whose cell is a ramp filling its step, over the whole page: no path
    // edge inside, so every pixel is compared (no edge probes). Between texel centres the
    // period is mixed bilinearly on both backends; nearest sampling would miss by up to half a
    // texel's slope almost everywhere.
    dl::DisplayListBuilder b({0, 0, 64, 64});
    dl::TilingPattern pattern;
    pattern.cell = b.beginSubList();
    dl::PathBuilder cell;
    cell.rect(0, 0, 10, 10);
    b.fillPath(b.addPath(cell), 0, dl::FillRule::kNonZero,
               axialPaint(b, {0, 0, 10, 10}, {0.1f, 0.9f, 0.2f}, {0.9f, 0.1f, 0.7f}));
    b.endSubList();
    pattern.bbox = {0, 0, 10, 10};
    pattern.xStep = pattern.yStep = 10;
    pattern.matrix = {1.2f, 0.7f, -0.7f, 1.2f, 5, 3};
    dl::Paint paint;
    paint.kind = dl::PaintKind::kPattern;
    paint.pattern = b.addPattern(pattern);
    dl::PathBuilder page;
    page.rect(0, 0, 64, 64);
    b.fillPath(b.addPath(page), 0, dl::FillRule::kNonZero, b.addPaint(paint));
    const dl::DisplayList list = finish(b);
    Frame frame;
    std::vector<uint8_t> gpu, cpu;
    ASSERT_TRUE(renderInto(*sGpu, list, frame, gpu).isOk());
    ASSERT_TRUE(renderInto(*sCpu, list, frame, cpu).isOk());
    const GpuCpuDiff d = compareGpuCpu(gpu.data(), cpu.data(), {}, frame.width, frame.height,
                                       frame.channels(), 1, kAllowedDelta);
    // The period's seams (where the ramp restarts) may round either way on either backend.
    EXPECT_TRUE(d.passes(kAllowedDelta, 0.03)) << d.describe();
}

/// Solid paint `i` of the group scenes' sequence of colors (the same components as CMYK or
/// RGB), at `alpha` with blend mode `m`.
uint32_t groupColor(dl::DisplayListBuilder& b, bool nchannel, int i, float alpha, dl::BlendMode m) {
    const float v[4] = {0.12f * float(i % 6), 0.85f - 0.18f * float(i % 4),
                        0.25f + 0.2f * float(i % 3), 0.08f * float(i % 3)};
    return nchannel ? b.addSolidPaint(dl::kDeviceCMYK, v, alpha, m)
                    : b.addSolidPaint(dl::kDeviceRGB, v, alpha, m);
}

void fillRect(dl::DisplayListBuilder& b, float x, float y, float w, float h, uint32_t paint) {
    dl::PathBuilder r;
    r.rect(x, y, w, h);
    b.fillPath(b.addPath(r), 0, dl::FillRule::kNonZero, paint);
}

/// A soft mask of `kind` (BC in `backdropSpace`, default black) whose content is one ellipse
/// of DeviceGray `gray` at alpha `alpha`: its id.
uint32_t discMask(dl::DisplayListBuilder& b, dl::SoftMaskKind kind, uint32_t backdropSpace,
                  float cx, float cy, float rx, float ry, float gray, float alpha) {
    dl::SoftMask mask;
    mask.kind = kind;
    mask.backdropSpace = backdropSpace;
    mask.content = b.beginSubList();
    dl::PathBuilder disc;
    disc.ellipse(cx, cy, rx, ry);
    const float g[1] = {gray};
    b.fillPath(b.addPath(disc), 0, dl::FillRule::kNonZero,
               b.addSolidPaint(dl::kDeviceGray, g, alpha));
    b.endSubList();
    return b.addSoftMask(std::move(mask));
}

/// Transparency groups over a backdrop of colored bands (PDF 32000-1 §11.4): a non-isolated
/// group whose elements blend (its backdrop removed at the end, at opacity 0.7 and with a group
/// blend mode), an isolated and a non-isolated knockout group of overlapping semi-transparent
/// elements (one with a blend mode), and a masked non-isolated group; with `paper`, the page
/// itself blends with its paper (Multiply at page level).
dl::DisplayList groupScene(bool nchannel, bool paper, dl::BlendMode groupBlend) {
    dl::DisplayListBuilder b({0, 0, 64, 64});
    b.setPaperBackdrop(paper);
    auto color = [&](int i, float alpha, dl::BlendMode m = dl::BlendMode::kNormal) {
        return groupColor(b, nchannel, i, alpha, m);
    };
    auto rect = [&](float x, float y, float w, float h, uint32_t paint) {
        fillRect(b, x, y, w, h, paint);
    };
    for (int i = 0; i < 4; ++i)
        rect(16.0f * float(i), 0, 16, 64, color(i, i == 2 ? 0.5f : 1.0f));
    if (paper) rect(4, 4, 20, 56, color(9, 0.9f, dl::BlendMode::kMultiply));
    dl::Group nonIsolated;
    nonIsolated.opacity = 0.7f;
    nonIsolated.blend = groupBlend;
    b.beginGroup(b.addGroup(nonIsolated));
    b.fillPath(b.addPath(star(20, 20, 18)), 0, dl::FillRule::kNonZero,
               color(5, 0.8f, dl::BlendMode::kDifference));
    rect(8, 24, 24, 10, color(6, 0.6f, dl::BlendMode::kMultiply));
    b.endGroup();
    for (bool isolated : {true, false}) {
        dl::Group knockout;
        knockout.knockout = true;
        knockout.isolated = isolated;
        b.beginGroup(b.addGroup(knockout));
        // Overlaps with interiors: each element replaces the ones under it.
        const float x = 34, y = isolated ? 2 : 34;
        rect(x, y, 16, 16, color(7, 0.7f));
        rect(x + 6, y + 6, 16, 16,
             color(8, 0.5f, isolated ? dl::BlendMode::kNormal : dl::BlendMode::kScreen));
        b.fillPath(b.addPath(star(x + 22, y + 6, 6)), 0, dl::FillRule::kNonZero,
                   color(3, 0.4f, dl::BlendMode::kMultiply));
        b.endGroup();
    }
    dl::Group masked;
    // NChannel: a CMYK group, which both backends composite in the inks.
    masked.softMask =
        discMask(b, dl::SoftMaskKind::kLuminosity, nchannel ? dl::kDeviceCMYK : dl::kDeviceGray, 16,
                 48, 12, 12, 1, 0.8f);
    b.beginGroup(b.addGroup(masked));
    rect(2, 36, 28, 26, color(4, 0.9f, dl::BlendMode::kHardLight));
    b.endGroup();
    return finish(b);
}

TEST_F(GpuTest, NonIsolatedKnockoutAndPaperGroupsMatchTheCpu) {
    for (bool paper : {false, true})
        for (auto blend : {dl::BlendMode::kNormal, dl::BlendMode::kMultiply, dl::BlendMode::kColor})
            for (auto format :
                 {render::PixelFormat::kRgba8Premultiplied, render::PixelFormat::kNChannel8,
                  render::PixelFormat::kNChannel16}) {
                Frame f;
                f.format = format;
                const GpuCpuDiff d =
                    compare(groupScene(render::isNChannel(format), paper, blend), f);
                EXPECT_TRUE(d.passes(kAllowedDelta, kBudget))
                    << "paper " << paper << " group " << dl::blendModeName(blend) << " format "
                    << int(format) << ": " << d.describe();
            }
}

TEST_F(GpuTest, OverprintMatchesTheCpu) {
    // PDF 32000-1 §11.7.4 in NChannel output: a spot painted with overprint leaves the process
    // inks under it; a DeviceCMYK paint with OPM 1 leaves the inks whose components are 0, with
    // OPM 0 only the spots; one of them with a blend mode and alpha.
    for (auto format : {render::PixelFormat::kNChannel8, render::PixelFormat::kNChannel16}) {
        dl::DisplayListBuilder b({0, 0, 64, 64});
        dl::PathBuilder page;
        page.rect(0, 0, 64, 64);
        b.fillPath(b.addPath(page), 0, dl::FillRule::kNonZero, cmyk(b, 0.2f, 0.5f, 0.1f, 0.3f));
        const uint32_t space = addSeparation(b, "Spot Green", {0.8f, 0, 0.9f, 0.1f});
        const float tint[1] = {0.6f};
        dl::PathBuilder bar;
        bar.rect(0, 20, 64, 12);
        b.fillPath(b.addPath(bar), 0, dl::FillRule::kNonZero, b.addSolidPaint(space, tint));
        auto paint = [&](uint32_t paintSpace, std::vector<float> color, uint8_t mode, float alpha,
                         dl::BlendMode blend = dl::BlendMode::kNormal) {
            dl::Paint p;
            p.space = paintSpace;
            p.overprint = true;
            p.overprintMode = mode;
            p.alpha = alpha;
            p.blend = blend;
            return b.addPaint(p, color);
        };
        b.fillPath(b.addPath(star(16, 16, 14)), 0, dl::FillRule::kNonZero,
                   paint(space, {0.9f}, 0, 1.0f));
        b.fillPath(b.addPath(star(44, 24, 18)), 0, dl::FillRule::kNonZero,
                   paint(dl::kDeviceCMYK, {0.7f, 0, 0.4f, 0}, 1, 0.8f));
        b.fillPath(b.addPath(star(24, 46, 16)), 0, dl::FillRule::kNonZero,
                   paint(dl::kDeviceCMYK, {0, 0.6f, 0, 0.2f}, 0, 1.0f));
        b.fillPath(b.addPath(star(48, 50, 12)), 0, dl::FillRule::kNonZero,
                   paint(dl::kDeviceCMYK, {0.3f, 0, 0, 0.5f}, 1, 0.9f, dl::BlendMode::kMultiply));
        // In knockout groups, isolated and not: the kept inks keep the surface's, the others
        // knock out what the group painted before.
        for (bool isolated : {true, false}) {
            dl::Group knockout;
            knockout.knockout = true;
            knockout.isolated = isolated;
            b.beginGroup(b.addGroup(knockout));
            dl::PathBuilder first;
            first.rect(isolated ? 2 : 34, 2, 26, 16);
            b.fillPath(b.addPath(first), 0, dl::FillRule::kNonZero,
                       cmyk(b, 0, 0.7f, 0.2f, 0, 0.9f));
            b.fillPath(b.addPath(star(isolated ? 16 : 48, 12, 10)), 0, dl::FillRule::kNonZero,
                       paint(dl::kDeviceCMYK, {0.6f, 0, 0, 0.1f}, 1, 0.8f,
                             isolated ? dl::BlendMode::kNormal : dl::BlendMode::kScreen));
            b.endGroup();
        }
        Frame f;
        f.format = format;
        f.spots = {"Spot Green"};
        const GpuCpuDiff d = compare(finish(b), f);
        EXPECT_TRUE(d.passes(kAllowedDelta, kBudget)) << int(format) << ": " << d.describe();
    }
}

TEST_F(GpuTest, AliasedPaintsInsideAnAntialiasedClipMatchTheCpu) {
    // Paints with antialias off (SVG shape-rendering: crispEdges, PDF /AntiAlias false): a
    // pixel is painted in full when at least half of it is covered, while the clip around them
    // stays antialiased; one aliased paint blends, one is in a group.
    for (auto format :
         {render::PixelFormat::kRgba8Premultiplied, render::PixelFormat::kNChannel8}) {
        const bool nchannel = render::isNChannel(format);
        dl::DisplayListBuilder b({0, 0, 64, 64});
        auto paint = [&](float r, float g, float bl, float alpha, bool antialias,
                         dl::BlendMode blend = dl::BlendMode::kNormal) {
            dl::Paint p;
            p.space = nchannel ? dl::kDeviceCMYK : dl::kDeviceRGB;
            p.alpha = alpha;
            p.antialias = antialias;
            p.blend = blend;
            const std::vector<float> ink{1 - r, 1 - g, 1 - bl, 0}, color{r, g, bl};
            return b.addPaint(p, nchannel ? ink : color);
        };
        dl::PathBuilder page;
        page.rect(0, 0, 64, 64);
        b.fillPath(b.addPath(page), 0, dl::FillRule::kNonZero, paint(0.9f, 0.9f, 0.6f, 1, true));
        dl::PathBuilder clip;
        clip.ellipse(32, 32, 29.3f, 25.7f);
        b.pushClipPath(b.addPath(clip), 0, dl::FillRule::kNonZero);
        b.fillPath(b.addPath(star(22, 22, 20.4f)), 0, dl::FillRule::kEvenOdd,
                   paint(0.1f, 0.3f, 0.8f, 1, false));
        dl::PathBuilder slant;
        slant.moveTo(30.3f, 6.2f).lineTo(60.7f, 20.1f).lineTo(44.2f, 58.9f).close();
        b.fillPath(b.addPath(slant), 0, dl::FillRule::kNonZero,
                   paint(0.8f, 0.1f, 0.2f, 0.7f, false, dl::BlendMode::kMultiply));
        dl::Group g;
        g.opacity = 0.8f;
        b.beginGroup(b.addGroup(g));
        dl::PathBuilder box;
        box.rect(6.4f, 36.6f, 30.2f, 20.7f);
        b.fillPath(b.addPath(box), 0, dl::FillRule::kNonZero, paint(0.2f, 0.7f, 0.3f, 1, false));
        b.endGroup();
        b.popClip();
        Frame f;
        f.format = format;
        const GpuCpuDiff d = compare(finish(b), f);
        EXPECT_TRUE(d.passes(kAllowedDelta, kBudget)) << int(format) << ": " << d.describe();
    }
}

/// Mesh shadings (PDF 32000-1 §8.7.4.5.5 – §8.7.4.5.8) in `space`: a curved Coons patch that
/// folds over itself, filled through a star; free-form triangles with a function (t), at
/// alpha 0.8 with a blend mode; a tensor patch filling the page under a clip.
dl::DisplayList meshScene(uint32_t space, uint32_t components) {
    dl::DisplayListBuilder b({0, 0, 64, 64});
    auto corner = [&](int i) {
        std::vector<float> c(components);
        for (uint32_t k = 0; k < components; ++k)
            c[k] = float((i * 3 + int(k) * 5) % 7) / 6.0f;
        return c;
    };
    auto mesh = [&](dl::ShadingKind kind, std::vector<dl::Point> points, std::vector<float> colors,
                    float alpha, dl::BlendMode blend, uint32_t function = dl::kNone) {
        dl::Shading s;
        s.kind = kind;
        s.space = space;
        s.meshPoints = std::move(points);
        s.meshColors = std::move(colors);
        s.function = function;
        dl::Paint paint;
        paint.kind = dl::PaintKind::kShading;
        paint.alpha = alpha;
        paint.blend = blend;
        paint.shading = b.addShading(std::move(s));
        return b.addPaint(paint);
    };
    std::vector<float> corners;
    for (int i = 0; i < 4; ++i)
        for (float v : corner(i))
            corners.push_back(v);
    // p00 p01 p02 p03 p13 p23 p33 p32 p31 p30 p20 p10: a bulging, folded patch.
    const std::vector<dl::Point> coons = {{4, 4},   {10, 30}, {2, 50},  {8, 60}, {30, 70}, {44, 40},
                                          {58, 58}, {62, 36}, {40, 20}, {60, 6}, {40, 12}, {20, 2}};
    b.fillPath(b.addPath(star(32, 32, 30)), 0, dl::FillRule::kNonZero,
               mesh(dl::ShadingKind::kCoonsPatch, coons, corners, 1.0f, dl::BlendMode::kNormal));
    dl::SampledFunction f;
    f.inputs = 1;
    f.outputs = components;
    f.domain = {0, 1};
    f.size = {2};
    for (int i : {1, 2})
        for (float v : corner(i))
            f.samples.push_back(v);
    const uint32_t function = b.addFunction(std::move(f));
    dl::PathBuilder box;
    box.rect(30, 2, 32, 30);
    b.fillPath(b.addPath(box), 0, dl::FillRule::kNonZero,
               mesh(dl::ShadingKind::kFreeFormTriangles,
                    {{32, 4}, {62, 10}, {40, 30}, {62, 10}, {40, 30}, {60, 30}},
                    {0, 1, 0.3f, 1, 0.3f, 0.6f}, 0.8f, dl::BlendMode::kMultiply, function));
    dl::PathBuilder clip;
    clip.ellipse(20, 48, 16, 12);
    b.pushClipPath(b.addPath(clip), 0, dl::FillRule::kNonZero);
    std::vector<dl::Point> tensor = {{0, 34},  {0, 44},  {0, 54},  {0, 64},  {10, 64}, {20, 64},
                                     {30, 64}, {30, 54}, {30, 44}, {30, 34}, {20, 34}, {10, 34},
                                     {14, 40}, {8, 58},  {18, 50}, {22, 38}};
    std::vector<float> tensorCorners;
    for (int i = 2; i < 6; ++i)
        for (float v : corner(i))
            tensorCorners.push_back(v);
    b.fillShading(
        mesh(dl::ShadingKind::kTensorPatch, tensor, tensorCorners, 1.0f, dl::BlendMode::kNormal));
    b.popClip();
    return finish(b);
}

TEST_F(GpuTest, MeshShadingsMatchTheCpu) {
    // RGB meshes into RGB output and CMYK meshes into CMYK: conversions the vertex colors can
    // take before they are interpolated.
    for (auto format : {render::PixelFormat::kRgba8Premultiplied, render::PixelFormat::kNChannel8,
                        render::PixelFormat::kNChannel16}) {
        const bool nchannel = render::isNChannel(format);
        Frame f;
        f.format = format;
        const GpuCpuDiff d =
            compare(meshScene(nchannel ? dl::kDeviceCMYK : dl::kDeviceRGB, nchannel ? 4 : 3), f);
        EXPECT_TRUE(d.passes(kAllowedDelta, kBudget)) << int(format) << ": " << d.describe();
    }
    // An RGB mesh into CMYK goes through the ICC profile, which is not affine over its colors:
    // the CPU converts per pixel, the GPU says so by name.
    Frame f;
    f.format = render::PixelFormat::kNChannel8;
    std::vector<uint8_t> pixels;
    const Status s = renderInto(*sGpu, meshScene(dl::kDeviceRGB, 3), f, pixels);
    EXPECT_EQ(s.code(), ErrorCode::kUnsupported) << s.toString();
    EXPECT_NE(s.message().find("mesh"), std::string::npos) << s.toString();
}

TEST_F(GpuTest, AMeshIsShadedAsTheCpuShadesItAtEveryPixel) {
    // A patch larger than the page, then triangles with a function over half of it: no mesh
    // boundary inside the page but one straight edge, so every pixel is compared (no edge
    // probes) — smooth color is not hidden as edges. Direct colors and the table, RGB and CMYK.
    for (auto format :
         {render::PixelFormat::kRgba8Premultiplied, render::PixelFormat::kNChannel8}) {
        const bool nchannel = render::isNChannel(format);
        dl::DisplayListBuilder b({0, 0, 64, 64});
        const uint32_t n = nchannel ? 4 : 3;
        dl::Shading patch;
        patch.kind = dl::ShadingKind::kCoonsPatch;
        patch.space = nchannel ? dl::kDeviceCMYK : dl::kDeviceRGB;
        patch.meshPoints = {{-8, -8}, {-2, 20}, {-12, 50}, {-8, 72}, {20, 80}, {44, 66},
                            {72, 72}, {80, 40}, {66, 20},  {72, -8}, {40, -2}, {20, -14}};
        for (int i = 0; i < 4; ++i)
            for (uint32_t k = 0; k < n; ++k)
                patch.meshColors.push_back(float((i * 3 + int(k) * 5) % 7) / 6.0f);
        dl::Paint paint;
        paint.kind = dl::PaintKind::kShading;
        paint.shading = b.addShading(std::move(patch));
        b.fillShading(b.addPaint(paint));
        dl::SampledFunction f;
        f.inputs = 1;
        f.outputs = n;
        f.domain = {0, 1};
        f.size = {2};
        for (uint32_t k = 0; k < 2 * n; ++k)
            f.samples.push_back(float(k % 3) / 2.0f);
        dl::Shading triangles;
        triangles.kind = dl::ShadingKind::kFreeFormTriangles;
        triangles.space = nchannel ? dl::kDeviceCMYK : dl::kDeviceRGB;
        triangles.function = b.addFunction(std::move(f));
        triangles.meshPoints = {{32, -20}, {90, -20}, {32, 90}, {90, -20}, {32, 90}, {90, 90}};
        triangles.meshColors = {0, 0.3f, 0.6f, 0.3f, 0.6f, 1};
        dl::Paint ramp;
        ramp.kind = dl::PaintKind::kShading;
        ramp.shading = b.addShading(std::move(triangles));
        b.fillShading(b.addPaint(ramp));
        const dl::DisplayList list = finish(b);
        Frame frame;
        frame.format = format;
        std::vector<uint8_t> gpu, cpu;
        ASSERT_TRUE(renderInto(*sGpu, list, frame, gpu).isOk());
        ASSERT_TRUE(renderInto(*sCpu, list, frame, cpu).isOk());
        const GpuCpuDiff d = compareGpuCpu(gpu.data(), cpu.data(), {}, frame.width, frame.height,
                                           frame.channels(), 1, kAllowedDelta);
        // The triangles' edge at x = 32 and rounding at cell borders.
        EXPECT_TRUE(d.passes(kAllowedDelta, 0.03)) << int(format) << ": " << d.describe();
    }
}

/// Groups inside knockout groups (PDF 32000-1 §11.4.6): each knocks out by its shape. An
/// isolated knockout group holds an opacity group of two overlapping rectangles, a non-isolated
/// group whose element blends (the hard case: its backdrop is the knockout group's initial
/// one), and a group two levels down; a non-isolated knockout group holds a masked group with a
/// blend mode.
dl::DisplayList knockoutNestingScene(bool nchannel) {
    dl::DisplayListBuilder b({0, 0, 64, 64});
    auto color = [&](int i, float alpha, dl::BlendMode m = dl::BlendMode::kNormal) {
        return groupColor(b, nchannel, i, alpha, m);
    };
    auto rect = [&](float x, float y, float w, float h, uint32_t paint) {
        fillRect(b, x, y, w, h, paint);
    };
    for (int i = 0; i < 4; ++i)
        rect(0, 16.0f * float(i), 64, 16, color(i, i == 1 ? 0.6f : 1.0f));
    dl::Group knockout;
    knockout.knockout = true;
    knockout.isolated = true;
    b.beginGroup(b.addGroup(knockout));
    rect(2, 2, 30, 20, color(5, 0.8f));
    dl::Group opacity;
    opacity.opacity = 0.6f;
    b.beginGroup(b.addGroup(opacity));
    rect(10, 6, 16, 16, color(6, 1.0f));
    rect(18, 12, 16, 16, color(7, 0.7f));
    b.endGroup();
    dl::Group nonIsolated;
    nonIsolated.opacity = 0.9f;
    b.beginGroup(b.addGroup(nonIsolated));
    b.fillPath(b.addPath(star(24, 34, 12)), 0, dl::FillRule::kNonZero,
               color(8, 0.9f, dl::BlendMode::kMultiply));
    b.endGroup();
    dl::Group outer, inner;
    outer.opacity = 0.8f;
    inner.opacity = 0.7f;
    b.beginGroup(b.addGroup(outer));
    b.beginGroup(b.addGroup(inner));
    rect(4, 20, 14, 14, color(9, 1.0f));
    b.endGroup();
    rect(8, 26, 14, 10, color(10, 0.5f));
    b.endGroup();
    b.endGroup();
    knockout.isolated = false;
    b.beginGroup(b.addGroup(knockout));
    rect(36, 34, 24, 24, color(11, 0.6f, dl::BlendMode::kScreen));
    dl::Group masked;
    masked.softMask =
        discMask(b, dl::SoftMaskKind::kAlpha, dl::kDeviceGray, 48, 46, 12, 10, 0, 0.9f);
    masked.blend = dl::BlendMode::kDifference;
    b.beginGroup(b.addGroup(masked));
    rect(40, 38, 22, 20, color(12, 0.8f));
    b.endGroup();
    b.endGroup();
    return finish(b);
}

TEST_F(GpuTest, GroupsInsideKnockoutGroupsMatchTheCpu) {
    expectEveryFormatMatches(knockoutNestingScene);
}

} // namespace
} // namespace tessera::testing
