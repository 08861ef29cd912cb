#include "tessera/scene/prepared_scene.h"

#include "tessera/render/color_convert.h"
#include "tessera/render/color_manager.h"
#include "tessera/render/composite_n.h"
#include "tessera/render/stroke.h"
#include "tessera/scene/thread_pool.h"
#include "tessera/scene/working_pixel.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>

namespace tessera::scene {
namespace {

/// A stencil mask painted with a shading or a tiling pattern (PDF 32000-1 §8.9.6.2: the mask
/// paints the current fill color, which may be a pattern): the paint's pixels, each scaled by
/// the mask's coverage there. The mask is an ImagePaint of an opaque color (every sample at its
/// maximum in every working format), so its alpha is the coverage.
class MaskedRowSource final : public RowSource {
  public:
    MaskedRowSource(std::unique_ptr<ImagePaint> mask, const RowSource& paint, uint32_t pixelBytes,
                    bool wide)
        : mMask(std::move(mask)), mPaint(paint), mPixelBytes(pixelBytes), mWide(wide) {}

    void shadeRow(float x, float y, uint32_t count, uint8_t* out) const override {
        mPaint.shadeRow(x, y, count, out);
        thread_local std::vector<uint8_t> coverage;
        coverage.resize(size_t(count) * mPixelBytes);
        mMask->shadeRow(x, y, count, coverage.data());
        if (mWide)
            scale<uint16_t>(out, coverage.data(), count);
        else
            scale<uint8_t>(out, coverage.data(), count);
    }
    uint64_t bytes() const override { return sizeof(*this) + mMask->bytes(); }

  private:
    template <typename T> void scale(uint8_t* out, const uint8_t* coverage, uint32_t count) const {
        using S = render::SampleTraits<T>;
        const uint32_t samples = mPixelBytes / sizeof(T);
        for (uint32_t i = 0; i < count; ++i) {
            T alpha;
            std::memcpy(&alpha, coverage + (size_t(i) + 1) * mPixelBytes - sizeof(T), sizeof(T));
            if (alpha == T(S::kMax)) continue;
            T* p = reinterpret_cast<T*>(out + size_t(i) * mPixelBytes);
            for (uint32_t c = 0; c < samples; ++c)
                p[c] = T(S::mul(p[c], alpha));
        }
    }

    std::unique_ptr<ImagePaint> mMask;
    const RowSource& mPaint;
    uint32_t mPixelBytes;
    bool mWide;
};

Status unsupported(uint32_t index, const dl::Command& c, const std::string& what,
                   render::BackendKind kind) {
    const char* backends =
        kind == render::BackendKind::kGpu ? "the gpu backend" : "the cpu or gpu backend";
    return {ErrorCode::kUnsupported, "command " + std::to_string(index) + " (" +
                                         dl::commandTagName(c.tag) + "): " + what +
                                         " is not drawn by " + backends + " yet"};
}

Status checkPaint(const dl::DisplayList& list, uint32_t index, const dl::Command& c,
                  render::BackendKind backend, bool drawsPatterns) {
    const dl::Paint& p = list.paint(c.paint);
    if (p.kind == dl::PaintKind::kPattern && !drawsPatterns)
        return unsupported(index, c, "tiling pattern paint", backend);
    return Status::ok();
}

/// Types 4–7: drawn from a MeshPaint (the others from a ShadingPaint).
bool isMesh(dl::ShadingKind kind) { return kind >= dl::ShadingKind::kFreeFormTriangles; }

uint64_t nextSerial() {
    static std::atomic<uint64_t> serial{0};
    return ++serial;
}

dl::Rect boundsOf(const render::FlatPath& path) {
    dl::Rect r = dl::Rect::empty();
    for (const dl::Point& p : path.points)
        r.include(p);
    return r;
}

} // namespace

std::bitset<dl::kCommandTagCount> drawnCommands() {
    std::bitset<dl::kCommandTagCount> tags;
    using dl::CommandTag;
    for (CommandTag t : {CommandTag::kFillPath, CommandTag::kStrokePath, CommandTag::kPushClipPath,
                         CommandTag::kPushClipStroke, CommandTag::kPopClip, CommandTag::kBeginGroup,
                         CommandTag::kEndGroup, CommandTag::kFillShading, CommandTag::kDrawImage,
                         CommandTag::kDrawImageMask})
        tags.set(size_t(t));
    return tags;
}

Status checkSupported(const dl::DisplayList& list, render::BackendKind backend,
                      bool drawsPatterns) {
    const auto commands = list.commands();
    for (uint32_t index = 0; index < commands.size(); ++index) {
        const dl::Command& c = commands[index];
        switch (c.tag) {
        case dl::CommandTag::kFillPath:
        case dl::CommandTag::kStrokePath:
            TESSERA_RETURN_IF_ERROR(checkPaint(list, index, c, backend, drawsPatterns));
            break;
        case dl::CommandTag::kPushClipPath:
        case dl::CommandTag::kPushClipStroke:
        case dl::CommandTag::kPopClip:
        case dl::CommandTag::kBeginGroup:
        case dl::CommandTag::kEndGroup: break;
        case dl::CommandTag::kDrawImage:
            if (c.paint != dl::kNone)
                TESSERA_RETURN_IF_ERROR(checkPaint(list, index, c, backend, drawsPatterns));
            break;
        case dl::CommandTag::kDrawImageMask:
            TESSERA_RETURN_IF_ERROR(checkPaint(list, index, c, backend, drawsPatterns));
            if (list.paint(c.paint).kind != dl::PaintKind::kSolid &&
                backend == render::BackendKind::kGpu)
                return unsupported(index, c, "an image mask painted with a shading or pattern",
                                   backend);
            break;
        case dl::CommandTag::kFillShading:
            TESSERA_RETURN_IF_ERROR(checkPaint(list, index, c, backend, drawsPatterns));
            break;
        }
    }
    return Status::ok();
}

SceneGeometry::SceneGeometry(const dl::DisplayList& list, const render::RenderOptions& options,
                             const render::PixelLayout& layout)
    : mList(list), mTransform(options.pageToDevice), mTolerance(options.flatteningTolerance),
      mLayout(layout), mProfile(options.outputProfile), mDisplaySpace(options.displaySpace),
      mPixelBytes(uint32_t(
          render::RenderTarget{layout.format, 0, 0, 0, nullptr, layout.spots}.bytesPerPixel())),
      mSerial(nextSerial()) {}

bool SceneGeometry::matches(const dl::DisplayList& list, const render::RenderOptions& options,
                            const render::PixelLayout& layout) const {
    return &mList.data() == &list.data() && mTolerance == options.flatteningTolerance &&
           mTransform == options.pageToDevice &&
           render::sameOutputProfile(mProfile, options.outputProfile) &&
           mDisplaySpace == options.displaySpace && mLayout == layout;
}

uint64_t SceneGeometry::bytes() const {
    uint64_t n = sizeof(*this) + mCommands.capacity() * sizeof(PreparedCommand) +
                 mSource.capacity() * sizeof(uint32_t) + mColors.capacity() +
                 (mSoftMaskOf.capacity() + mShadingOf.capacity() + mMeshOf.capacity() +
                  mPatternOf.capacity()) *
                     sizeof(uint32_t) +
                 mKeepInks.capacity() * sizeof(uint64_t) +
                 mSoftMasks.capacity() * sizeof(PreparedSoftMask);
    for (const PreparedCommand& c : mCommands)
        n += c.geometry.points.capacity() * sizeof(dl::Point) +
             c.geometry.contourEnds.capacity() * sizeof(uint32_t) +
             c.geometry.contourClosed.capacity();
    for (const PreparedSoftMask& m : mSoftMasks)
        n += m.backdrop.capacity() + m.transfer.capacity() * sizeof(float) +
             (m.rgbContent ? m.rgbContent->bytes() : 0);
    n += mRgbGroups.capacity() * sizeof(PreparedRgbGroup);
    for (const PreparedRgbGroup& g : mRgbGroups)
        n += g.content->bytes();
    for (const ShadingPaint& s : mShadings)
        n += s.bytes();
    const auto sources = [&n](const auto& all) {
        for (const auto& source : all)
            if (source) n += source->bytes();
    };
    sources(mMeshes);
    sources(mPatterns);
    sources(mImages);
    sources(mMaskedPaints);
    return n;
}

Status SceneGeometry::convertColors() {
    const dl::DisplayList& list = mList;
    render::OutputSpace output;
    output.process = render::isNChannel(mLayout.format) ? render::OutputSpace::Process::kCmyk
                                                        : render::OutputSpace::Process::kRgb;
    output.spots = mLayout.spots;
    output.cmykProfile = mProfile;
    auto created = render::ColorConverter::create(list, output);
    if (!created) return created.status();
    mConverter = std::move(created).value();
    const render::ColorConverter& colors = *mConverter;
    const uint32_t inks = output.inks();
    const auto& paints = list.data().paints;
    mColors.assign(paints.size() * mPixelBytes, 0);
    mFolded.clear();
    mShadingOf.assign(paints.size(), dl::kNone);
    mShadings.clear();
    mMeshOf.assign(paints.size(), dl::kNone);
    mMeshes.clear();
    // Only the paints the prepared commands use: a sub-scene (a cell, an RGB group or mask)
    // converts its own, and a mesh is costly to build.
    std::vector<bool> used(paints.size(), false);
    for (uint32_t source : mSource)
        if (const uint32_t id = list.commands()[source].paint; id != dl::kNone) used[id] = true;
    for (uint32_t i = 0; i < paints.size(); ++i) {
        const dl::Paint& paint = paints[i];
        if (!used[i]) continue;
        if (paint.kind == dl::PaintKind::kShading &&
            isMesh(list.data().shadings[paint.shading].kind)) {
            // A Separation/DeviceN of "None" colorants never marks: no mesh, nothing painted.
            if (!colors.marks(list.data().shadings[paint.shading].space)) continue;
            auto mesh =
                MeshPaint::build(list, paint, mTransform, colors, mLayout.format, mPixelBytes);
            if (!mesh) return mesh.status();
            mMeshOf[i] = uint32_t(mMeshes.size());
            mMeshes.push_back(std::move(mesh).value());
            continue;
        }
        if (paint.kind == dl::PaintKind::kShading) {
            auto shading =
                ShadingPaint::build(list, paint, mTransform, colors, mLayout.format, mPixelBytes);
            if (!shading) return shading.status();
            mShadingOf[i] = uint32_t(mShadings.size());
            mShadings.push_back(std::move(shading).value());
            continue;
        }
        // A Separation/DeviceN of "None" colorants never marks (PDF §8.6.6.4): transparent.
        // An uncolored pattern's color is the paint's (§8.7.3.3); a colored one has none.
        const bool uncolored =
            paint.kind == dl::PaintKind::kPattern && !list.data().patterns[paint.pattern].colored;
        if ((paint.kind != dl::PaintKind::kSolid && !uncolored) || !colors.marks(paint.space))
            continue;
        solidColor(i, 1.0f, mColors.data() + size_t(i) * mPixelBytes);
    }
    // Overprint: the channels each overprinting paint leaves alone (NChannel output only).
    mKeepInks.assign(paints.size(), 0);
    const uint64_t every = render::allInkChannels(inks);
    for (uint32_t i = 0; i < paints.size() && render::isNChannel(mLayout.format); ++i) {
        const dl::Paint& paint = paints[i];
        if (!paint.overprint) continue;
        uint64_t named = every;
        if (paint.kind == dl::PaintKind::kShading)
            named = colors.namedChannels(list.data().shadings[paint.shading].space, {}, false);
        else if (paint.kind == dl::PaintKind::kSolid ||
                 !list.data().patterns[paint.pattern].colored)
            named =
                colors.namedChannels(paint.space, list.components(paint), paint.overprintMode == 1);
        mKeepInks[i] = every & ~named;
    }
    // Tiling patterns: only those the prepared commands use (a cell's own list prepares the
    // patterns inside it; the validator rules out cycles).
    mPatternOf.assign(paints.size(), dl::kNone);
    mPatterns.clear();
    for (uint32_t source : mSource) {
        const uint32_t id = list.commands()[source].paint;
        if (id == dl::kNone || paints[id].kind != dl::PaintKind::kPattern ||
            mPatternOf[id] != dl::kNone || mPatternPainter == nullptr)
            continue;
        const dl::Paint& paint = paints[id];
        const bool uncolored = !list.data().patterns[paint.pattern].colored;
        if (uncolored && !colors.marks(paint.space)) continue;
        auto pattern =
            mPatternPainter->build(list, paint, mOptions, mLayout, uncolored ? color(id) : nullptr);
        if (!pattern) return pattern.status();
        mPatternOf[id] = uint32_t(mPatterns.size());
        mPatterns.push_back(std::move(pattern).value());
    }
    // One ImagePaint per image command, built with the geometry (in parallel).
    mImages.clear();
    for (uint32_t source : mSource) {
        const dl::CommandTag tag = list.commands()[source].tag;
        if (tag == dl::CommandTag::kDrawImage || tag == dl::CommandTag::kDrawImageMask)
            mImages.emplace_back();
    }
    mImageErrors.assign(mImages.size(), Status::ok());
    mMaskedPaints.clear();
    mMaskedPaints.resize(mImages.size());
    return Status::ok();
}

void SceneGeometry::solidColor(uint32_t paint, float opacity, uint8_t* out) const {
    const dl::Paint& p = mList.data().paints[paint];
    if (!mConverter->marks(p.space)) {
        std::memset(out, 0, mPixelBytes); // never marks (§8.6.6.4): transparent
        return;
    }
    float values[render::kMaxOutputInks];
    const uint32_t inks = mConverter->output().inks();
    mConverter->convert(p.space, mList.components(p), std::span<float>(values, inks));
    toWorkingPixel(values, inks, std::clamp(p.alpha, 0.0f, 1.0f) * opacity, mLayout.format, out);
}

void SceneGeometry::buildCommand(const render::RenderOptions& options, uint32_t index,
                                 render::Stroker& stroker) {
    const dl::DisplayList& list = mList;
    const dl::Command& c = list.commands()[mSource[index]];
    PreparedCommand& out = mCommands[index];
    out.tag = c.tag;
    out.rule = c.fillRule;
    out.elided = false;
    out.geometry.clear();
    out.geometryBounds = dl::Rect::empty();
    const bool isStroke =
        c.tag == dl::CommandTag::kStrokePath || c.tag == dl::CommandTag::kPushClipStroke;
    const bool isFill =
        c.tag == dl::CommandTag::kFillPath || c.tag == dl::CommandTag::kPushClipPath;
    out.blend = c.paint != dl::kNone ? list.paint(c.paint).blend : dl::BlendMode::kNormal;
    out.keepInks = c.paint != dl::kNone ? mKeepInks[c.paint] : 0;
    out.aliased = c.paint != dl::kNone && !list.paint(c.paint).antialias;
    if (c.tag == dl::CommandTag::kDrawImage && c.paint != dl::kNone && out.keepInks != 0) {
        // An image names the channels of its own space (OPM applies to paths and text only).
        const dl::Image& image = list.data().images[c.resource];
        out.keepInks = render::allInkChannels(mConverter->output().inks()) &
                       ~mConverter->namedChannels(image.space, {}, false);
    }
    out.nonIsolated = out.knockout = out.keepsShape = false;
    if (c.tag == dl::CommandTag::kBeginGroup) {
        const dl::Group& g = list.data().groups[c.resource];
        out.blend = g.blend;
        out.knockout = g.knockout;
        out.opacity = uint8_t(std::lround(std::clamp(g.opacity, 0.0f, 1.0f) * 255.0f));
        out.softMask = g.softMask == dl::kNone ? dl::kNone : mSoftMaskOf[g.softMask];
    }
    if (c.tag == dl::CommandTag::kDrawImage || c.tag == dl::CommandTag::kDrawImageMask) {
        buildImage(c, out);
        return;
    }
    if (c.tag == dl::CommandTag::kFillShading) {
        // `sh` paints the whole clip region (PDF §8.7.4.2): the output, cut to the shading's
        // BBox when it has one; enclosing clips narrow it like any fill.
        dl::Rect r{0, 0, float(options.width), float(options.height)};
        if (const ShadingPaint* s = shading(c.paint); s && !s->deviceBounds().isEmpty())
            r = r.intersect(s->deviceBounds());
        // A mesh paints only its triangles (empty bounds: nothing).
        if (c.paint != dl::kNone && mMeshOf[c.paint] != dl::kNone)
            r = r.intersect(mMeshes[mMeshOf[c.paint]]->deviceBounds());
        if (!r.isEmpty()) {
            out.geometry.points = {{r.x0, r.y0}, {r.x1, r.y0}, {r.x1, r.y1}, {r.x0, r.y1}};
            out.geometry.contourEnds = {4};
            out.geometry.contourClosed = {1};
            out.geometryBounds = r;
        }
        out.rule = dl::FillRule::kNonZero;
        out.paint = c.paint;
        return;
    }
    if (!isStroke && !isFill) return;
    const dl::PathRange& path = list.path(c.path);
    const dl::Affine m = list.transform(c.transform).then(options.pageToDevice);
    if (isFill) {
        render::flattenPath(list.verbs(path), list.points(path), m, options.flatteningTolerance,
                            out.geometry);
    } else {
        const dl::StrokeStyle& s = list.stroke(c.stroke);
        render::StrokeParams params;
        params.width = s.width;
        params.join = s.join;
        params.cap = s.cap;
        params.miterLimit = s.miterLimit;
        params.dashes = list.dashes(s);
        params.dashPhase = s.dashPhase;
        stroker.stroke(list.verbs(path), list.points(path), m, params, options.flatteningTolerance,
                       out.geometry);
        out.rule = dl::FillRule::kNonZero;
    }
    out.geometryBounds = boundsOf(out.geometry);
    out.paint = c.paint;
}

void SceneGeometry::buildImage(const dl::Command& c, PreparedCommand& out) {
    // The unit square through the command's transform (PDF §8.3.24): its outline gives the
    // coverage, the ImagePaint the colors.
    const dl::DisplayList& list = mList;
    const dl::Image& image = list.data().images[c.resource];
    const dl::Affine m = list.transform(c.transform).then(mTransform);
    out.rule = dl::FillRule::kNonZero;
    out.paint = c.paint;
    out.image = out.imageSlot;
    const bool mask = c.tag == dl::CommandTag::kDrawImageMask;
    const float alpha = mask || c.paint == dl::kNone ? 1.0f : list.paint(c.paint).alpha;
    // A mask painted with a shading or pattern takes its colors from that paint, and its
    // coverage from the mask drawn in an opaque color.
    const RowSource* painted = mask ? paintSource(c.paint) : nullptr;
    if (painted == nullptr &&
        (mask ? isTransparent(color(c.paint)) : !mConverter->marks(image.space))) {
        out.image = dl::kNone; // paints nothing: no geometry either
        return;
    }
    const std::vector<uint8_t> opaque(painted != nullptr ? mPixelBytes : 0, 0xFF);
    const uint8_t* maskColor = painted != nullptr ? opaque.data() : color(c.paint);
    auto paint = ImagePaint::build(list, image, m, alpha, mask ? maskColor : nullptr, *mConverter,
                                   mLayout.format, mPixelBytes);
    if (!paint) {
        mImageErrors[out.imageSlot] = paint.status();
        return;
    }
    if (painted != nullptr)
        mMaskedPaints[out.imageSlot] =
            std::make_unique<MaskedRowSource>(std::move(paint).value(), *painted, mPixelBytes,
                                              mLayout.format == render::PixelFormat::kNChannel16);
    else
        mImages[out.imageSlot] = std::move(paint).value();
    const dl::Point corners[4] = {m.apply({0, 0}), m.apply({1, 0}), m.apply({1, 1}),
                                  m.apply({0, 1})};
    out.geometry.points.assign(corners, corners + 4);
    out.geometry.contourEnds = {4};
    out.geometry.contourClosed = {1};
    out.geometryBounds = boundsOf(out.geometry);
}

bool SceneGeometry::isTransparent(const uint8_t* pixel) const {
    const uint32_t bytesPerSample = render::bytesPerChannel(mLayout.format);
    for (uint32_t b = 0; b < bytesPerSample; ++b)
        if (pixel[mPixelBytes - bytesPerSample + b] != 0) return false;
    return true;
}

Result<std::shared_ptr<const SceneGeometry>>
SceneGeometry::buildCell(const dl::DisplayList& list, uint32_t cell,
                         const render::RenderOptions& options, const render::PixelLayout& layout,
                         ThreadPool& pool, std::vector<std::unique_ptr<render::Stroker>>& strokers,
                         const PatternPainter& patterns) {
    return build(list, options, layout, pool, strokers, render::BackendKind::kCpu, &patterns,
                 &list.data().subLists[cell]);
}

Result<std::shared_ptr<const SceneGeometry>>
SceneGeometry::build(const dl::DisplayList& list, const render::RenderOptions& options,
                     const render::PixelLayout& layout, ThreadPool& pool,
                     std::vector<std::unique_ptr<render::Stroker>>& strokers,
                     render::BackendKind kind, const PatternPainter* patterns) {
    return build(list, options, layout, pool, strokers, kind, patterns, nullptr);
}

Result<std::shared_ptr<const SceneGeometry>>
SceneGeometry::build(const dl::DisplayList& list, const render::RenderOptions& options,
                     const render::PixelLayout& layout, ThreadPool& pool,
                     std::vector<std::unique_ptr<render::Stroker>>& strokers,
                     render::BackendKind kind, const PatternPainter* patterns,
                     const dl::SubList* root) {
    // A sub-scene's list was checked whole, sub-lists included, when its parent was built.
    if (root == nullptr) TESSERA_RETURN_IF_ERROR(checkSupported(list, kind, patterns != nullptr));
    std::shared_ptr<SceneGeometry> geometry(new SceneGeometry(list, options, layout));
    geometry->mKind = kind;
    geometry->mPatternPainter = patterns;
    geometry->mOptions = options;
    geometry->mOptions.cancel = nullptr;
    geometry->mOptions.prepared = nullptr;
    geometry->collectCommands(root);
    TESSERA_RETURN_IF_ERROR(geometry->convertColors());
    TESSERA_RETURN_IF_ERROR(geometry->prepareSoftMasks());
    if (!options.displaySpace.empty()) {
        if (render::isNChannel(layout.format))
            return Status(ErrorCode::kInvalidArgument,
                          "a display space applies to RGB output, not NChannel");
        auto display = render::DisplayTransform::create(options.displaySpace);
        if (!display) return display.status();
        if (!(*display)->isIdentity()) geometry->mDisplay = std::move(display).value();
    }
    const auto count = geometry->size();
    for (uint32_t i = 0, slot = 0; i < count; ++i) {
        const dl::CommandTag tag = list.commands()[geometry->mSource[i]].tag;
        geometry->mCommands[i].imageSlot = dl::kNone;
        if (tag == dl::CommandTag::kDrawImage || tag == dl::CommandTag::kDrawImageMask)
            geometry->mCommands[i].imageSlot = slot++;
    }
    while (strokers.size() < pool.threadCount())
        strokers.push_back(std::make_unique<render::Stroker>());
    constexpr uint32_t kChunk = 32;
    pool.parallelFor((count + kChunk - 1) / kChunk, options.threads,
                     [&](uint32_t chunk, uint32_t thread) {
                         const uint32_t end = std::min(count, (chunk + 1) * kChunk);
                         for (uint32_t i = chunk * kChunk; i < end; ++i)
                             geometry->buildCommand(options, i, *strokers[thread]);
                     });
    for (const Status& status : geometry->mImageErrors)
        TESSERA_RETURN_IF_ERROR(status);
    // A pattern cell is drawn on its own, as an isolated group (§11.6.7).
    const bool paper = list.data().paperBackdrop && root == nullptr;
    geometry->mPaperBackdrop = geometry->planGroups(0, geometry->mMainSize, !paper) && paper;
    for (const PreparedSoftMask& mask : geometry->mSoftMasks)
        (void)geometry->planGroups(mask.first, mask.count, true);
    geometry->countNesting();
    TESSERA_RETURN_IF_ERROR(geometry->prepareRgbMasks(pool, strokers));
    TESSERA_RETURN_IF_ERROR(geometry->prepareRgbGroups(pool, strokers));
    return std::shared_ptr<const SceneGeometry>(std::move(geometry));
}

Result<std::shared_ptr<const SceneGeometry>>
SceneGeometry::buildRgb(ThreadPool& pool, std::vector<std::unique_ptr<render::Stroker>>& strokers,
                        const dl::SubList& root) const {
    render::RenderOptions options = mOptions;
    options.displaySpace.clear();
    const render::PixelLayout rgb{render::PixelFormat::kRgba8Premultiplied, {}};
    return build(mList, options, rgb, pool, strokers, mKind, mPatternPainter, &root);
}

void SceneGeometry::backdropPixel(const dl::SoftMask& mask, uint8_t* out) const {
    // BC, default black (§11.6.5.2, Table 144), opaque, in the working form.
    const uint32_t inks = mConverter->output().inks();
    float values[render::kMaxOutputInks];
    const float black = 0.0f;
    if (mask.backdrop.empty())
        mConverter->convert(dl::kDeviceGray, std::span<const float>(&black, 1),
                            std::span<float>(values, inks));
    else
        mConverter->convert(mask.backdropSpace, mask.backdrop, std::span<float>(values, inks));
    toWorkingPixel(values, inks, 1.0f, mLayout.format, out);
}

Status SceneGeometry::prepareRgbMasks(ThreadPool& pool,
                                      std::vector<std::unique_ptr<render::Stroker>>& strokers) {
    if (!render::isNChannel(mLayout.format)) return Status::ok();
    const dl::DisplayListData& d = mList.data();
    size_t built = 0;
    for (uint32_t id = 0; id < d.softMasks.size(); ++id) {
        if (mSoftMaskOf[id] == dl::kNone) continue;
        const dl::SoftMask& in = d.softMasks[id];
        const dl::ColorSpace& space = d.colorSpaces[in.backdropSpace];
        const bool cmykGroup = space.components == 4 && (space.kind == dl::ColorSpaceKind::kCMYK ||
                                                         space.kind == dl::ColorSpaceKind::kICC);
        if (in.kind == dl::SoftMaskKind::kAlpha ||
            (in.kind == dl::SoftMaskKind::kLuminosity && cmykGroup))
            continue;
        if (built == kMaxRgbSubScenes) break; // the rest in the inks
        ++built;
        auto content = buildRgb(pool, strokers, d.subLists[in.content]);
        if (!content) return content.status();
        PreparedSoftMask& out = mSoftMasks[mSoftMaskOf[id]];
        (*content)->backdropPixel(in, out.rgbBackdrop.data());
        out.rgbContent = std::move(content).value();
    }
    return Status::ok();
}

bool SceneGeometry::needsInks(uint32_t first, uint32_t end) const {
    const dl::DisplayListData& d = mList.data();
    const bool spots = mConverter->output().inks() > 4;
    const uint64_t process = render::allInkChannels(4);
    auto names = [&](uint32_t space) {
        if (!spots) return false;
        const std::vector<float> zeros(d.colorSpaces[space].components, 0.0f);
        return (mConverter->namedChannels(space, zeros, false) & ~process) != 0;
    };
    for (uint32_t i = first; i < end; ++i) {
        const dl::Command& c = d.commands[i];
        if (c.tag == dl::CommandTag::kDrawImage && names(d.images[c.resource].space)) return true;
        if (c.paint == dl::kNone) continue;
        const dl::Paint& paint = d.paints[c.paint];
        if (paint.overprint || (spots && paint.kind == dl::PaintKind::kPattern)) return true;
        const uint32_t space =
            paint.kind == dl::PaintKind::kShading ? d.shadings[paint.shading].space : paint.space;
        if (names(space)) return true;
    }
    return false;
}

Status SceneGeometry::prepareRgbGroups(ThreadPool& pool,
                                       std::vector<std::unique_ptr<render::Stroker>>& strokers) {
    mRgbGroups.clear();
    if (!render::isNChannel(mLayout.format)) return Status::ok();
    const dl::DisplayListData& d = mList.data();
    for (uint32_t i = 0; i < mMainSize; ++i) {
        PreparedCommand& begin = mCommands[i];
        // A group in a knockout group keeps its shape, which only drawing its content in the
        // inks gives.
        if (begin.tag != dl::CommandTag::kBeginGroup || begin.elided || begin.nonIsolated ||
            begin.knockout || begin.keepsShape)
            continue;
        if (!blendsInRgb(d.groups[d.commands[mSource[i]].resource])) continue;
        // Each is a scene of its own (its paints' colors, its geometry): past the limit the
        // rest blend in the inks.
        if (mRgbGroups.size() == kMaxRgbSubScenes) break;
        uint32_t end = i + 1;
        for (uint32_t depth = 1; end < mMainSize; ++end) {
            const dl::CommandTag tag = mCommands[end].tag;
            depth += tag == dl::CommandTag::kBeginGroup ? 1 : 0;
            depth -= tag == dl::CommandTag::kEndGroup ? 1 : 0;
            if (depth == 0) break;
        }
        if (end >= mMainSize) continue; // the validator balances groups: not reached
        // §11.7.3 keeps spot colorants out of a process blending space: a group that paints
        // an output spot blends in the output's inks, where its spot plates keep their ink;
        // and overprint acts on the inks.
        if (needsInks(mSource[i] + 1, mSource[end])) continue;
        auto built = buildRgb(pool, strokers, {mSource[i] + 1, mSource[end] - mSource[i] - 1});
        if (!built) return built.status();
        begin.rgbGroup = uint32_t(mRgbGroups.size());
        mRgbGroups.push_back({end, std::move(built).value()});
        i = end; // the groups inside it are drawn in RGB with it
    }
    return Status::ok();
}

void SceneGeometry::surfaceFromRgba(const uint8_t* rgba, uint32_t count, uint8_t* out,
                                    RgbaConversion& scratch) const {
    const uint32_t inks = mConverter->output().inks();
    if (scratch.serial != mSerial || scratch.cache.size() + count > RgbaConversion::kMaxColors) {
        scratch.serial = mSerial;
        scratch.cache.clear();
        scratch.pixels.clear();
    }
    auto word = [&](uint32_t p) {
        uint32_t w;
        std::memcpy(&w, rgba + size_t(p) * 4, 4);
        return w;
    };
    // The colors not met before, converted together (one lcms2 transform per batch).
    scratch.pending.clear();
    scratch.rgb.clear();
    uint32_t previous = 0; // a word of alpha 0: no pixel met yet
    for (uint32_t p = 0; p < count; ++p) {
        const uint8_t* px = rgba + size_t(p) * 4;
        if (px[3] == 0 || word(p) == previous) continue; // runs of one color: one lookup
        previous = word(p);
        const auto [at, added] =
            scratch.cache.try_emplace(word(p), uint32_t(scratch.pixels.size() / mPixelBytes));
        if (!added) continue;
        scratch.pixels.resize(scratch.pixels.size() + mPixelBytes);
        scratch.pending.push_back(word(p));
        for (int c = 0; c < 3; ++c)
            scratch.rgb.push_back(std::min(1.0f, float(px[c]) / float(px[3])));
    }
    const size_t fresh = scratch.pending.size();
    scratch.inks.resize(fresh * inks);
    if (fresh > 0)
        mConverter->convertMany(dl::kDeviceRGB, scratch.rgb.data(), fresh, scratch.inks.data());
    for (size_t k = 0; k < fresh; ++k) {
        // Source form S = α·(1 − ink), then surface form Y = S + (1 − α) per ink.
        uint8_t* pixel =
            scratch.pixels.data() + size_t(scratch.cache[scratch.pending[k]]) * mPixelBytes;
        uint8_t bytes[4];
        std::memcpy(bytes, &scratch.pending[k], 4);
        const float alpha = float(bytes[3]) / 255.0f;
        toWorkingPixel(scratch.inks.data() + k * inks, inks, alpha, mLayout.format, pixel);
        sourceToSurface(pixel, inks, mLayout.format);
    }
    // Transparent: every ink sample all ones (no ink), alpha zero.
    uint8_t transparent[(render::kMaxOutputInks + 1) * 2];
    std::memset(transparent, 0xFF, mPixelBytes);
    std::memset(transparent + mPixelBytes - render::bytesPerChannel(mLayout.format), 0,
                render::bytesPerChannel(mLayout.format));
    // Each run of one word: its working pixel, filled along the run.
    for (uint32_t p = 0; p < count;) {
        const uint32_t w = word(p);
        uint32_t end = p + 1;
        while (end < count && word(end) == w)
            ++end;
        const uint8_t* pixel =
            rgba[size_t(p) * 4 + 3] == 0
                ? transparent
                : scratch.pixels.data() + size_t(scratch.cache.find(w)->second) * mPixelBytes;
        render::detail::fillPixels(out + size_t(p) * mPixelBytes, pixel, mPixelBytes, end - p);
        p = end;
    }
}

void SceneGeometry::collectCommands(const dl::SubList* root) {
    const dl::DisplayListData& d = mList.data();
    const dl::SubList& top = root == nullptr ? d.main : *root;
    mSource.clear();
    for (uint32_t i = 0; i < top.commandCount; ++i)
        mSource.push_back(top.firstCommand + i);
    mMainSize = uint32_t(mSource.size());
    // Soft-mask contents, each once, and those their own groups' masks refer to: the list is
    // validated acyclic, so the walk ends.
    mSoftMaskOf.assign(d.softMasks.size(), dl::kNone);
    mSoftMasks.clear();
    for (size_t next = 0; next < mSource.size(); ++next) {
        const dl::Command& c = d.commands[mSource[next]];
        if (c.tag != dl::CommandTag::kBeginGroup) continue;
        const uint32_t id = d.groups[c.resource].softMask;
        if (id == dl::kNone || mSoftMaskOf[id] != dl::kNone) continue;
        const dl::SubList& content = d.subLists[d.softMasks[id].content];
        PreparedSoftMask mask;
        mask.kind = d.softMasks[id].kind;
        mask.first = uint32_t(mSource.size());
        mask.count = content.commandCount;
        for (uint32_t i = 0; i < content.commandCount; ++i)
            mSource.push_back(content.firstCommand + i);
        mSoftMaskOf[id] = uint32_t(mSoftMasks.size());
        mSoftMasks.push_back(std::move(mask));
    }
    mCommands.assign(mSource.size(), PreparedCommand{});
}

Status SceneGeometry::prepareSoftMasks() {
    const dl::DisplayListData& d = mList.data();
    for (uint32_t id = 0; id < d.softMasks.size(); ++id) {
        if (mSoftMaskOf[id] == dl::kNone) continue;
        const dl::SoftMask& in = d.softMasks[id];
        PreparedSoftMask& out = mSoftMasks[mSoftMaskOf[id]];
        if (in.kind != dl::SoftMaskKind::kAlpha) {
            out.backdrop.assign(mPixelBytes, 0);
            backdropPixel(in, out.backdrop.data());
        }
        out.transfer.clear();
        if (in.transfer != dl::kNone) {
            out.transfer.resize(256);
            const dl::SampledFunction& f = d.functions[in.transfer];
            for (uint32_t i = 0; i < 256; ++i) {
                const float x = float(i) / 255.0f;
                float y = x;
                render::evaluateFunction(f, std::span<const float>(&x, 1), std::span<float>(&y, 1));
                out.transfer[i] = std::clamp(y, 0.0f, 1.0f);
            }
        }
    }
    return Status::ok();
}

void SceneGeometry::countNesting() {
    // Outermost first: which layers keep a shape, and how deep the main list's layers nest.
    struct Surface {
        bool knockout, keepsShape;
    };
    auto walk = [&](uint32_t first, uint32_t count, bool countIt) {
        std::vector<Surface> surfaces{{false, false}};
        std::vector<bool> elided;
        for (uint32_t i = first; i < first + count; ++i) {
            PreparedCommand& c = mCommands[i];
            if (c.tag == dl::CommandTag::kBeginGroup) {
                elided.push_back(c.elided);
                if (c.elided) continue;
                c.keepsShape = surfaces.back().knockout || surfaces.back().keepsShape;
                surfaces.push_back({c.knockout, c.keepsShape});
                if (countIt) mGroupNesting = std::max(mGroupNesting, uint32_t(surfaces.size() - 1));
            } else if (c.tag == dl::CommandTag::kEndGroup) {
                if (!elided.back()) surfaces.pop_back();
                elided.pop_back();
            }
        }
    };
    walk(0, mMainSize, true);
    for (const PreparedSoftMask& mask : mSoftMasks)
        walk(mask.first, mask.count, false);
}

bool SceneGeometry::planGroups(uint32_t first, uint32_t count, bool rootIsolated) {
    // Innermost groups first (at their ends), three decisions per group.
    // - Does anything inside blend with its backdrop? Only then does a non-isolated group
    //   differ from an isolated one, because with Normal everywhere the backdrop removal of
    //   §11.4.8 undoes exactly what compositing the result over the backdrop adds (also in a
    //   knockout group).
    // - Elided (drawn in place): a group that is Normal, opaque, unmasked and not knockout,
    //   when being isolated would change nothing for its contents and its parent is not a
    //   knockout group (which knocks out by the group's shape as one element, not by each
    //   element's); and a group that paints nothing.
    // - Folded (foldGroup): a group of one paint is that paint drawn with the group's mode
    //   and opacity; its begin and end are elided.
    // Paints of an elided group count as its parent's, so nested groups of one paint fold one
    // into the next.
    struct Open {
        uint32_t begin;
        bool isolated, knockout, needsBackdrop;
        bool inKnockout;                 ///< a group around this one is a knockout group
        uint32_t paints = 0, layers = 0; ///< drawn on this group's surface: paints, child layers
        uint32_t paint = dl::kNone;      ///< the last of those paints
    };
    const auto& groups = mList.data().groups;
    const auto commands = mList.commands();
    std::vector<Open> open{{dl::kNone, rootIsolated, false, false, false}};
    for (uint32_t i = first; i < first + count; ++i) {
        PreparedCommand& c = mCommands[i];
        switch (c.tag) {
        case dl::CommandTag::kBeginGroup: {
            const dl::Group& g = groups[commands[mSource[i]].resource];
            const Open& parent = open.back();
            open.push_back(
                {i, g.isolated, g.knockout, false, parent.knockout || parent.inKnockout});
            break;
        }
        case dl::CommandTag::kEndGroup: {
            const Open group = open.back();
            open.pop_back();
            Open& parent = open.back();
            PreparedCommand& begin = mCommands[group.begin];
            const dl::Group& g = groups[commands[mSource[group.begin]].resource];
            const bool trivial = g.blend == dl::BlendMode::kNormal && g.opacity == 1.0f &&
                                 g.softMask == dl::kNone && !g.knockout;
            begin.nonIsolated = !group.isolated && group.needsBackdrop;
            begin.elided = trivial && !parent.knockout && (!group.isolated || !group.needsBackdrop);
            bool blends = begin.elided && group.needsBackdrop;
            if (!begin.elided && group.layers == 0 && group.paints == 0) {
                begin.elided = true; // draws nothing, whatever it is
            } else if (!begin.elided && group.layers == 0 && group.paints == 1 &&
                       !group.inKnockout && foldGroup(g, begin, mCommands[group.paint])) {
                begin.elided = true;
                blends = mCommands[group.paint].blend != dl::BlendMode::kNormal;
            }
            c.elided = begin.elided;
            if (begin.elided) {
                parent.needsBackdrop |= blends;
                parent.paints += group.paints;
                parent.layers += group.layers;
                if (group.paints > 0) parent.paint = group.paint;
            } else {
                parent.needsBackdrop |= begin.blend != dl::BlendMode::kNormal || begin.nonIsolated;
                parent.layers += 1;
            }
            break;
        }
        case dl::CommandTag::kFillPath:
        case dl::CommandTag::kStrokePath:
        case dl::CommandTag::kFillShading:
        case dl::CommandTag::kDrawImage:
        case dl::CommandTag::kDrawImageMask:
            if (c.blend != dl::BlendMode::kNormal) open.back().needsBackdrop = true;
            open.back().paints += 1;
            open.back().paint = i;
            break;
        default: break;
        }
    }
    return open.front().needsBackdrop;
}

bool SceneGeometry::foldGroup(const dl::Group& g, const PreparedCommand& begin,
                              PreparedCommand& paint) {
    // Group G (mode B, opacity q) holds one paint P. Isolated (or planned so), G's layer is P
    // over transparent, which is P itself whatever P's mode (with αb = 0 the basic formula of
    // §11.3.6 gives the source), with P's shape and alpha; compositing it with B and q is P
    // drawn with mode B and alpha α·q (§11.4.8, §11.6.4.4: q multiplies the source's alpha,
    // not its shape). Knockout changes nothing for one element (§11.4.6: its initial backdrop
    // is the backdrop). Non-isolated with P blending, G must be Normal and opaque to leave P
    // as it is. Not folded: a soft mask (it needs the group's result), a group inside a
    // knockout group (the group's shape is not P's scaled alpha there), overprint (it keeps
    // the layer's inks, not the backdrop's), and a group blending in RGB in NChannel output
    // (its colors convert through RGB). q < 1 needs a solid color to scale.
    if (g.softMask != dl::kNone || paint.keepInks != 0 || blendsInRgb(g)) return false;
    dl::BlendMode mode = g.blend;
    if (begin.nonIsolated) {
        if (g.blend != dl::BlendMode::kNormal || g.opacity != 1.0f) return false;
        mode = paint.blend;
    }
    if (g.opacity != 1.0f) {
        const bool solid =
            (paint.tag == dl::CommandTag::kFillPath || paint.tag == dl::CommandTag::kStrokePath) &&
            paint.paint != dl::kNone && rowSource(paint) == nullptr;
        if (!solid) return false;
        paint.paint = foldedColor(paint.paint, std::clamp(g.opacity, 0.0f, 1.0f));
    }
    paint.blend = mode;
    return true;
}

bool SceneGeometry::blendsInRgb(const dl::Group& g) const {
    if (!render::isNChannel(mLayout.format) || g.colorSpace == dl::kNone) return false;
    const dl::ColorSpace& space = mList.data().colorSpaces[g.colorSpace];
    return (space.components == 1 || space.components == 3) &&
           (space.kind == dl::ColorSpaceKind::kGray || space.kind == dl::ColorSpaceKind::kRGB ||
            space.kind == dl::ColorSpaceKind::kICC);
}

uint32_t SceneGeometry::foldedColor(uint32_t paint, float opacity) {
    const uint32_t paints = uint32_t(mList.data().paints.size());
    uint32_t index = paint;
    if (paint < paints) {
        // A color of its own, after the paints' (every per-paint table gets an entry).
        index = paints + uint32_t(mFolded.size());
        mFolded.push_back({paint, 1.0f});
        mColors.resize(mColors.size() + mPixelBytes);
        mShadingOf.push_back(dl::kNone);
        mMeshOf.push_back(dl::kNone);
        mPatternOf.push_back(dl::kNone);
        mKeepInks.push_back(0);
    }
    // Nested groups of one paint fold into the same color: their opacities multiply.
    Folded& folded = mFolded[index - paints];
    folded.opacity *= opacity;
    solidColor(folded.paint, folded.opacity, mColors.data() + size_t(index) * mPixelBytes);
    return index;
}

void PreparedScene::narrowBounds() {
    // Clips only shrink what is drawn: each command's bounds are cut by every enclosing clip,
    // so a tile outside a clip never sees the clip or anything under it. A group's begin and end
    // get the union of what it draws, so tiles it leaves untouched never make a layer. The
    // validator guarantees balance, so neither stack underflows.
    std::vector<dl::Rect> clips{mRegionBounds};
    std::vector<std::pair<uint32_t, dl::Rect>> groups; // begin index, union of contents
    auto addToGroup = [&](const dl::Rect& r) {
        if (groups.empty() || r.isEmpty()) return;
        dl::Rect& u = groups.back().second;
        u = u.isEmpty() ? r
                        : dl::Rect{std::min(u.x0, r.x0), std::min(u.y0, r.y0), std::max(u.x1, r.x1),
                                   std::max(u.y1, r.y1)};
    };
    const uint32_t count = mGeometry->mainSize();
    mBounds.resize(count);
    for (uint32_t i = 0; i < count; ++i) {
        const PreparedCommand& c = mGeometry->command(i);
        dl::Rect& bounds = mBounds[i];
        bounds = c.geometryBounds;
        switch (c.tag) {
        case dl::CommandTag::kFillPath:
        case dl::CommandTag::kStrokePath:
        case dl::CommandTag::kFillShading:
        case dl::CommandTag::kDrawImage:
        case dl::CommandTag::kDrawImageMask:
            bounds = bounds.intersect(clips.back());
            addToGroup(bounds);
            break;
        case dl::CommandTag::kPushClipPath:
        case dl::CommandTag::kPushClipStroke:
            bounds = bounds.intersect(clips.back());
            clips.push_back(bounds);
            break;
        case dl::CommandTag::kPopClip:
            bounds = clips.back();
            clips.pop_back();
            break;
        case dl::CommandTag::kBeginGroup: groups.push_back({i, dl::Rect::empty()}); break;
        case dl::CommandTag::kEndGroup: {
            const auto [begin, contents] = groups.back();
            groups.pop_back();
            mBounds[begin] = bounds = contents;
            addToGroup(contents);
            break;
        }
        default: break;
        }
        if (bounds.isEmpty()) bounds = dl::Rect::empty();
    }
}

void PreparedScene::binCommands(const render::PixelRect& region, uint32_t tileSize) {
    mTileColumns = (region.width + tileSize - 1) / tileSize;
    mTileRows = (region.height + tileSize - 1) / tileSize;
    mBins.resize(size_t(mTileColumns) * mTileRows);
    for (auto& bin : mBins)
        bin.clear();
    const float inv = 1.0f / float(tileSize);
    for (uint32_t i = 0; i < mGeometry->mainSize(); ++i) {
        const dl::Rect& bounds = mBounds[i];
        if (mGeometry->command(i).elided || bounds.isEmpty()) continue;
        auto tileOf = [&](float v, float origin, uint32_t count) {
            return uint32_t(std::clamp(std::floor((v - origin) * inv), 0.0f, float(count - 1)));
        };
        const uint32_t c0 = tileOf(bounds.x0, float(region.x), mTileColumns);
        const uint32_t c1 = tileOf(bounds.x1, float(region.x), mTileColumns);
        const uint32_t r0 = tileOf(bounds.y0, float(region.y), mTileRows);
        const uint32_t r1 = tileOf(bounds.y1, float(region.y), mTileRows);
        for (uint32_t r = r0; r <= r1; ++r)
            for (uint32_t col = c0; col <= c1; ++col)
                mBins[r * mTileColumns + col].push_back(i);
    }
}

void PreparedScene::prepare(const SceneGeometry& geometry, const render::PixelRect& region,
                            uint32_t tileSize) {
    mGeometry = &geometry;
    mRegionBounds = {float(region.x), float(region.y), float(region.x) + float(region.width),
                     float(region.y) + float(region.height)};
    narrowBounds();
    binCommands(region, tileSize);
}

} // namespace tessera::scene
