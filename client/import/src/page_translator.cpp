#include "page_translator.h"

#include <algorithm>
#include <cmath>
#include <new>

namespace tessera::import {
namespace {

dl::Affine toAffine(fz_matrix m) { return {m.a, m.b, m.c, m.d, m.e, m.f}; }

bool finiteRect(const fz_rect& r) {
    return std::isfinite(r.x0) && std::isfinite(r.y0) && std::isfinite(r.x1) && std::isfinite(r.y1);
}

/// MuPDF's "infinite" rectangles are finite floats near ±2^31; anything that large is no bound.
bool isBound(const fz_rect& r) {
    constexpr float kHuge = 1e9f;
    return finiteRect(r) && !fz_is_infinite_rect(r) && !fz_is_empty_rect(r) &&
           std::fabs(r.x0) < kHuge && std::fabs(r.y0) < kHuge && std::fabs(r.x1) < kHuge &&
           std::fabs(r.y1) < kHuge;
}

float unitClamp(float v) { return std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 1.0f; }

/// fz blend modes are numbered like PDF 32000-1 Tables 136 and 137, as dl::BlendMode is.
dl::BlendMode toBlend(int blendmode) {
    const int mode = blendmode & FZ_BLEND_MODEMASK;
    return mode < dl::kBlendModeCount ? static_cast<dl::BlendMode>(mode) : dl::BlendMode::kNormal;
}

} // namespace

PageTranslator::PageTranslator(const dl::Limits& limits, bool svgSource)
    : mLimits(limits), mSvgSource(svgSource) {
    // The page group is treated as isolated and its result composited onto the medium
    // (PDF 32000-1:2008 §11.4.7, "ordinarily"), as PDFium and MuPDF render pages; an SVG
    // canvas starts transparent with an isolated root (CSS Compositing and Blending §3.3).
    // So neither asks for DisplayListData::paperBackdrop (blending with the paper itself).
}

PageTranslator::~PageTranslator() = default;

void PageTranslator::begin(fz_context* ctx, fz_device* device, fz_cookie* cookie,
                           fz_rect page) noexcept {
    mCtx = ctx;
    mDevice = device;
    mCookie = cookie;
    mPage = finiteRect(page) ? dl::Rect{page.x0, page.y0, page.x1, page.y1} : dl::Rect{};
    try {
        mBuilder.data().page = mPage;
        mColors = std::make_unique<ColorMapper>(ctx, mBuilder, mWarnings, mLimits);
        mImages = std::make_unique<ImageConverter>(ctx, *mColors, mWarnings, mLimits);
        mShadings = std::make_unique<ShadingConverter>(ctx, *mColors, mBuilder, mWarnings, mLimits);
    } catch (...) {
        fail(Status(ErrorCode::kOutOfMemory, "out of memory starting the page"));
    }
}

uint64_t PageTranslator::maxJpxPixels() const noexcept {
    constexpr uint64_t kSide = ImageConverter::kMaxImportDimension;
    return std::min<uint64_t>(mLimits.maxImagePixels, kSide * kSide);
}

IccSpaceSink PageTranslator::iccSpaceSink() noexcept {
    IccSpaceSink sink;
    sink.arg = this;
    sink.installed = [](void* arg, fz_colorspace* cs, const unsigned char* profile, size_t size) {
        auto* self = static_cast<PageTranslator*>(arg);
        if (self->mFailed || !self->mColors) return;
        try {
            self->mColors->addIccSpace(cs, {profile, size});
        } catch (...) {
            self->fail(Status(ErrorCode::kOutOfMemory, "out of memory keeping an ICC profile"));
        }
    };
    sink.outputIntent = [](void* arg, const unsigned char* profile, size_t size, int n) {
        auto* self = static_cast<PageTranslator*>(arg);
        if (self->mFailed || !self->mColors) return;
        try {
            self->mColors->setOutputIntent({profile, size}, static_cast<uint32_t>(n));
        } catch (...) {
            self->fail(Status(ErrorCode::kOutOfMemory, "out of memory keeping an ICC profile"));
        }
    };
    sink.skipped = [](void* arg, const char* construct) {
        auto* self = static_cast<PageTranslator*>(arg);
        try {
            self->mWarnings.add(construct);
        } catch (...) {
            self->fail(Status(ErrorCode::kOutOfMemory, "out of memory counting a warning"));
        }
    };
    return sink;
}

void PageTranslator::fail(Status status) noexcept {
    if (mFailed) return;
    mFailed = true;
    mFailure = std::move(status);
    if (mCookie) mCookie->abort = 1; // MuPDF's interpreters poll this and stop
}

void PageTranslator::releaseMupdf() noexcept {
    if (!mCtx) return;
    if (mColors) mColors->release();
    for (const auto& [key, id] : mImageIds)
        fz_drop_image(mCtx, key.first);
    for (const auto& [shade, id] : mShadingIds)
        fz_drop_shade(mCtx, shade);
    mImageIds.clear();
    mShadingIds.clear();
    mDevice = nullptr;
    mCookie = nullptr;
}

Result<ImportResult> PageTranslator::finish(uint32_t pageCount) {
    if (mFailed) return mFailure;
    if (!mStack.empty()) mWarnings.add("container left open", static_cast<uint32_t>(mStack.size()));
    while (!mStack.empty())
        closeTop();
    auto built = mBuilder.build(mLimits);
    if (!built) return built.status();
    return ImportResult{std::move(built).value(), mWarnings.sorted(), pageCount};
}

// ---------------------------------------------------------------------------------------------
// Emission helpers

uint32_t PageTranslator::transformId(fz_matrix ctm) {
    return mBuilder.addTransform(toAffine(ctm).then(space()));
}

uint32_t PageTranslator::addPath(const dl::PathBuilder& path) {
    mVerbs += path.verbs().size();
    mPoints += path.points().size();
    if (mVerbs > mLimits.maxVerbs || mPoints > mLimits.maxPoints)
        fail(Status(ErrorCode::kLimitExceeded,
                    "maxVerbs/maxPoints exceeded while importing: " + std::to_string(mVerbs) +
                        " verbs, " + std::to_string(mPoints) + " points"));
    return mBuilder.addPath(path);
}

void PageTranslator::noteCommand() {
    if (++mCommands > mLimits.maxCommands)
        fail(Status(ErrorCode::kLimitExceeded, "maxCommands (" +
                                                   std::to_string(mLimits.maxCommands) +
                                                   ") exceeded while importing"));
}

dl::Rect PageTranslator::pageRectOf(fz_rect r) const {
    if (!isBound(r)) return {};
    const dl::Rect mapped = space().mapRect({r.x0, r.y0, r.x1, r.y1});
    return mapped.isEmpty() ? dl::Rect{} : mapped;
}

void PageTranslator::noteColorParams(fz_color_params params) {
    // MuPDF passes the op (fills) or OP (strokes) of the call's gstate, and OPM.
    mOverprint = params.op != 0;
    mOverprintMode = params.opm != 0 ? 1 : 0;
}

void PageTranslator::push(Container c) { mStack.push_back(std::move(c)); }

void PageTranslator::closeTop() {
    const Container c = mStack.back();
    mStack.pop_back();
    switch (c.kind) {
    case ContainerKind::kClip:
        mBuilder.popClip();
        noteCommand();
        break;
    case ContainerKind::kSoftClip:
    case ContainerKind::kMaskedGroup:
    case ContainerKind::kGroup:
        mBuilder.endGroup();
        noteCommand();
        break;
    case ContainerKind::kMaskContent: mBuilder.endSubList(); break; // a mask never applied
    case ContainerKind::kTile:
        mBuilder.endSubList(); // a cell never filled
        mSpaces.pop_back();
        break;
    case ContainerKind::kIgnoredClip:
    case ContainerKind::kPendingSoftClip: // nothing drawn under it: nothing to mask
    case ContainerKind::kUsedSoftClip: break;
    }
}

bool PageTranslator::closeUntil(ContainerKind kind, const char* unbalancedWarning) {
    const auto it = std::find_if(mStack.rbegin(), mStack.rend(),
                                 [&](const Container& c) { return c.kind == kind; });
    if (it == mStack.rend()) {
        mWarnings.add(unbalancedWarning);
        return false;
    }
    while (mStack.back().kind != kind)
        closeTop();
    return true;
}

// ---------------------------------------------------------------------------------------------
// Paths and clips

void PageTranslator::fillPath(const fz_path* path, bool evenOdd, fz_matrix ctm, fz_colorspace* cs,
                              const float* color, float alpha, fz_color_params params) {
    settleSoftClip();
    dl::PathBuilder pb;
    if (!PathConverter(pb).append(mCtx, path)) throw std::bad_alloc();
    if (pb.isEmpty()) return;
    noteColorParams(params);
    const uint32_t paint = solidPaint(cs, color, alpha);
    mBuilder.fillPath(addPath(pb), transformId(ctm),
                      evenOdd ? dl::FillRule::kEvenOdd : dl::FillRule::kNonZero, paint);
    noteCommand();
}

void PageTranslator::strokePath(const fz_path* path, const fz_stroke_state* stroke, fz_matrix ctm,
                                fz_colorspace* cs, const float* color, float alpha,
                                fz_color_params params) {
    settleSoftClip();
    if (mSvgSource && stroke && stroke->linewidth == 0) return; // see mSvgSource
    dl::PathBuilder pb;
    if (!PathConverter(pb).append(mCtx, path)) throw std::bad_alloc();
    if (pb.isEmpty()) return;
    noteColorParams(params);
    const uint32_t strokeStyle = strokeId(stroke);
    const uint32_t paint = solidPaint(cs, color, alpha);
    mBuilder.strokePath(addPath(pb), transformId(ctm), strokeStyle, paint);
    noteCommand();
}

void PageTranslator::clipPath(const fz_path* path, bool evenOdd, fz_matrix ctm) {
    settleSoftClip();
    // An empty path clips everything away, which is what PDF's `W n` on nothing means.
    dl::PathBuilder pb;
    if (!PathConverter(pb).append(mCtx, path)) throw std::bad_alloc();
    mBuilder.pushClipPath(addPath(pb), transformId(ctm),
                          evenOdd ? dl::FillRule::kEvenOdd : dl::FillRule::kNonZero);
    noteCommand();
    push({ContainerKind::kClip});
}

void PageTranslator::clipStrokePath(const fz_path* path, const fz_stroke_state* stroke,
                                    fz_matrix ctm) {
    settleSoftClip();
    dl::PathBuilder pb;
    if (!PathConverter(pb).append(mCtx, path)) throw std::bad_alloc();
    const uint32_t strokeStyle = strokeId(stroke);
    mBuilder.pushClipStroke(addPath(pb), transformId(ctm), strokeStyle);
    noteCommand();
    push({ContainerKind::kClip});
}

void PageTranslator::popClip() {
    if (mStack.empty()) {
        mWarnings.add("unbalanced pop_clip");
        return;
    }
    switch (mStack.back().kind) {
    case ContainerKind::kClip:
    case ContainerKind::kIgnoredClip:
    case ContainerKind::kSoftClip:
    case ContainerKind::kPendingSoftClip:
    case ContainerKind::kUsedSoftClip:
    case ContainerKind::kMaskedGroup: closeTop(); return;
    case ContainerKind::kMaskContent:
    case ContainerKind::kGroup:
    case ContainerKind::kTile: mWarnings.add("unbalanced pop_clip"); return;
    }
}

// ---------------------------------------------------------------------------------------------
// Groups and soft masks (PDF 32000-1 §11.4, §11.6.5)

void PageTranslator::beginGroup(fz_rect area, fz_colorspace* cs, bool isolated, bool knockout,
                                int blendmode, float alpha) {
    settleSoftClip();
    dl::Group g;
    g.isolated = isolated;
    g.knockout = knockout;
    g.blend = toBlend(blendmode);
    g.opacity = unitClamp(alpha);
    g.colorSpace = mColors->blendSpace(cs);
    g.bounds = pageRectOf(area);
    mBuilder.beginGroup(mBuilder.addGroup(g));
    noteCommand();
    push({ContainerKind::kGroup});
}

void PageTranslator::endGroup() {
    if (!closeUntil(ContainerKind::kGroup, "unbalanced end_group")) return;
    closeTop();
}

void PageTranslator::beginMask(fz_rect, bool luminosity, fz_colorspace* cs, const float* backdrop) {
    settleSoftClip();
    Container c{ContainerKind::kMaskContent};
    c.luminosity = luminosity;
    if (luminosity && cs && backdrop) {
        c.backdrop = mColors->resolve(cs, backdrop);
        c.hasBackdrop = true;
    }
    c.subList = mBuilder.beginSubList();
    push(c);
}

void PageTranslator::endMask() {
    if (!closeUntil(ContainerKind::kMaskContent, "unbalanced end_mask")) return;
    Container& c = mStack.back();
    mBuilder.endSubList();
    dl::SoftMask mask;
    mask.kind = c.luminosity ? dl::SoftMaskKind::kLuminosity : dl::SoftMaskKind::kAlpha;
    mask.content = c.subList;
    if (c.hasBackdrop) {
        mask.backdropSpace = c.backdrop.space;
        mask.backdrop.assign(c.backdrop.values.begin(),
                             c.backdrop.values.begin() + c.backdrop.components);
    }
    // MuPDF's device interface carries no transfer function (1.21's end_mask has none).
    // In MuPDF the mask applies to everything up to the matching pop_clip; its draw device
    // composites that content over a copy of the backdrop and blends the result in through
    // the mask, which is a non-isolated, non-knockout Normal group with the soft mask.
    dl::Group g;
    g.softMask = mBuilder.addSoftMask(std::move(mask));
    c.kind = ContainerKind::kMaskedGroup;
    mBuilder.beginGroup(mBuilder.addGroup(g));
    noteCommand();
}

// ---------------------------------------------------------------------------------------------
// Tiling patterns (PDF 32000-1 §8.7.3)

void PageTranslator::beginTile(fz_rect area, fz_rect view, float xStep, float yStep,
                               fz_matrix ctm) {
    settleSoftClip();
    // MuPDF runs the cell once, in page space, between begin_tile and end_tile, and expects the
    // device to repeat it over `area` (pattern space; the shape is already a clip).
    Container c{ContainerKind::kTile};
    c.tile = {area, view, xStep, yStep, ctm, false};
    const dl::Affine m = toAffine(ctm);
    c.tile.invertible = m.isFinite() && std::isfinite(m.determinant()) && m.determinant() != 0;
    c.subList = mBuilder.beginSubList();
    mSpaces.push_back(c.tile.invertible ? m.inverse() : dl::Affine::identity());
    push(c);
}

void PageTranslator::endTile() {
    if (!closeUntil(ContainerKind::kTile, "unbalanced end_tile")) return;
    const TileState t = mStack.back().tile;
    const uint32_t cell = mStack.back().subList;
    mStack.pop_back();
    mBuilder.endSubList();
    mSpaces.pop_back();
    const float xStep = std::fabs(t.xStep), yStep = std::fabs(t.yStep);
    if (!t.invertible || !isBound(t.view) || !std::isfinite(xStep) || !std::isfinite(yStep) ||
        xStep == 0 || yStep == 0) {
        mWarnings.add("degenerate tiling pattern");
        return;
    }
    dl::TilingPattern p;
    p.cell = cell;
    p.bbox = {t.view.x0, t.view.y0, t.view.x1, t.view.y1};
    p.xStep = xStep;
    p.yStep = yStep;
    p.matrix = toAffine(t.ctm).then(space());
    // Fill the area to repeat over; an unbounded area is cut to the page, in cell space.
    dl::Rect area = {t.area.x0, t.area.y0, t.area.x1, t.area.y1};
    if (!isBound(t.area)) area = toAffine(t.ctm).inverse().mapRect(mPage);
    if (area.isEmpty()) return;
    dl::Paint paint;
    paint.kind = dl::PaintKind::kPattern;
    paint.pattern = mBuilder.addPattern(p);
    dl::PathBuilder rect;
    rect.rect(area.x0, area.y0, area.width(), area.height());
    mBuilder.fillPath(addPath(rect), mBuilder.addTransform(p.matrix), dl::FillRule::kNonZero,
                      mBuilder.addPaint(paint));
    noteCommand();
}

} // namespace tessera::import
