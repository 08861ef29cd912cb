#include "tessera/gpu/gpu_renderer.h"

#include "egl_context.h"
#include "framebuffer_pool.h"
#include "gpu_scene.h"
#include "programs.h"
#include "tessera/cpu/pattern_painter.h"
#include "tessera/render/stroke.h"
#include "tessera/scene/image_paint.h"
#include "tessera/scene/mesh_paint.h"
#include "tessera/scene/pattern_period.h"
#include "tessera/scene/prepared_scene.h"
#include "tessera/scene/shading_paint.h"
#include "tessera/scene/thread_pool.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <optional>

namespace tessera::gpu {
namespace {

// Coverage and clips (paper §4.1, §6.3; DESIGN: GPU backend). The stencil holds the winding
// number of the path being drawn — all 8 bits, counted modulo 256 (INCR/DECR_WRAP for nonzero,
// INVERT for even-odd) — and is zero between paths. Clips live in the depth buffer that every
// instance of a size shares with the stencil: a sample's depth is its clip level, level/256 —
// a sample inside every clip pushed so far holds the current depth k, every other sample less.
// Fans are stenciled only at level k (a depth test against (k − ½)/256), so "stencil ≠ 0" alone
// means "inside the path and inside the clip", which is what every cover tests. DESIGN put the
// clips in the stencil's upper bits; that leaves 4 bits of winding, which the stroker's
// self-overlapping outlines (many pieces at a tight round join) can wrap to zero, and 15 clip
// levels. The depth buffer is there anyway and gives 254 levels; deeper nesting (the display
// list allows up to its maxNestingDepth, 1,024 at most) saves the levels: the depth-stencil is
// copied aside, the samples inside every clip become level 1 and the rest level 0, and the
// copy comes back when the clip that started the new run of levels is popped.
//
// Transparency (paper §6; PDF 32000-1 §11.3 – §11.7). Normal source-over is fixed-function
// blending on every layer at once. Anything that reads its backdrop — a blend mode, overprint, a
// knockout group's element, a group's end with a blend mode or a non-isolated group's backdrop
// removal — copies the layers under its rectangle aside (glCopyImageSubData, sample for sample)
// and writes the composite from the shader (layers.glsl: the formulas of blend.h), fixed-function
// blending off. DESIGN and the paper name KHR_blend_equation_advanced; it blends one RGBA draw
// buffer, not NChannel's several layers, and has no knockout or group-alpha form, so the copy
// serves every case alike, on llvmpipe and on NVIDIA. Group alpha (non-isolated groups, a page
// on paper) lives in a one-layer instance beside the group's layers, fed by an alpha-only pass
// of each element.
/// The deepest clip nesting the depth levels hold (level 255 is 255/256 < 1).
constexpr uint32_t kMaxClipDepth = 254;

/// Window depth of clip level `level` (≥ 0: a primitive outside [0, 1] would be clipped away).
float levelDepth(double level) { return float(std::max(0.0, level) / 256.0); }

/// What this backend draws: everything the scene prepares (scene::checkSupported()), tiling
/// patterns included.
Status checkGpuSupported(const dl::DisplayList& list) {
    return scene::checkSupported(list, render::BackendKind::kGpu, /*drawsPatterns=*/true);
}

/// True when some command of `geometry` blends with a mode other than Normal or is masked: its
/// render needs an instance beyond the group nesting (a backdrop copy, a mask's group).
bool readsBackdrops(const scene::SceneGeometry& geometry) {
    for (uint32_t i = 0; i < geometry.size(); ++i) {
        const scene::PreparedCommand& c = geometry.command(i);
        if (c.blend != dl::BlendMode::kNormal || c.softMask != dl::kNone) return true;
    }
    return false;
}

/// paint.frag's uPaint values.
constexpr GLint kPaintSolid = 0, kPaintImage = 1, kPaintImageMask = 2, kPaintShading = 3,
                kPaintPattern = 4, kPaintLayer = 5;

/// RGBA layers of a framebuffer instance for `format`: one for RGB; three inks per layer with
/// alpha replicated for NChannel (paper §5.2.1).
uint32_t layersFor(render::PixelFormat format, size_t spots) {
    return render::isNChannel(format) ? uint32_t((4 + spots + 2) / 3) : 1u;
}

/// Tile-local integer rectangle [x0, x1) × [y0, y1) covering `r` (device pixels) inside the tile.
struct IntRect {
    int32_t x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    bool isEmpty() const { return x0 >= x1 || y0 >= y1; }
};

class GpuRendererImpl final : public GpuRenderer {
  public:
    explicit GpuRendererImpl(const GpuConfig& config)
        : mConfig(config), mPrepare(std::max(1u, config.prepareThreads)) {}

    ~GpuRendererImpl() override {
        if (mContext && mContext->makeCurrent().isOk()) releaseGl(false);
    }

    Status start() {
        auto display = EglDisplay::open(mConfig.device);
        if (!display) return display.status();
        mDisplay = std::move(display).value();
        Status started = startContext();
        if (mContext) mContext->release();
        return started;
    }

    const char* name() const override { return "gpu"; }
    render::BackendKind kind() const override { return render::BackendKind::kGpu; }

    render::Capabilities capabilities() const override {
        render::Capabilities caps;
        caps.commands = scene::drawnCommands();
        caps.rgba8 = true;
        caps.nchannel = true;
        caps.hardware = mInfo.hardware;
        caps.maxSamples = mSamples;
        caps.maxTargetDimension = 1u << 15;
        caps.device = mInfo.renderer + ", OpenGL " + mInfo.glVersion;
        caps.extensions = mInfo.extensionCount;
        caps.maxTextureSize = mInfo.maxTextureSize;
        caps.maxColorAttachments = mInfo.maxColorAttachments;
        caps.maxDrawBuffers = mInfo.maxDrawBuffers;
        return caps;
    }

    render::BackendReport report() const override;

    const DeviceInfo& deviceInfo() const override { return mInfo; }
    PoolStats poolStats() const override { return mPool.stats(); }
    void simulateContextLoss() override {
        if (mContext) mContext->simulateLoss();
    }

    Status supports(const dl::DisplayList& list, const render::RenderOptions&) const override {
        return checkGpuSupported(list);
    }

    Result<std::shared_ptr<const render::PreparedList>>
    prepare(const dl::DisplayList& list, const render::RenderOptions& options,
            const render::PixelLayout& layout) override {
        TESSERA_RETURN_IF_ERROR(render::validateGeometryOptions(options));
        auto geometry = build(list, options, layout);
        if (!geometry) return geometry.status();
        return std::shared_ptr<const render::PreparedList>(std::move(geometry).value());
    }

    /// Renders with the context current on the calling thread, then releases it: the
    /// Renderer contract lets consecutive calls come from different threads (the conformance
    /// runner makes renderers on one thread and renders on others).
    Status render(const dl::DisplayList& list, const render::RenderTarget& target,
                  const render::RenderOptions& options) override {
        Status status = renderCurrent(list, target, options);
        if (mContext) mContext->release();
        return status;
    }

  private:
    /// What an open group composites with at its end (PDF 32000-1 §11.4.7).
    struct OpenGroup {
        float opacity = 1.0f;
        dl::BlendMode blend = dl::BlendMode::kNormal;
        uint32_t softMask = dl::kNone; ///< SceneGeometry::softMask() index, or none
        bool knockout = false;
        /// A non-isolated group's own alpha αg (§11.4.8), in layer 0's A of a one-layer
        /// instance; null for an isolated group.
        FramebufferInstance* alpha = nullptr;
        /// A non-isolated knockout group's initial backdrop, which each element composites
        /// with (§11.4.6); null: transparent (isolated).
        FramebufferInstance* initial = nullptr;
        /// A group inside a knockout group keeps its shape (the union of its elements'
        /// coverage, sample by sample) beside: it knocks out by it. Null otherwise.
        FramebufferInstance* shape = nullptr;
    };

    Result<std::shared_ptr<const scene::SceneGeometry>> build(const dl::DisplayList& list,
                                                              const render::RenderOptions& options,
                                                              const render::PixelLayout& layout) {
        TESSERA_RETURN_IF_ERROR(checkGpuSupported(list));
        return scene::SceneGeometry::build(list, options, layout, mPrepare, mStrokers,
                                           render::BackendKind::kGpu, &mPatterns);
    }

    Status renderCurrent(const dl::DisplayList& list, const render::RenderTarget& target,
                         const render::RenderOptions& options);
    Status startContext();
    void releaseGl(bool contextLost);
    /// After a failed health check: the context and everything made on it are dropped and a new
    /// one made, so the next render runs on it. Returns `lost` (the render's error).
    Status recover(Status lost);

    Status renderTile(uint32_t tile, const render::RenderTarget& target);
    Status drawCommand(uint32_t index);
    /// Counts the winding of command `index`'s fans in the stencil, where inside the clip
    /// (`clipped`) or everywhere.
    void stencilFans(uint32_t index, dl::FillRule rule, bool clipped = true);
    /// The cover pass of `command` over `r`: its paint where the stencil is non-zero; or, with
    /// `aliasCoverage` (an aliased paint), where that texture's pixel is at least half covered
    /// and inside the clip.
    Status cover(const IntRect& r, const scene::PreparedCommand& command, GLuint aliasCoverage = 0);
    /// An aliased paint's coverage (CPU: area coverage thresholded at one half): the fraction
    /// of samples its fans cover per pixel over `r`, in a single-sample texture (the stencil
    /// is reset as it is read).
    Result<GLuint> aliasedCoverage(const IntRect& r);
    /// A mesh shading's pixels over the tile, drawn into a single-sample layer the cover then
    /// reads (the paint's working pixels, transparent where no triangle is).
    Result<FramebufferInstance*> drawMesh(const scene::MeshPaint& mesh);
    /// The paint layer of the cover in progress (a mesh's), or null.
    FramebufferInstance* mPaintLayer = nullptr;
    /// The paint program's uniforms and texture for `command`'s paint.
    Status setPaint(const Program& p, const scene::PreparedCommand& command);
    void bindInstance(const FramebufferInstance& instance, uint32_t fbo);
    /// Gives back every instance the tile holds (its stack, open groups' alphas and initial
    /// backdrops, the paper's alpha): after each tile, and after a failed one.
    void releaseTileState();
    /// The texels of a `width` × `height` image (over the texture limit) that the current tile
    /// samples through `deviceToTexel`.
    GpuScene::Window imageWindow(const dl::Affine& deviceToTexel, uint32_t width,
                                 uint32_t height) const;
    /// Clip nesting past kMaxClipDepth: saveClipLevels() copies the depth-stencil aside and
    /// renumbers the levels (inside every clip: 1, else 0); restoreClipLevels() copies it back,
    /// at level kMaxClipDepth again.
    Status saveClipLevels();
    void restoreClipLevels();
    /// Copies the depth-stencil aside (a new saved run); false when no framebuffer can hold it.
    Status saveDepthStencil(bool forMask);
    /// The rectangle command `index` draws in: its narrowed bounds (main list), or for a soft
    /// mask's content its own geometry's (paints, clips) or the whole tile.
    IntRect commandRect(uint32_t index) const;
    /// Copies layers [r] of `from` into `to` (same key): the backdrop a blend pass reads.
    void copyLayers(const FramebufferInstance& from, const FramebufferInstance& to,
                    const IntRect& r);
    /// Draws soft mask `index`'s group (§11.6.5.2) into a new layer over its backdrop color,
    /// as a page of its own (no clip applies); the caller composites with it and releases it.
    Result<FramebufferInstance*> renderSoftMask(uint32_t index);
    /// A group's start: its layer (and, when it needs them, its group alpha and initial
    /// backdrop) over `r`.
    Status beginGroup(uint32_t index, const IntRect& r);
    /// The end of a group: its layer composited into its parent over `r`.
    Status endGroup(const IntRect& r);
    /// The composite program's uniforms and textures for ending `open` (layer `group`, mask
    /// layer `mask` or null).
    void setComposite(const Program& p, const IntRect& r, const OpenGroup& open,
                      const FramebufferInstance& group, const FramebufferInstance* mask,
                      bool knockoutShape);
    /// Unites what the bound program draws over `r` into group alpha `alpha` (the source's
    /// alpha, §11.4.8: αg ∪= α), or replaces it there (`replace`: a knockout group's element).
    void alphaPass(const Program& p, FramebufferInstance& alpha, bool replace, bool resetStencil);
    /// uColor for framebuffer `f` of `instance` from working pixel `color` (solid paints).
    void setLayerColors(const Program& p, const FramebufferInstance& instance, uint32_t f,
                        const uint8_t* color);
    /// Binds `instance`'s layers to texture unit `unit` and names it in uniform `u`.
    void bindLayers(const Program& p, U u, GLint unit, const FramebufferInstance& instance);
    void unbindLayers(GLint unit, const FramebufferInstance& instance);
    /// Clip-level passes of the rect-stencil program `p` over the rect set: mark (stencil 1)
    /// the samples whose level is above `level`; write `level` where the stencil is `mark`,
    /// then apply `thenStencil` to it there.
    void markSamplesAbove(const Program& p, double level);
    void writeLevelWhere(const Program& p, uint32_t level, GLint mark, GLenum thenStencil);
    /// Deletes the saved clip levels' objects (gl null: the context is gone with them).
    void releaseSavedClips(const GlApi* gl);
    /// Copies the depth and stencil of `from` into `to`, whole instances of `key`'s size.
    void blitDepthStencil(GLuint from, GLuint to, const FramebufferKey& key);
    /// Clears every layer of `instance` to transparent: RGB 0; NChannel color 1, alpha 0
    /// (paper §5.1). The shared depth-stencil is left alone.
    void clearToTransparent(const FramebufferInstance& instance) { clearLayers(instance, nullptr); }
    /// Clears every layer of `instance` to working pixel `pixel` (surface form), or to
    /// transparent when null.
    void clearLayers(const FramebufferInstance& instance, const uint8_t* pixel);
    void setRect(const Program& p, const IntRect& r);
    IntRect tileRect(const dl::Rect& bounds) const;
    /// Readback (paper: PBOs with fences): issueRead() resolves the tile's layers and queues
    /// their copy into one of two pixel-pack buffers with a fence, first finishing the read that
    /// buffer still holds (tile t − 2's), so the GPU renders on while earlier tiles' pixels
    /// travel; finishReads() drains.
    struct PendingRead {
        GLuint buffer = 0;
        GLsync fence = nullptr;
        bool active = false;
        int32_t targetX = 0, targetY = 0;
        uint32_t width = 0, height = 0;
        /// The page's group alpha follows the layers: the paper is removed as it is copied out.
        bool paper = false;
    };
    Status issueRead(const render::RenderTarget& target);
    Status finishRead(PendingRead& read, const render::RenderTarget& target);
    Status finishReads(const render::RenderTarget& target);
    void dropReads();

    /// What report() shows: copied under the mutex after start and after every render.
    void publish(bool rendered);
    mutable std::mutex mReportMutex;
    PoolStats mPublishedPool;
    uint64_t mContextLosses = 0; ///< renders that found the context lost
    uint64_t mRenders = 0;
    uint32_t mProgramsFromCache = 0; ///< of the last start

    GpuConfig mConfig;
    std::shared_ptr<EglDisplay> mDisplay;
    std::unique_ptr<GlContext> mContext;
    DeviceInfo mInfo;
    Programs mPrograms;
    FramebufferPool mPool;
    /// The prepared lists last drawn, on the GPU (fans, textures), least recently used first
    /// out: the daemon interleaves the tiles of concurrent jobs on one worker, and one slot
    /// would upload every job's geometry again at each switch.
    static constexpr size_t kSceneSlots = 4;
    std::array<GpuScene, kSceneSlots> mScenes;
    std::array<uint64_t, kSceneSlots> mSceneUsed{};
    uint64_t mSceneClock = 0;
    uint64_t mSceneUploads = 0;
    GpuScene* mScene = nullptr; ///< the slot of the render in progress
    Status useScene(const scene::SceneGeometry& geometry);
    /// Makes sure the pool can hand out `count` instances of mKey at once.
    Status reserveInstances(uint32_t count);
    uint32_t mSamples = 1;
    std::array<PendingRead, 2> mReads; ///< alternate: one being filled, one being copied
    uint32_t mNextRead = 0;

    scene::ThreadPool mPrepare;
    std::vector<std::unique_ptr<render::Stroker>> mStrokers;
    /// Pattern cells are drawn once, at preparation, by the CPU backend's painter (a period
    /// raster); the cover shader repeats that texture (paper §7.1).
    cpu::CpuPatternPainter mPatterns{mPrepare, mStrokers};
    std::shared_ptr<const scene::SceneGeometry> mLast;
    scene::PreparedScene mBins;

    // The tile being drawn.
    const scene::SceneGeometry* mGeometry = nullptr;
    FramebufferKey mKey;
    std::vector<FramebufferInstance*> mStack; ///< [0] the tile, then one per open group or mask
    std::vector<OpenGroup> mGroups;
    /// The page's group alpha when it is painted on paper (SceneGeometry::paperBackdrop()): the
    /// tile starts as opaque paper and the paper is removed at readback (§11.4.8).
    FramebufferInstance* mPaperAlpha = nullptr;
    /// The group alpha the top surface keeps (its open group's, or the paper's), or null.
    FramebufferInstance* topAlpha() const {
        return mGroups.empty() ? mPaperAlpha : mGroups.back().alpha;
    }
    /// The key of a group-alpha instance: one layer, the tile's size, samples and depth.
    FramebufferKey alphaKey() const {
        return {mKey.width, mKey.height, mKey.samples, 1, mKey.deep};
    }
    /// An instance of `key` cleared to transparent (alpha 0).
    Result<FramebufferInstance*> clearedInstance(const FramebufferKey& key);
    /// Clears every layer of `instance` to `rgba`.
    void fillLayers(const FramebufferInstance& instance, const float rgba[4]);
    uint32_t mClipDepth = 0;
    /// Clip levels saved aside (kMaxClipDepth reached): a depth-stencil renderbuffer and its
    /// FBO each, kept across renders; the first mSavedClipCount hold this tile's saved runs.
    struct SavedClips {
        GLuint fbo = 0, depthStencil = 0;
        uint32_t width = 0, height = 0, samples = 0; ///< the depth-stencil's storage
        /// Saved for a soft mask's content (drawn with no clip), not for nesting past
        /// kMaxClipDepth: restored when the content ends, at `depth`.
        bool forMask = false;
        uint32_t depth = 0;
    };
    std::vector<SavedClips> mSavedClips;
    uint32_t mSavedClipCount = 0;
    int32_t mTileX = 0, mTileY = 0;     ///< device position of the tile's top-left pixel
    uint32_t mTileW = 0, mTileH = 0;    ///< the part of the instance this tile uses
    int32_t mTargetX = 0, mTargetY = 0; ///< target position of the tile's top-left pixel
    uint32_t mSampleMax = 255;          ///< 255 or 65535: the working samples' range
};

Status GpuRendererImpl::startContext() {
    auto context = GlContext::create(mDisplay, mConfig.debug);
    if (!context) return context.status();
    mContext = std::move(context).value();
    {
        std::lock_guard lock(mReportMutex); // report() reads both
        mInfo = mContext->info();
        mSamples = std::clamp(mConfig.samples, 1u, std::max(1u, mInfo.maxSamples));
    }
    const GlApi& gl = mContext->gl();
    mPool.init(&gl, mConfig.poolBudgetBytes, mInfo.maxDrawBuffers);
    TESSERA_RETURN_IF_ERROR(mPrograms.build(
        gl, mConfig.programCacheDir, mInfo.vendor + "|" + mInfo.renderer + "|" + mInfo.glVersion,
        mInfo.programBinaryFormats > 0));
    for (PendingRead& read : mReads)
        gl.GenBuffers(1, &read.buffer);
    // Warm state (DESIGN: Server): the instances the first jobs need exist before the daemon
    // reports ready — RGB and CMYK, antialiased and not, as deep as `warmInstances` groups.
    if (mConfig.warmTileSize > 0) {
        const uint32_t size = std::min(mConfig.warmTileSize, mInfo.maxTextureSize);
        std::vector<FramebufferInstance*> warm;
        for (uint32_t layers : {1u, 2u})
            for (uint32_t samples : {mSamples, 1u})
                for (uint32_t n = 0; n < std::max(1u, mConfig.warmInstances); ++n) {
                    auto made = mPool.acquire({size, size, samples, layers, false});
                    if (!made) return made.status();
                    warm.push_back(*made);
                }
        for (FramebufferInstance* i : warm)
            mPool.release(i);
    }
    if (gl.GetError() != GL_NO_ERROR)
        return {ErrorCode::kInternal, "a GL error while the gpu backend started"};
    mProgramsFromCache = mPrograms.cacheHits;
    publish(/*rendered=*/false);
    return Status::ok();
}

void GpuRendererImpl::publish(bool rendered) {
    std::lock_guard lock(mReportMutex);
    mPublishedPool = mPool.stats();
    if (rendered) ++mRenders;
}

render::BackendReport GpuRendererImpl::report() const {
    render::BackendReport r;
    std::lock_guard lock(mReportMutex);
    // mInfo changes only in startContext(), which publishes under this mutex too.
    r.info = {{"platform", mInfo.platform},
              {"vendor", mInfo.vendor},
              {"renderer", mInfo.renderer},
              {"gl_version", mInfo.glVersion},
              {"hardware", mInfo.hardware ? "true" : "false"},
              {"samples", std::to_string(mSamples)},
              {"max_samples", std::to_string(mInfo.maxSamples)},
              {"max_draw_buffers", std::to_string(mInfo.maxDrawBuffers)},
              {"max_color_attachments", std::to_string(mInfo.maxColorAttachments)},
              {"max_texture_size", std::to_string(mInfo.maxTextureSize)},
              {"max_array_layers", std::to_string(mInfo.maxArrayLayers)},
              {"extensions", std::to_string(mInfo.extensionCount)},
              {"glsl_version", mInfo.glslVersion},
              {"advanced_blend", mInfo.advancedBlend ? "true" : "false"},
              {"robustness", mInfo.robustness ? "true" : "false"}};
    const PoolStats& p = mPublishedPool;
    const double lookups = double(p.hits + p.misses);
    r.figures = {
        {"gpu_pool_instances", "Framebuffer instances the GPU pool holds.", double(p.instances)},
        {"gpu_pool_bytes", "GPU memory of the framebuffer pool (estimated from formats).",
         double(p.bytes)},
        {"gpu_pool_budget_bytes", "The framebuffer pool's memory budget.", double(p.budgetBytes)},
        {"gpu_pool_hits_total", "Framebuffer acquisitions served by a kept instance.",
         double(p.hits), true},
        {"gpu_pool_misses_total", "Framebuffer acquisitions that made an instance.",
         double(p.misses), true},
        {"gpu_pool_refusals_total", "Framebuffer acquisitions refused over the budget.",
         double(p.refusals), true},
        {"gpu_pool_hit_ratio", "Hits over acquisitions since start.",
         lookups > 0 ? double(p.hits) / lookups : 0.0},
        {"gpu_context_losses_total", "Renders that found the GL context lost (reset).",
         double(mContextLosses), true},
        {"gpu_renders_total", "Render calls on the GPU backend.", double(mRenders), true},
        {"gpu_scene_uploads_total", "Prepared lists uploaded (fans; textures follow on use).",
         double(mSceneUploads), true},
        {"gpu_programs_from_cache", "Shader programs the last start loaded from the binary cache.",
         double(mProgramsFromCache)},
    };
    return r;
}

void GpuRendererImpl::releaseGl(bool contextLost) {
    const GlApi* gl = contextLost || !mContext ? nullptr : &mContext->gl();
    mPool.clear(contextLost);
    for (GpuScene& scene : mScenes)
        scene.clear(gl);
    mScene = nullptr;
    releaseSavedClips(gl);
    if (gl != nullptr) {
        mPrograms.release(*gl);
        dropReads();
        for (PendingRead& read : mReads)
            if (read.buffer != 0) gl->DeleteBuffers(1, &read.buffer);
    }
    mReads.fill(PendingRead{});
}

Status GpuRendererImpl::recover(Status lost) {
    {
        std::lock_guard lock(mReportMutex);
        ++mContextLosses;
    }
    releaseGl(true);
    mContext.reset();
    Status restarted = startContext();
    if (!restarted.isOk())
        return {lost.code(), lost.message() + "; a new context failed too: " + restarted.message()};
    return lost;
}

Status GpuRendererImpl::renderCurrent(const dl::DisplayList& list,
                                      const render::RenderTarget& target,
                                      const render::RenderOptions& options) {
    TESSERA_RETURN_IF_ERROR(render::validateOptions(options, target));
    if (!mContext) {
        // The last recovery failed: try once more before every render.
        Status restarted = startContext();
        if (!restarted.isOk()) return restarted;
    }
    const render::PixelLayout layout = render::PixelLayout::of(target);
    const scene::SceneGeometry* geometry = nullptr;
    if (options.prepared != nullptr) {
        geometry = dynamic_cast<const scene::SceneGeometry*>(options.prepared);
        if (geometry == nullptr || geometry->kind() != render::BackendKind::kGpu ||
            !geometry->matches(list, options, layout))
            return {ErrorCode::kInvalidArgument,
                    "RenderOptions::prepared was not prepared by the gpu backend for this list, "
                    "transform, tolerance, output profile and pixel layout"};
    } else {
        if (mLast == nullptr || !mLast->matches(list, options, layout)) {
            mLast.reset();
            auto built = build(list, options, layout);
            if (!built) return built.status();
            mLast = std::move(built).value();
        }
        geometry = mLast.get();
    }
    if (Status current = mContext->makeCurrent(); !current.isOk()) return current;
    if (Status health = mContext->health(); !health.isOk()) return recover(std::move(health));

    const render::PixelRect region = options.region.isEmpty()
                                         ? render::PixelRect{0, 0, options.width, options.height}
                                         : options.region;
    const uint32_t tileSize = std::min(options.tileSize, mInfo.maxTextureSize);
    mBins.prepare(*geometry, region, tileSize);
    mGeometry = geometry;
    const GlApi& gl = mContext->gl();
    TESSERA_RETURN_IF_ERROR(useScene(*geometry));
    mKey = {tileSize, tileSize, options.antialias ? mSamples : 1u,
            layersFor(target.format, target.spots.size()),
            target.format == render::PixelFormat::kNChannel16};
    mSampleMax = target.format == render::PixelFormat::kNChannel16 ? 65535u : 255u;

    // The pool holds an instance per level of non-trivial group nesting (paper §6.1.1) before
    // anything is drawn: a list the budget cannot hold fails here, cleanly, not mid-tile.
    // One more for a blend's backdrop copy or a soft mask's group at the deepest level.
    TESSERA_RETURN_IF_ERROR(
        reserveInstances(geometry->groupNesting() + 1 + (readsBackdrops(*geometry) ? 1 : 0)));

    const uint32_t tiles = mBins.tileColumns() * mBins.tileRows();
    Status status = Status::ok();
    for (uint32_t tile = 0; tile < tiles && status.isOk(); ++tile) {
        if (options.cancel != nullptr && options.cancel->load(std::memory_order_relaxed)) {
            status = {ErrorCode::kCancelled, "render cancelled"};
            break;
        }
        const uint32_t col = tile % mBins.tileColumns(), row = tile / mBins.tileColumns();
        mTargetX = int32_t(col * tileSize);
        mTargetY = int32_t(row * tileSize);
        mTileX = region.x + mTargetX;
        mTileY = region.y + mTargetY;
        mTileW = std::min(tileSize, region.width - uint32_t(mTargetX));
        mTileH = std::min(tileSize, region.height - uint32_t(mTargetY));
        status = renderTile(tile, target);
    }
    if (status.isOk()) status = finishReads(target);
    dropReads();
    releaseTileState();
    mGeometry = nullptr;
    if (Status health = mContext->health(); !health.isOk()) return recover(std::move(health));
    // Any GL error fails the render (the daemon re-renders it on the CPU) rather than passing
    // on pixels the driver may not have drawn.
    GLenum error = GL_NO_ERROR;
    for (GLenum e = gl.GetError(); e != GL_NO_ERROR; e = gl.GetError())
        if (error == GL_NO_ERROR) error = e;
    if (status.isOk() && error == GL_OUT_OF_MEMORY)
        status = {ErrorCode::kOutOfMemory, "the GPU ran out of memory during the render"};
    else if (status.isOk() && error != GL_NO_ERROR) {
        char code[16];
        std::snprintf(code, sizeof code, "0x%04x", unsigned(error));
        status = {ErrorCode::kInternal, std::string("GL error ") + code + " during a gpu render"};
    }
    publish(/*rendered=*/true);
    return status;
}

Status GpuRendererImpl::reserveInstances(uint32_t count) {
    std::vector<FramebufferInstance*> held;
    Status status = Status::ok();
    for (uint32_t i = 0; i < count && status.isOk(); ++i) {
        auto instance = mPool.acquire(mKey);
        if (instance)
            held.push_back(*instance);
        else
            status = instance.status();
    }
    for (FramebufferInstance* instance : held)
        mPool.release(instance);
    return status;
}

Status GpuRendererImpl::useScene(const scene::SceneGeometry& geometry) {
    size_t slot = 0;
    for (size_t i = 0; i < kSceneSlots; ++i) {
        if (mScenes[i].holds(geometry)) {
            slot = i;
            break;
        }
        if (mSceneUsed[i] < mSceneUsed[slot]) slot = i;
    }
    mSceneUsed[slot] = ++mSceneClock;
    mScene = &mScenes[slot];
    if (mScene->holds(geometry)) return Status::ok();
    {
        std::lock_guard lock(mReportMutex);
        ++mSceneUploads;
    }
    return mScene->upload(mContext->gl(), geometry);
}

IntRect GpuRendererImpl::tileRect(const dl::Rect& bounds) const {
    // Rounded out (and a pixel more against float rounding in the bounds): a cover or reset
    // reaches every sample its path's fans touched.
    IntRect r;
    r.x0 = std::max(0, int32_t(std::floor(bounds.x0)) - 1 - mTileX);
    r.y0 = std::max(0, int32_t(std::floor(bounds.y0)) - 1 - mTileY);
    r.x1 = std::min(int32_t(mTileW), int32_t(std::ceil(bounds.x1)) + 1 - mTileX);
    r.y1 = std::min(int32_t(mTileH), int32_t(std::ceil(bounds.y1)) + 1 - mTileY);
    return r;
}

void GpuRendererImpl::bindInstance(const FramebufferInstance& instance, uint32_t fbo) {
    const GlApi& gl = mContext->gl();
    gl.BindFramebuffer(GL_FRAMEBUFFER, instance.fbos[fbo]);
}

void GpuRendererImpl::markSamplesAbove(const Program& p, double level) {
    const GlApi& gl = mContext->gl();
    gl.Uniform1f(p[U::kDepth], levelDepth(level));
    gl.DepthFunc(GL_LESS);
    gl.DepthMask(GL_FALSE);
    gl.StencilFunc(GL_ALWAYS, 1, 0xFF);
    gl.StencilMask(0xFF);
    gl.StencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
    gl.DrawArrays(GL_TRIANGLE_STRIP, 0, 4);
}

void GpuRendererImpl::writeLevelWhere(const Program& p, uint32_t level, GLint mark,
                                      GLenum thenStencil) {
    const GlApi& gl = mContext->gl();
    gl.Uniform1f(p[U::kDepth], levelDepth(level));
    gl.DepthFunc(GL_ALWAYS);
    gl.DepthMask(GL_TRUE);
    gl.StencilFunc(GL_EQUAL, mark, 0xFF);
    gl.StencilOp(GL_KEEP, GL_KEEP, thenStencil);
    gl.DrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    gl.DepthMask(GL_FALSE);
}

void GpuRendererImpl::releaseSavedClips(const GlApi* gl) {
    if (gl != nullptr)
        for (const SavedClips& saved : mSavedClips) {
            gl->DeleteFramebuffers(1, &saved.fbo);
            gl->DeleteRenderbuffers(1, &saved.depthStencil);
        }
    mSavedClips.clear();
    mSavedClipCount = 0;
}

void GpuRendererImpl::blitDepthStencil(GLuint from, GLuint to, const FramebufferKey& key) {
    const GlApi& gl = mContext->gl();
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, from);
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, to);
    gl.DepthMask(GL_TRUE); // every depth and stencil bit is copied
    gl.StencilMask(0xFF);
    gl.BlitFramebuffer(0, 0, GLint(key.width), GLint(key.height), 0, 0, GLint(key.width),
                       GLint(key.height), GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT, GL_NEAREST);
    gl.DepthMask(GL_FALSE);
}

Status GpuRendererImpl::saveDepthStencil(bool forMask) {
    const GlApi& gl = mContext->gl();
    const FramebufferInstance& top = *mStack.back();
    if (mSavedClipCount == mSavedClips.size()) mSavedClips.emplace_back();
    SavedClips& saved = mSavedClips[mSavedClipCount];
    const FramebufferKey& key = top.key;
    if (saved.fbo == 0 || saved.width != key.width || saved.height != key.height ||
        saved.samples != key.samples) {
        // A depth-stencil like the instances' (same size and samples), alone in an FBO.
        if (saved.fbo == 0) {
            gl.GenFramebuffers(1, &saved.fbo);
            gl.GenRenderbuffers(1, &saved.depthStencil);
        }
        gl.BindRenderbuffer(GL_RENDERBUFFER, saved.depthStencil);
        gl.RenderbufferStorageMultisample(
            GL_RENDERBUFFER, GLsizei(top.key.samples > 1 ? top.key.samples : 0),
            GL_DEPTH24_STENCIL8, GLsizei(top.key.width), GLsizei(top.key.height));
        gl.BindFramebuffer(GL_FRAMEBUFFER, saved.fbo);
        gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                                   saved.depthStencil);
        if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
            bindInstance(top, 0);
            return {ErrorCode::kInternal,
                    std::string("no framebuffer to save clip levels in (") +
                        (forMask ? "a soft mask's content"
                                 : "clips nested deeper than " + std::to_string(kMaxClipDepth)) +
                        ")"};
        }
        saved.width = key.width;
        saved.height = key.height;
        saved.samples = key.samples;
    }
    blitDepthStencil(top.fbos[0], saved.fbo, top.key);
    saved.forMask = forMask;
    saved.depth = mClipDepth;
    ++mSavedClipCount;
    bindInstance(top, 0);
    return Status::ok();
}

Status GpuRendererImpl::saveClipLevels() {
    TESSERA_RETURN_IF_ERROR(saveDepthStencil(/*forMask=*/false));
    // Renumber over the whole tile: mark the samples at level k (inside every clip) in the
    // stencil; write level 0 where unmarked, then level 1 where marked, clearing the marks.
    const GlApi& gl = mContext->gl();
    const Program& p = mPrograms.rectStencil;
    gl.UseProgram(p.id);
    gl.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    gl.Disable(GL_BLEND);
    setRect(p, IntRect{0, 0, int32_t(mTileW), int32_t(mTileH)});
    markSamplesAbove(p, double(mClipDepth) - 0.5);
    writeLevelWhere(p, 0, 0, GL_KEEP);
    writeLevelWhere(p, 1, 1, GL_ZERO);
    mClipDepth = 1;
    return Status::ok();
}

void GpuRendererImpl::restoreClipLevels() {
    const FramebufferInstance& top = *mStack.back();
    const SavedClips& saved = mSavedClips[--mSavedClipCount];
    blitDepthStencil(saved.fbo, top.fbos[0], top.key);
    bindInstance(top, 0);
    mClipDepth = saved.depth;
}

void GpuRendererImpl::clearLayers(const FramebufferInstance& instance, const uint8_t* pixel) {
    const GlApi& gl = mContext->gl();
    const render::PixelLayout& layout = mGeometry->layout();
    const bool nchannel = render::isNChannel(layout.format);
    const uint32_t inks = nchannel ? 4 + uint32_t(layout.spots.size()) : 3u;
    auto sample = [&](uint32_t c) {
        const uint32_t v =
            mKey.deep ? uint32_t(reinterpret_cast<const uint16_t*>(pixel)[c]) : pixel[c];
        return float(v) / float(mSampleMax);
    };
    // Transparent: RGB 0; NChannel color 1 (no ink), alpha 0. Channels past the inks as that.
    const float none = nchannel ? 1.0f : 0.0f;
    gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    for (uint32_t f = 0; f < instance.fbos.size(); ++f) {
        bindInstance(instance, f);
        for (uint32_t i = 0; i < instance.layersOf(f); ++i) {
            const uint32_t layer = f * instance.layersPerFbo + i;
            float clear[4] = {none, none, none, 0.0f};
            if (pixel != nullptr) {
                for (uint32_t c = 0; c < 3; ++c)
                    if (layer * 3 + c < inks) clear[c] = sample(layer * 3 + c);
                clear[3] = sample(inks);
            }
            gl.ClearBufferfv(GL_COLOR, GLint(i), clear);
        }
    }
}

IntRect GpuRendererImpl::commandRect(uint32_t index) const {
    if (index < mGeometry->mainSize()) return tileRect(mBins.bounds(index));
    const scene::PreparedCommand& c = mGeometry->command(index);
    switch (c.tag) {
    case dl::CommandTag::kFillPath:
    case dl::CommandTag::kStrokePath:
    case dl::CommandTag::kFillShading:
    case dl::CommandTag::kDrawImage:
    case dl::CommandTag::kDrawImageMask:
    case dl::CommandTag::kPushClipPath:
    case dl::CommandTag::kPushClipStroke:
        return c.geometryBounds.isEmpty() ? IntRect{} : tileRect(c.geometryBounds);
    default: return IntRect{0, 0, int32_t(mTileW), int32_t(mTileH)};
    }
}

void GpuRendererImpl::copyLayers(const FramebufferInstance& from, const FramebufferInstance& to,
                                 const IntRect& r) {
    if (r.isEmpty()) return;
    const GLenum target =
        from.key.samples > 1 ? GL_TEXTURE_2D_MULTISAMPLE_ARRAY : GL_TEXTURE_2D_ARRAY;
    mContext->gl().CopyImageSubData(from.texture, target, 0, r.x0, r.y0, 0, to.texture, target, 0,
                                    r.x0, r.y0, 0, r.x1 - r.x0, r.y1 - r.y0,
                                    GLsizei(from.key.layers));
}

void GpuRendererImpl::bindLayers(const Program& p, U u, GLint unit,
                                 const FramebufferInstance& instance) {
    const GlApi& gl = mContext->gl();
    gl.ActiveTexture(GLenum(GL_TEXTURE0 + unit));
    gl.BindTexture(instance.key.samples > 1 ? GL_TEXTURE_2D_MULTISAMPLE_ARRAY : GL_TEXTURE_2D_ARRAY,
                   instance.texture);
    gl.Uniform1i(p[u], unit);
    gl.ActiveTexture(GL_TEXTURE0);
}

void GpuRendererImpl::unbindLayers(GLint unit, const FramebufferInstance& instance) {
    const GlApi& gl = mContext->gl();
    gl.ActiveTexture(GLenum(GL_TEXTURE0 + unit));
    gl.BindTexture(instance.key.samples > 1 ? GL_TEXTURE_2D_MULTISAMPLE_ARRAY : GL_TEXTURE_2D_ARRAY,
                   0);
    gl.ActiveTexture(GL_TEXTURE0);
}

void GpuRendererImpl::setRect(const Program& p, const IntRect& r) {
    const GlApi& gl = mContext->gl();
    gl.Uniform4f(p[U::kDevice], 0.0f, 0.0f, 2.0f / float(mTileW), 2.0f / float(mTileH));
    gl.Uniform4f(p[U::kRect], float(r.x0), float(r.y0), float(r.x1), float(r.y1));
}

void GpuRendererImpl::releaseTileState() {
    for (FramebufferInstance* i : mStack)
        mPool.release(i);
    mStack.clear();
    for (const OpenGroup& open : mGroups)
        for (FramebufferInstance* held : {open.alpha, open.initial, open.shape})
            if (held != nullptr) mPool.release(held);
    mGroups.clear();
    if (mPaperAlpha != nullptr) mPool.release(mPaperAlpha);
    mPaperAlpha = nullptr;
}

Status GpuRendererImpl::renderTile(uint32_t tile, const render::RenderTarget& target) {
    const GlApi& gl = mContext->gl();
    releaseTileState();
    auto base = mPool.acquire(mKey);
    if (!base) return base.status();
    mStack.assign(1, *base);
    mClipDepth = 0;
    mSavedClipCount = 0;

    gl.Viewport(0, 0, GLsizei(mTileW), GLsizei(mTileH));
    gl.Disable(GL_SCISSOR_TEST);
    gl.Enable(GL_DEPTH_TEST); // the clip levels
    gl.Disable(GL_CULL_FACE);
    gl.Enable(GL_STENCIL_TEST);
    gl.Disable(GL_BLEND);
    if (mGeometry->paperBackdrop()) {
        // The page group is non-isolated over opaque paper (P0 = 1 in every additive channel;
        // NChannel Y = 1): the tile starts as paper, with the page's group alpha beside.
        const GLfloat paper[4] = {1, 1, 1, 1};
        fillLayers(**base, paper);
        auto alpha = clearedInstance(alphaKey());
        if (!alpha) return alpha.status();
        mPaperAlpha = *alpha;
    } else {
        clearToTransparent(**base);
    }
    // Level 0 and winding 0 everywhere.
    gl.StencilMask(0xFF);
    gl.DepthMask(GL_TRUE);
    gl.ClearBufferfi(GL_DEPTH_STENCIL, 0, 0.0f, 0);
    gl.DepthMask(GL_FALSE);
    gl.BindVertexArray(mScene->vertexArray());

    for (uint32_t index : mBins.bin(tile))
        TESSERA_RETURN_IF_ERROR(drawCommand(index));
    if (mStack.size() != 1)
        return {ErrorCode::kInternal, "a group was left open at the end of a gpu tile"};
    TESSERA_RETURN_IF_ERROR(issueRead(target));
    releaseTileState();
    return Status::ok();
}

void GpuRendererImpl::stencilFans(uint32_t index, dl::FillRule rule, bool clipped) {
    const GlApi& gl = mContext->gl();
    const Program& p = mPrograms.path;
    gl.UseProgram(p.id);
    gl.Uniform4f(p[U::kDevice], float(mTileX), float(mTileY), 2.0f / float(mTileW),
                 2.0f / float(mTileH));
    gl.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    gl.Disable(GL_BLEND);
    // Only samples inside every clip (level k) count the winding: (k − ½)/256 <= stored.
    gl.Uniform1f(p[U::kDepth], levelDepth(double(mClipDepth) - 0.5));
    gl.DepthFunc(clipped ? GL_LEQUAL : GL_ALWAYS);
    gl.DepthMask(GL_FALSE);
    gl.StencilFunc(GL_ALWAYS, 0, 0xFF);
    gl.StencilMask(0xFF);
    if (rule == dl::FillRule::kEvenOdd) {
        gl.StencilOp(GL_KEEP, GL_KEEP, GL_INVERT);
    } else {
        gl.StencilOpSeparate(GL_FRONT, GL_KEEP, GL_KEEP, GL_INCR_WRAP);
        gl.StencilOpSeparate(GL_BACK, GL_KEEP, GL_KEEP, GL_DECR_WRAP);
    }
    bindInstance(*mStack.back(), 0);
    const GpuScene::Range& range = mScene->range(index);
    gl.DrawArrays(GL_TRIANGLES, GLint(range.first), GLsizei(range.count));
}

Result<FramebufferInstance*> GpuRendererImpl::clearedInstance(const FramebufferKey& key) {
    auto made = mPool.acquire(key);
    if (!made) return made.status();
    const float zero[4] = {0, 0, 0, 0};
    fillLayers(**made, zero);
    return made;
}

void GpuRendererImpl::fillLayers(const FramebufferInstance& instance, const float rgba[4]) {
    const GlApi& gl = mContext->gl();
    gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    for (uint32_t f = 0; f < instance.fbos.size(); ++f) {
        bindInstance(instance, f);
        for (uint32_t i = 0; i < instance.layersOf(f); ++i)
            gl.ClearBufferfv(GL_COLOR, GLint(i), rgba);
    }
}

void GpuRendererImpl::setLayerColors(const Program& p, const FramebufferInstance& instance,
                                     uint32_t f, const uint8_t* color) {
    // The working pixel: RGB r, g, b, a; NChannel the inks (complemented, premultiplied), then
    // alpha, which every layer repeats.
    const render::PixelLayout& layout = mGeometry->layout();
    const uint32_t inks =
        render::isNChannel(layout.format) ? 4 + uint32_t(layout.spots.size()) : 3u;
    auto sample = [&](uint32_t c) {
        uint32_t v = mKey.deep ? uint32_t(reinterpret_cast<const uint16_t*>(color)[c]) : color[c];
        return float(v) / float(mSampleMax);
    };
    float colors[8][4] = {};
    for (uint32_t i = 0; i < instance.layersOf(f); ++i) {
        const uint32_t layer = f * instance.layersPerFbo + i;
        for (uint32_t c = 0; c < 3; ++c) {
            const uint32_t ink = layer * 3 + c;
            colors[i][c] = ink < inks ? sample(ink) : 0.0f;
        }
        colors[i][3] = sample(inks);
    }
    mContext->gl().Uniform4fv(p[U::kColor], 8, &colors[0][0]);
}

void GpuRendererImpl::alphaPass(const Program& p, FramebufferInstance& alpha, bool replace,
                                bool resetStencil) {
    const GlApi& gl = mContext->gl();
    gl.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_TRUE);
    if (replace) {
        gl.Disable(GL_BLEND);
    } else {
        gl.Enable(GL_BLEND);
        gl.BlendEquation(GL_FUNC_ADD);
        gl.BlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA); // α ∪ αg = α + (1 − α)·αg
    }
    gl.StencilOp(GL_KEEP, GL_KEEP, resetStencil ? GL_ZERO : GL_KEEP);
    gl.Uniform1i(p[U::kFirstLayer], 0);
    gl.Uniform1i(p[U::kLayerCount], 1);
    bindInstance(alpha, 0);
    gl.DrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
}

Result<GLuint> GpuRendererImpl::aliasedCoverage(const IntRect& r) {
    const GlApi& gl = mContext->gl();
    auto made = clearedInstance(alphaKey());
    if (!made) return made.status();
    FramebufferInstance* samples = *made;
    // 1 at every sample where the winding is non-zero, which goes back to zero as it is read.
    const Program& p = mPrograms.paint;
    gl.UseProgram(p.id);
    setRect(p, r);
    gl.Uniform1i(p[U::kPaint], kPaintSolid);
    const float one[8][4] = {{1, 1, 1, 1}};
    gl.Uniform4fv(p[U::kColor], 8, &one[0][0]);
    gl.Uniform1i(p[U::kFirstLayer], 0);
    gl.Uniform1i(p[U::kLayerCount], 1);
    gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    gl.Disable(GL_BLEND);
    gl.DepthFunc(GL_ALWAYS);
    gl.DepthMask(GL_FALSE);
    gl.StencilFunc(GL_NOTEQUAL, 0, 0xFF);
    gl.StencilMask(0xFF);
    gl.StencilOp(GL_KEEP, GL_KEEP, GL_ZERO);
    bindInstance(*samples, 0);
    gl.DrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    // The MSAA resolve averages them: the covered fraction of each pixel.
    auto resolve = mPool.resolveTarget(mKey.width, mKey.height, mKey.deep);
    if (!resolve) {
        mPool.release(samples);
        return resolve.status();
    }
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, samples->fbos[0]);
    gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, (*resolve)->fbo);
    gl.BlitFramebuffer(r.x0, r.y0, r.x1, r.y1, r.x0, r.y0, r.x1, r.y1, GL_COLOR_BUFFER_BIT,
                       GL_NEAREST);
    mPool.release(samples);
    return (*resolve)->texture;
}

Result<FramebufferInstance*> GpuRendererImpl::drawMesh(const scene::MeshPaint& mesh) {
    const GlApi& gl = mContext->gl();
    auto buffer = mScene->meshBuffer(gl, mesh, mKey.layers);
    if (!buffer) return buffer.status();
    FramebufferKey key = mKey;
    key.samples = 1; // a value per pixel centre, as the CPU's
    auto made = clearedInstance(key);
    if (!made) return made.status();
    FramebufferInstance* layer = *made;
    const Program& p = mPrograms.mesh;
    gl.UseProgram(p.id);
    gl.Uniform4f(p[U::kDevice], float(mTileX), float(mTileY), 2.0f / float(mTileW),
                 2.0f / float(mTileH));
    gl.Uniform2f(p[U::kOrigin], float(mTileX), float(mTileY));
    gl.Uniform1i(p[U::kHasFunction], mesh.hasFunction() ? GL_TRUE : GL_FALSE);
    if (mesh.hasFunction()) {
        auto table =
            mScene->texture(gl, &mesh, mesh.table().data(), scene::MeshPaint::kTableEntries, 1,
                            mesh.pixelBytes(), false, mKey.layers, mKey.deep, mInfo.maxTextureSize);
        if (!table) {
            mPool.release(layer);
            return table.status();
        }
        gl.ActiveTexture(GL_TEXTURE0);
        gl.BindTexture(GL_TEXTURE_2D_ARRAY, table->id);
        gl.Uniform1i(p[U::kTexels], 0);
        gl.Uniform2i(p[U::kTexSize], GLint(table->width), GLint(table->height));
        gl.Uniform2f(p[U::kTableDomain], mesh.tableDomain()[0], mesh.tableDomain()[1]);
    }
    gl.Uniform1i(p[U::kHasBBox], mesh.hasBBox() ? GL_TRUE : GL_FALSE);
    const dl::Rect& b = mesh.bbox();
    gl.Uniform4f(p[U::kBBox], b.x0, b.y0, b.x1, b.y1);
    const dl::Affine& m = mesh.deviceToShading();
    gl.Uniform3f(p[U::kToShadingX], m.a, m.c, m.e);
    gl.Uniform3f(p[U::kToShadingY], m.b, m.d, m.f);
    gl.Disable(GL_DEPTH_TEST);
    gl.Disable(GL_STENCIL_TEST);
    gl.Disable(GL_BLEND);
    gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    gl.BindVertexArray(buffer->vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, buffer->vbo);
    const auto stride = GLsizei(buffer->floatsPerVertex * sizeof(float));
    for (uint32_t f = 0; f < layer->fbos.size(); ++f) {
        gl.Uniform1i(p[U::kFirstLayer], GLint(f * layer->layersPerFbo));
        gl.Uniform1i(p[U::kLayerCount], GLint(layer->layersOf(f)));
        // Attribute 1 + i: t, or the colors of this pass's layer i.
        for (uint32_t i = 0; i < 8; ++i) {
            const GLuint attribute = 1 + i;
            const bool used = mesh.hasFunction() ? i == 0 : i < layer->layersOf(f);
            if (!used) {
                gl.DisableVertexAttribArray(attribute);
                continue;
            }
            const size_t offset =
                mesh.hasFunction() ? 2 : 2 + 4 * size_t(f * layer->layersPerFbo + i);
            gl.EnableVertexAttribArray(attribute);
            gl.VertexAttribPointer(attribute, mesh.hasFunction() ? 1 : 4, GL_FLOAT, GL_FALSE,
                                   stride, reinterpret_cast<const void*>(offset * sizeof(float)));
        }
        bindInstance(*layer, f);
        gl.DrawArrays(GL_TRIANGLES, 0, GLsizei(buffer->vertices));
    }
    gl.BindBuffer(GL_ARRAY_BUFFER, 0);
    gl.BindVertexArray(mScene->vertexArray());
    gl.BindTexture(GL_TEXTURE_2D_ARRAY, 0);
    gl.Enable(GL_DEPTH_TEST);
    gl.Enable(GL_STENCIL_TEST);
    return layer;
}

Status GpuRendererImpl::cover(const IntRect& r, const scene::PreparedCommand& command,
                              GLuint aliasCoverage) {
    const GlApi& gl = mContext->gl();
    const FramebufferInstance& instance = *mStack.back();
    const bool nchannel = render::isNChannel(mGeometry->layout().format);
    const uint32_t inks = nchannel ? 4 + uint32_t(mGeometry->layout().spots.size()) : 3u;
    const OpenGroup* group = mGroups.empty() ? nullptr : &mGroups.back();
    const bool knockout = group != nullptr && group->knockout;
    // The backdrop the paint composites with, when fixed-function source-over will not do:
    // a knockout group's initial one (§11.4.6; none: transparent), or — for a blend mode other
    // than Normal (§11.3.5) — the layers under the cover, copied aside first. The pass then
    // writes the composite itself.
    // Overprint (§11.7.4) keeps some inks as they were: the pass composites itself too, and
    // in a knockout group keeps them from a copy of the surface (the backdrop there is the
    // group's initial one).
    FramebufferInstance* copy = nullptr;
    const FramebufferInstance* backdrop = knockout ? group->initial : nullptr;
    if (command.keepInks != 0 || (!knockout && command.blend != dl::BlendMode::kNormal)) {
        auto made = mPool.acquire(mKey);
        if (!made) return made.status();
        copy = *made;
        copyLayers(instance, *copy, r);
        if (!knockout) backdrop = copy;
    }
    const bool keepFromCopy = knockout && copy != nullptr;
    const bool composes = knockout || backdrop != nullptr;
    // A mesh shading is drawn first, into a layer of its own that the cover samples.
    if (const auto* mesh = command.image == dl::kNone ? dynamic_cast<const scene::MeshPaint*>(
                                                            mGeometry->paintSource(command.paint))
                                                      : nullptr) {
        auto layer = drawMesh(*mesh);
        if (!layer) {
            if (copy != nullptr) mPool.release(copy);
            return layer.status();
        }
        mPaintLayer = *layer;
    }
    const bool aliased = aliasCoverage != 0;
    const Program& plain = aliased ? mPrograms.paintAliased : mPrograms.paint;
    const Program& p = !composes ? plain
                       : mKey.samples > 1
                           ? (aliased ? mPrograms.paintBlendMsAliased : mPrograms.paintBlendMs)
                           : (aliased ? mPrograms.paintBlendAliased : mPrograms.paintBlend);
    // A solid paint's working pixel, or an image mask's color, as layer colors.
    const scene::ImagePaint* image =
        command.image != dl::kNone
            ? static_cast<const scene::ImagePaint*>(mGeometry->rowSource(command))
            : nullptr;
    const uint8_t* color = image ? (image->isMask() ? image->maskColor().data() : nullptr)
                           : mGeometry->paintSource(command.paint)
                               ? nullptr
                               : mGeometry->color(command.paint);
    auto use = [&](const Program& program) -> Status {
        gl.UseProgram(program.id);
        setRect(program, r);
        gl.Uniform2f(program[U::kOrigin], float(mTileX), float(mTileY));
        gl.Uniform1f(program[U::kMax], float(mSampleMax));
        gl.Uniform1f(program[U::kDepth],
                     aliasCoverage != 0 ? levelDepth(double(mClipDepth) - 0.5) : 0.0f);
        gl.Uniform1i(program[U::kAliasCoverage], 2);
        return setPaint(program, command);
    };
    auto done = [&](Status status) {
        gl.BindTexture(GL_TEXTURE_2D_ARRAY, 0);
        if (copy != nullptr) mPool.release(copy);
        if (mPaintLayer != nullptr) mPool.release(mPaintLayer);
        mPaintLayer = nullptr;
        if (aliasCoverage != 0) {
            gl.ActiveTexture(GL_TEXTURE2);
            gl.BindTexture(GL_TEXTURE_2D_ARRAY, 0);
            gl.ActiveTexture(GL_TEXTURE0);
            gl.Enable(GL_STENCIL_TEST);
        }
        return status;
    };
    // Passes where the winding is non-zero (so inside the clip); the last one zeroes it. An
    // aliased paint's passes test its coverage (in the shader) and the clip level instead.
    gl.DepthMask(GL_FALSE);
    gl.StencilMask(0xFF);
    if (aliasCoverage != 0) {
        gl.Disable(GL_STENCIL_TEST);
        gl.DepthFunc(GL_LEQUAL); // samples at level k, inside every clip
        gl.ActiveTexture(GL_TEXTURE2);
        gl.BindTexture(GL_TEXTURE_2D_ARRAY, aliasCoverage);
        gl.ActiveTexture(GL_TEXTURE0);
    } else {
        gl.DepthFunc(GL_ALWAYS);
        gl.StencilFunc(GL_NOTEQUAL, 0, 0xFF);
    }
    // The group alpha the surface keeps takes the paint's alpha first (the plain program's
    // output alpha is the source's): united, or in a knockout group replaced.
    if (FramebufferInstance* alpha = topAlpha()) {
        if (Status s = use(plain); !s.isOk()) return done(s);
        if (color != nullptr) setLayerColors(plain, *alpha, 0, color);
        alphaPass(plain, *alpha, knockout, /*resetStencil=*/false);
    }
    // A group that keeps its shape takes the paint's coverage (1 at every sample it covers).
    if (group != nullptr && group->shape != nullptr) {
        if (Status s = use(plain); !s.isOk()) return done(s);
        gl.Uniform1i(plain[U::kPaint], kPaintSolid);
        const float one[8][4] = {{1, 1, 1, 1}};
        gl.Uniform4fv(plain[U::kColor], 8, &one[0][0]);
        alphaPass(plain, *group->shape, /*replace=*/true, /*resetStencil=*/false);
    }
    if (Status s = use(p); !s.isOk()) return done(s);
    gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    if (composes) {
        gl.Disable(GL_BLEND);
        if (backdrop != nullptr) bindLayers(p, U::kBackdrop, 1, *backdrop);
        gl.Uniform1i(p[U::kBackdrop], 1);
        gl.Uniform1i(p[U::kClearBackdrop], backdrop == nullptr ? GL_TRUE : GL_FALSE);
        gl.Uniform1i(p[U::kBlend], GLint(command.blend));
        gl.Uniform1i(p[U::kInks], GLint(inks));
        gl.Uniform1i(p[U::kComplemented], nchannel ? GL_TRUE : GL_FALSE);
        gl.Uniform2ui(p[U::kKeepInks], GLuint(command.keepInks & 0xFFFFFFFFu),
                      GLuint(command.keepInks >> 32));
        gl.Uniform1i(p[U::kKeepFromCurrent], keepFromCopy ? GL_TRUE : GL_FALSE);
        gl.Uniform1i(p[U::kCurrent], 3);
        if (keepFromCopy) bindLayers(p, U::kCurrent, 3, *copy);
    } else {
        gl.Enable(GL_BLEND);
        gl.BlendEquation(GL_FUNC_ADD);
        gl.BlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA); // premultiplied source-over (PDF §11.3.3)
    }
    for (uint32_t f = 0; f < instance.fbos.size(); ++f) {
        const bool last = f + 1 == instance.fbos.size();
        gl.StencilOp(GL_KEEP, GL_KEEP, last ? GL_ZERO : GL_KEEP);
        gl.Uniform1i(p[U::kFirstLayer], GLint(f * instance.layersPerFbo));
        gl.Uniform1i(p[U::kLayerCount], GLint(instance.layersOf(f)));
        if (color != nullptr) setLayerColors(p, instance, f, color);
        bindInstance(instance, f);
        gl.DrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    }
    if (backdrop != nullptr) unbindLayers(1, *backdrop);
    if (keepFromCopy) unbindLayers(3, *copy);
    return done(Status::ok());
}

GpuScene::Window GpuRendererImpl::imageWindow(const dl::Affine& deviceToTexel, uint32_t width,
                                              uint32_t height) const {
    // The tile and a pixel round it.
    const dl::Rect t = deviceToTexel.mapRect({float(mTileX) - 1, float(mTileY) - 1,
                                              float(mTileX) + float(mTileW) + 1,
                                              float(mTileY) + float(mTileH) + 1});
    // Bicubic reaches two texels beyond the one a sample falls in; one more for rounding.
    constexpr double kReach = 3;
    auto clampTo = [](double v, uint32_t n) { return uint32_t(std::clamp(v, 0.0, double(n))); };
    GpuScene::Window window{
        clampTo(std::floor(t.x0 - kReach), width), clampTo(std::floor(t.y0 - kReach), height),
        clampTo(std::ceil(t.x1 + kReach), width), clampTo(std::ceil(t.y1 + kReach), height)};
    // An empty window (the tile sees none of the image) still needs a texel to bind.
    if (window.x1 == window.x0) window.x0 == 0 ? ++window.x1 : --window.x0;
    if (window.y1 == window.y0) window.y0 == 0 ? ++window.y1 : --window.y0;
    return window;
}

Status GpuRendererImpl::setPaint(const Program& p, const scene::PreparedCommand& command) {
    const GlApi& gl = mContext->gl();
    auto rows = [&](U x, U y, const dl::Affine& m) {
        gl.Uniform3f(p[x], m.a, m.c, m.e);
        gl.Uniform3f(p[y], m.b, m.d, m.f);
    };
    auto bind = [&](const void* source, const std::vector<uint8_t>& texels, uint32_t width,
                    uint32_t height, uint32_t pixelBytes, bool mask,
                    const GpuScene::Window* window = nullptr) -> Status {
        auto t = mScene->texture(gl, source, texels.data(), width, height, pixelBytes, mask,
                                 mKey.layers, mKey.deep, mInfo.maxTextureSize, window);
        if (!t) return t.status();
        gl.ActiveTexture(GL_TEXTURE0);
        gl.BindTexture(GL_TEXTURE_2D_ARRAY, t->id);
        gl.Uniform1i(p[U::kTexels], 0);
        gl.Uniform2i(p[U::kTexSize], GLint(t->width), GLint(t->height));
        return Status::ok();
    };
    if (command.image != dl::kNone) {
        const auto* image = static_cast<const scene::ImagePaint*>(mGeometry->rowSource(command));
        gl.Uniform1i(p[U::kPaint], image->isMask() ? kPaintImageMask : kPaintImage);
        gl.Uniform1i(p[U::kFilter], GLint(image->filter()));
        const uint32_t w = image->textureWidth(), h = image->textureHeight();
        dl::Affine toTexel = image->deviceToTexel();
        std::optional<GpuScene::Window> window;
        if (w > mInfo.maxTextureSize || h > mInfo.maxTextureSize) {
            // Over the texture limit: upload the texels this tile samples, the tile (and a
            // pixel round it) mapped into the image with the widest filter's reach, and sample
            // them from the window's origin. Clamping at the window's sides is then clamping
            // at the image's, where the window reaches them, and never happens elsewhere.
            window = imageWindow(toTexel, w, h);
            toTexel.e -= float(window->x0);
            toTexel.f -= float(window->y0);
        }
        rows(U::kToTexelX, U::kToTexelY, toTexel);
        return bind(image, image->texels(), w, h, image->pixelBytes(), image->isMask(),
                    window ? &*window : nullptr);
    }
    if (const scene::ShadingPaint* shading = mGeometry->shading(command.paint)) {
        using Kind = scene::ShadingPaint::Kind;
        gl.Uniform1i(p[U::kPaint], kPaintShading);
        static_assert(int(Kind::kFunction) == 0 && int(Kind::kAxial) == 1 &&
                      int(Kind::kRadial) == 2); // paint.frag's kFunction, kAxial, kRadial
        gl.Uniform1i(p[U::kShadingKind], GLint(shading->kind()));
        rows(U::kToShadingX, U::kToShadingY, shading->deviceToShading());
        const auto& k = shading->coords();
        gl.Uniform3f(p[U::kCoords0], k[0], k[1], k[2]);
        gl.Uniform3f(p[U::kCoords1], k[3], k[4], k[5]);
        gl.Uniform2i(p[U::kExtend], shading->extend()[0], shading->extend()[1]);
        gl.Uniform1i(p[U::kHasBBox], shading->hasBBox());
        const dl::Rect& b = shading->bbox();
        gl.Uniform4f(p[U::kBBox], b.x0, b.y0, b.x1, b.y1);
        rows(U::kToDomainX, U::kToDomainY, shading->shadingToDomain());
        const auto& d = shading->domain();
        gl.Uniform4f(p[U::kDomain], d[0], d[1], d[2], d[3]);
        const uint32_t n = shading->tableSize();
        const bool function = shading->kind() == Kind::kFunction;
        return bind(shading, shading->table(), n, function ? n : 1, shading->pixelBytes(), false);
    }
    if (mPaintLayer != nullptr) {
        gl.Uniform1i(p[U::kPaint], kPaintLayer);
        bindLayers(p, U::kTexels, 0, *mPaintLayer);
        gl.Uniform2i(p[U::kTexSize], GLint(mPaintLayer->key.width), GLint(mPaintLayer->key.height));
        return Status::ok();
    }
    if (const auto* period =
            dynamic_cast<const scene::PatternPeriod*>(mGeometry->paintSource(command.paint))) {
        gl.Uniform1i(p[U::kPaint], kPaintPattern);
        rows(U::kToTexelX, U::kToTexelY, period->deviceToPeriod());
        return bind(period, period->texels(), period->width(), period->height(),
                    period->pixelBytes(), false);
    }
    gl.Uniform1i(p[U::kPaint], kPaintSolid);
    return Status::ok();
}

Status GpuRendererImpl::drawCommand(uint32_t index) {
    const GlApi& gl = mContext->gl();
    const scene::PreparedCommand& c = mGeometry->command(index);
    const IntRect r = commandRect(index);
    switch (c.tag) {
    case dl::CommandTag::kFillPath:
    case dl::CommandTag::kStrokePath:
    case dl::CommandTag::kFillShading:
    case dl::CommandTag::kDrawImage:
    case dl::CommandTag::kDrawImageMask: {
        // An image command without an ImagePaint paints nothing (nothing marks, e.g. a
        // Separation "None"); so does a fill without a paint.
        const bool isImage =
            c.tag == dl::CommandTag::kDrawImage || c.tag == dl::CommandTag::kDrawImageMask;
        if (r.isEmpty() || (isImage ? c.image == dl::kNone : c.paint == dl::kNone))
            return Status::ok();
        // An aliased paint (shape-rendering crispEdges, PDF /AntiAlias false) keeps the
        // clip's antialiasing: its fans count everywhere, the clip is tested at the cover.
        const bool aliased = c.aliased && mKey.samples > 1;
        stencilFans(index, c.rule, /*clipped=*/!aliased);
        if (!aliased) return cover(r, c);
        auto coverage = aliasedCoverage(r);
        if (!coverage) return coverage.status();
        return cover(r, c, *coverage);
    }
    case dl::CommandTag::kPushClipPath:
    case dl::CommandTag::kPushClipStroke: {
        if (mClipDepth == kMaxClipDepth) TESSERA_RETURN_IF_ERROR(saveClipLevels());
        stencilFans(index, c.rule);
        // Samples inside the path (winding ≠ 0, so at level k) go up to level k + 1; the rest
        // of level k stays, now outside the clip. The winding goes back to zero.
        const Program& p = mPrograms.rectStencil;
        gl.UseProgram(p.id);
        setRect(p, r);
        gl.Uniform1f(p[U::kDepth], levelDepth(mClipDepth + 1));
        gl.DepthFunc(GL_ALWAYS);
        gl.DepthMask(GL_TRUE);
        gl.StencilFunc(GL_NOTEQUAL, 0, 0xFF);
        gl.StencilOp(GL_KEEP, GL_KEEP, GL_ZERO);
        if (!r.isEmpty()) gl.DrawArrays(GL_TRIANGLE_STRIP, 0, 4);
        gl.DepthMask(GL_FALSE);
        ++mClipDepth;
        return Status::ok();
    }
    case dl::CommandTag::kPopClip: {
        if (mClipDepth == 0) return {ErrorCode::kInternal, "a clip pop without a push on the gpu"};
        // Level 1 of a saved run is level kMaxClipDepth of the run before: back to that (a run
        // saved for a soft mask's content ends with the content instead).
        if (mClipDepth == 1 && mSavedClipCount > 0 && !mSavedClips[mSavedClipCount - 1].forMask)
            restoreClipLevels();
        // Every sample at the popped level k + 1 lies inside that clip's bounds. Two passes over
        // them: mark the samples above level k + ½ in the stencil, then write level k where
        // marked (a fragment's depth is both what it tests and what it writes).
        const Program& p = mPrograms.rectStencil;
        gl.UseProgram(p.id);
        gl.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
        gl.Disable(GL_BLEND);
        setRect(p, r);
        bindInstance(*mStack.back(), 0);
        --mClipDepth;
        if (r.isEmpty()) return Status::ok();
        markSamplesAbove(p, double(mClipDepth) + 0.5);
        writeLevelWhere(p, mClipDepth, 1, GL_ZERO);
        return Status::ok();
    }
    case dl::CommandTag::kBeginGroup: return beginGroup(index, r);
    case dl::CommandTag::kEndGroup: return endGroup(r);
    default:
        return {ErrorCode::kUnsupported, std::string("command ") + std::to_string(index) + " (" +
                                             dl::commandTagName(c.tag) +
                                             ") is not drawn by the gpu backend yet (issue #5)"};
    }
}

Result<FramebufferInstance*> GpuRendererImpl::renderSoftMask(uint32_t index) {
    const GlApi& gl = mContext->gl();
    const scene::PreparedSoftMask& mask = mGeometry->softMask(index);
    auto made = mPool.acquire(mKey);
    if (!made) return made.status();
    FramebufferInstance* layer = *made;
    // The mask's group is drawn like a page of its own (§11.6.5.2): the clip levels in force
    // are set aside and every sample starts at level 0, inside no clip.
    if (Status saved = saveDepthStencil(/*forMask=*/true); !saved.isOk()) {
        mPool.release(layer);
        return saved;
    }
    mStack.push_back(layer); // released with the stack if drawing fails
    bindInstance(*layer, 0);
    gl.StencilMask(0xFF);
    gl.DepthMask(GL_TRUE);
    gl.ClearBufferfi(GL_DEPTH_STENCIL, 0, 0.0f, 0);
    gl.DepthMask(GL_FALSE);
    mClipDepth = 0;
    // An alpha mask starts transparent, a luminosity mask as its opaque backdrop color BC.
    clearLayers(*layer, mask.kind == dl::SoftMaskKind::kAlpha ? nullptr : mask.backdrop.data());
    // Nor does the group the mask belongs to, or any around it, reach into its content: the
    // content's root is an isolated surface of its own (no group alpha, shape or knockout).
    mGroups.push_back(OpenGroup{});
    const size_t groups = mGroups.size();
    for (uint32_t i = mask.first; i < mask.first + mask.count; ++i)
        if (!mGeometry->command(i).elided) TESSERA_RETURN_IF_ERROR(drawCommand(i));
    if (mStack.back() != layer || mClipDepth != 0 || mGroups.size() != groups)
        return Status(ErrorCode::kInternal, "a soft mask's content left a group or clip open");
    mGroups.pop_back();
    mStack.pop_back();
    restoreClipLevels();
    return layer;
}

Status GpuRendererImpl::beginGroup(uint32_t index, const IntRect& r) {
    // A non-trivial group (trivial ones are elided from the bins): a layer of its own, sharing
    // the tile's stencil. An isolated group starts transparent. A non-isolated one starts as a
    // copy of its backdrop and keeps its own alpha beside (§11.4.8); the planner marks it so
    // only when something in it blends with that backdrop (GroupPlanner: otherwise the two
    // agree). A knockout group's elements composite with its initial backdrop (§11.4.6).
    // Inside a knockout group every element, a nested group too, starts from the knockout
    // group's initial backdrop (§11.4.6): its copy, or transparent; and keeps its shape.
    const scene::PreparedCommand& c = mGeometry->command(index);
    const OpenGroup* enclosing = mGroups.empty() ? nullptr : &mGroups.back();
    const FramebufferInstance* backdrop =
        enclosing != nullptr && enclosing->knockout ? enclosing->initial : mStack.back();
    auto layer = mPool.acquire(mKey);
    if (!layer) return layer.status();
    mStack.push_back(*layer); // released with the stack if what follows fails
    OpenGroup open{float(c.opacity) / 255.0f, c.blend, c.softMask, c.knockout};
    auto startFrom = [&](FramebufferInstance& target) {
        if (backdrop != nullptr)
            copyLayers(*backdrop, target, r);
        else
            clearToTransparent(target);
    };
    auto release = [&] {
        for (FramebufferInstance* held : {open.alpha, open.initial, open.shape})
            if (held != nullptr) mPool.release(held);
    };
    if (c.nonIsolated) {
        startFrom(**layer);
        auto alpha = clearedInstance(alphaKey());
        if (!alpha) return alpha.status();
        open.alpha = *alpha;
        if (c.knockout) {
            auto initial = mPool.acquire(mKey);
            if (!initial) {
                release();
                return initial.status();
            }
            open.initial = *initial;
            startFrom(*open.initial);
        }
    } else {
        clearToTransparent(**layer);
    }
    if (c.keepsShape) {
        auto shape = clearedInstance(alphaKey());
        if (!shape) {
            release();
            return shape.status();
        }
        open.shape = *shape;
    }
    mGroups.push_back(open);
    return Status::ok();
}

void GpuRendererImpl::setComposite(const Program& p, const IntRect& r, const OpenGroup& open,
                                   const FramebufferInstance& group,
                                   const FramebufferInstance* mask, bool knockoutShape) {
    const GlApi& gl = mContext->gl();
    const render::PixelLayout& layout = mGeometry->layout();
    const bool nchannel = render::isNChannel(layout.format);
    gl.UseProgram(p.id);
    setRect(p, r);
    bindLayers(p, U::kLayers, 0, group);
    // Samplers without a texture of their own still name one of their type (unread).
    bindLayers(p, U::kMask, 1, mask != nullptr ? *mask : group);
    bindLayers(p, U::kGroupAlpha, 3, open.alpha != nullptr ? *open.alpha : group);
    bindLayers(p, U::kGroupShape, 4, open.shape != nullptr ? *open.shape : group);
    gl.Uniform1i(p[U::kNonIsolated], open.alpha != nullptr ? GL_TRUE : GL_FALSE);
    gl.Uniform1i(p[U::kKnockoutShape], knockoutShape ? GL_TRUE : GL_FALSE);
    gl.Uniform1i(p[U::kShapeOnly], GL_FALSE);
    gl.Uniform1i(p[U::kClearBackdrop], GL_FALSE);
    gl.Uniform1f(p[U::kOpacity], open.opacity);
    gl.Uniform1i(p[U::kComplemented], nchannel ? GL_TRUE : GL_FALSE);
    gl.Uniform1i(p[U::kBlend], GLint(open.blend));
    gl.Uniform1i(p[U::kInks], GLint(nchannel ? 4 + uint32_t(layout.spots.size()) : 3u));
    gl.Uniform2ui(p[U::kKeepInks], 0, 0);
    const scene::PreparedSoftMask* soft =
        mask != nullptr ? &mGeometry->softMask(open.softMask) : nullptr;
    gl.Uniform1i(p[U::kMaskKind], soft ? GLint(soft->kind) + 1 : 0);
    const bool transfer = soft != nullptr && soft->transfer.size() == 256;
    gl.Uniform1i(p[U::kHasTransfer], transfer ? GL_TRUE : GL_FALSE);
    if (transfer) gl.Uniform1fv(p[U::kTransfer], 256, soft->transfer.data());
}

Status GpuRendererImpl::endGroup(const IntRect& r) {
    if (mStack.size() < 2 || mGroups.empty())
        return {ErrorCode::kInternal, "a group end without a begin on the gpu"};
    const GlApi& gl = mContext->gl();
    FramebufferInstance* group = mStack.back();
    const OpenGroup open = mGroups.back();
    mGroups.pop_back();
    FramebufferInstance* mask = nullptr;
    FramebufferInstance* backdrop = nullptr;
    auto done = [&](Status status) {
        for (FramebufferInstance* held :
             {group, mask, backdrop, open.alpha, open.initial, open.shape})
            if (held != nullptr) mPool.release(held);
        return status;
    };
    // What the group's result is scaled by (§11.6.5.2) is drawn while its layer is held.
    if (open.softMask != dl::kNone && !r.isEmpty()) {
        auto made = renderSoftMask(open.softMask);
        if (!made) {
            // The group's and the mask's layers are released with the stack.
            for (FramebufferInstance* held : {open.alpha, open.initial, open.shape})
                if (held != nullptr) mPool.release(held);
            return made.status();
        }
        mask = *made;
    }
    mStack.pop_back();
    if (r.isEmpty()) return done(Status::ok());
    const FramebufferInstance& parent = *mStack.back();
    const OpenGroup* enclosing = mGroups.empty() ? nullptr : &mGroups.back();
    // The group as an element of a knockout group (§11.4.6) composites with that group's
    // initial backdrop (its copy, or transparent) where its shape is, replacing what is there.
    // Otherwise a group blend mode reads the parent under the group, and a non-isolated group
    // removes it (P0, unchanged since the group began): copied aside, as for a paint.
    const bool intoKnockout = enclosing != nullptr && enclosing->knockout;
    const FramebufferInstance* under = intoKnockout ? enclosing->initial : nullptr;
    if (!intoKnockout && (open.blend != dl::BlendMode::kNormal || open.alpha != nullptr)) {
        auto copy = mPool.acquire(mKey);
        if (!copy) return done(copy.status());
        backdrop = *copy;
        copyLayers(parent, *backdrop, r);
        under = backdrop;
    }
    const bool composes = intoKnockout || under != nullptr;
    const bool multisample = group->key.samples > 1;
    const Program& plain = multisample ? mPrograms.compositeMs : mPrograms.composite;
    const Program& p = !composes     ? plain
                       : multisample ? mPrograms.compositeBlendMs
                                     : mPrograms.compositeBlend;
    gl.Disable(GL_STENCIL_TEST); // the contents were clipped when drawn
    gl.DepthFunc(GL_ALWAYS);
    gl.DepthMask(GL_FALSE);
    // The parent's own group alpha (a non-isolated parent's, or the paper's) takes the alpha
    // of this group's result: united, or in a knockout group replaced where its shape is.
    if (FramebufferInstance* parentAlpha = topAlpha()) {
        setComposite(plain, r, open, *group, mask, intoKnockout);
        alphaPass(plain, *parentAlpha, /*replace=*/intoKnockout, /*resetStencil=*/false);
    }
    // A parent that keeps its shape (deeper inside a knockout group) unites this one's.
    if (enclosing != nullptr && enclosing->shape != nullptr && open.shape != nullptr) {
        setComposite(plain, r, open, *group, mask, false);
        gl.Uniform1i(plain[U::kShapeOnly], GL_TRUE);
        alphaPass(plain, *enclosing->shape, /*replace=*/false, /*resetStencil=*/false);
    }
    setComposite(p, r, open, *group, mask, intoKnockout);
    gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    if (composes) {
        gl.Disable(GL_BLEND);
        if (under != nullptr) bindLayers(p, U::kBackdrop, 2, *under);
        gl.Uniform1i(p[U::kBackdrop], 2);
        gl.Uniform1i(p[U::kClearBackdrop], under == nullptr ? GL_TRUE : GL_FALSE);
    } else {
        gl.Enable(GL_BLEND);
        gl.BlendEquation(GL_FUNC_ADD);
        gl.BlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    }
    for (uint32_t f = 0; f < parent.fbos.size(); ++f) {
        gl.Uniform1i(p[U::kFirstLayer], GLint(f * parent.layersPerFbo));
        gl.Uniform1i(p[U::kLayerCount], GLint(parent.layersOf(f)));
        bindInstance(parent, f);
        gl.DrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    }
    for (GLint unit : {0, 1, 3, 4})
        unbindLayers(unit, *group);
    if (under != nullptr) unbindLayers(2, *under);
    gl.Enable(GL_STENCIL_TEST);
    return done(Status::ok());
}

Status GpuRendererImpl::issueRead(const render::RenderTarget& target) {
    const GlApi& gl = mContext->gl();
    const FramebufferInstance& base = *mStack[0];
    const uint32_t layerBytes = mTileW * mTileH * (mKey.deep ? 8u : 4u);
    const bool paper = mPaperAlpha != nullptr;
    const uint32_t reads = mKey.layers + (paper ? 1u : 0u);
    const size_t total = size_t(layerBytes) * reads;
    PendingRead& read = mReads[mNextRead];
    mNextRead = (mNextRead + 1) % uint32_t(mReads.size());
    if (read.active) TESSERA_RETURN_IF_ERROR(finishRead(read, target));
    gl.BindBuffer(GL_PIXEL_PACK_BUFFER, read.buffer);
    gl.BufferData(GL_PIXEL_PACK_BUFFER, GLsizeiptr(total), nullptr, GL_STREAM_READ);
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    const ResolveTarget* resolve = nullptr;
    if (mKey.samples > 1) {
        auto made = mPool.resolveTarget(mKey.width, mKey.height, mKey.deep);
        if (!made) return made.status();
        resolve = *made;
    }
    const GLenum type = mKey.deep ? GL_UNSIGNED_SHORT : GL_UNSIGNED_BYTE;
    for (uint32_t layer = 0; layer < reads; ++layer) {
        const uint32_t f = layer / base.layersPerFbo, attachment = layer % base.layersPerFbo;
        gl.BindFramebuffer(GL_READ_FRAMEBUFFER,
                           layer < mKey.layers ? base.fbos[f] : mPaperAlpha->fbos[0]);
        gl.ReadBuffer(layer < mKey.layers ? GL_COLOR_ATTACHMENT0 + attachment
                                          : GL_COLOR_ATTACHMENT0);
        if (resolve != nullptr) {
            // MSAA resolve (box filter of the samples) before readback.
            gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve->fbo);
            gl.BlitFramebuffer(0, 0, GLint(mTileW), GLint(mTileH), 0, 0, GLint(mTileW),
                               GLint(mTileH), GL_COLOR_BUFFER_BIT, GL_NEAREST);
            gl.BindFramebuffer(GL_READ_FRAMEBUFFER, resolve->fbo);
            gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
        }
        gl.ReadPixels(0, 0, GLint(mTileW), GLint(mTileH), GL_RGBA, type,
                      reinterpret_cast<void*>(uintptr_t(layer) * layerBytes));
    }
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    gl.BindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    read.fence = gl.FenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0);
    gl.Flush(); // the fence must reach the GPU before a wait on it can end
    read.active = true;
    read.targetX = mTargetX;
    read.targetY = mTargetY;
    read.width = mTileW;
    read.height = mTileH;
    read.paper = paper;
    return Status::ok();
}

Status GpuRendererImpl::finishReads(const render::RenderTarget& target) {
    // In issue order: the older read first.
    for (uint32_t i = 0; i < mReads.size(); ++i) {
        PendingRead& read = mReads[(mNextRead + i) % mReads.size()];
        if (read.active) TESSERA_RETURN_IF_ERROR(finishRead(read, target));
    }
    return Status::ok();
}

void GpuRendererImpl::dropReads() {
    for (PendingRead& read : mReads) {
        if (read.fence != nullptr && mContext) mContext->gl().DeleteSync(read.fence);
        read.fence = nullptr;
        read.active = false;
    }
}

Status GpuRendererImpl::finishRead(PendingRead& read, const render::RenderTarget& target) {
    const GlApi& gl = mContext->gl();
    read.active = false;
    if (read.fence != nullptr) {
        // A lost context never signals: the wait is bounded, and health() says why.
        const GLenum waited = gl.ClientWaitSync(read.fence, GL_SYNC_FLUSH_COMMANDS_BIT,
                                                GLuint64(10) * 1000 * 1000 * 1000);
        gl.DeleteSync(read.fence);
        read.fence = nullptr;
        if (waited == GL_TIMEOUT_EXPIRED || waited == GL_WAIT_FAILED)
            return {ErrorCode::kInternal, "a GPU tile readback did not complete in 10 s"};
    }
    const uint32_t w = read.width, h = read.height;
    const size_t layerBytes = size_t(w) * h * (mKey.deep ? 8u : 4u);
    const size_t total = layerBytes * (mKey.layers + (read.paper ? 1u : 0u));
    gl.BindBuffer(GL_PIXEL_PACK_BUFFER, read.buffer);
    const void* mapped =
        gl.MapBufferRange(GL_PIXEL_PACK_BUFFER, 0, GLsizeiptr(total), GL_MAP_READ_BIT);
    if (mapped == nullptr) {
        gl.BindBuffer(GL_PIXEL_PACK_BUFFER, 0);
        return {ErrorCode::kInternal, "the GPU readback buffer could not be mapped"};
    }
    const auto* pixels = static_cast<const uint8_t*>(mapped);
    // On paper, the page group's alpha αg (the A of the plane after the layers): the paper is
    // removed (§11.4.8), Pg = Pn − (1 − αg)·1 with alpha αg; NChannel's stored Y = Pg + (1 − αg)
    // is Pn again, so only its alpha changes.
    const uint8_t* paperAlpha = read.paper ? pixels + layerBytes * mKey.layers : nullptr;
    if (!render::isNChannel(target.format)) {
        for (uint32_t y = 0; y < h; ++y) {
            uint8_t* out = target.row(uint32_t(read.targetY) + y) + size_t(read.targetX) * 4;
            std::memcpy(out, pixels + size_t(y) * w * 4, size_t(w) * 4);
            if (paperAlpha != nullptr)
                for (uint32_t x = 0; x < w; ++x) {
                    uint8_t* px = out + size_t(x) * 4;
                    const int ag = paperAlpha[(size_t(y) * w + x) * 4 + 3];
                    for (uint32_t c = 0; c < 3; ++c)
                        px[c] = uint8_t(std::clamp(int(px[c]) - (255 - ag), 0, ag));
                    px[3] = uint8_t(ag);
                }
            if (const render::DisplayTransform* display = mGeometry->display())
                display->apply(out, w);
        }
    } else {
        // Layer l holds inks 3l..3l+2 complemented (Y = 1 − α·ink) and alpha: the target's
        // premultiplied ink is 1 − Y (paper §5.1: the complement undone at readback).
        const uint32_t inks = 4 + uint32_t(target.spots.size());
        const uint32_t channels = inks + 1;
        auto convert = [&](auto sampleType) {
            using T = decltype(sampleType);
            const T max = T(mSampleMax);
            const T* layers = reinterpret_cast<const T*>(pixels);
            const T* alphas = reinterpret_cast<const T*>(paperAlpha);
            const size_t layerSamples = size_t(w) * h * 4;
            for (uint32_t y = 0; y < h; ++y) {
                T* out = reinterpret_cast<T*>(target.row(uint32_t(read.targetY) + y)) +
                         size_t(read.targetX) * channels;
                for (uint32_t x = 0; x < w; ++x, out += channels) {
                    const size_t at = (size_t(y) * w + x) * 4;
                    for (uint32_t c = 0; c < inks; ++c)
                        out[c] = T(max - layers[(c / 3) * layerSamples + at + c % 3]);
                    out[inks] = alphas != nullptr ? alphas[at + 3] : layers[at + 3];
                }
            }
        };
        if (mKey.deep)
            convert(uint16_t{});
        else
            convert(uint8_t{});
    }
    gl.UnmapBuffer(GL_PIXEL_PACK_BUFFER);
    gl.BindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    return Status::ok();
}

} // namespace

Result<std::unique_ptr<GpuRenderer>> createGpuRenderer(const GpuConfig& config) {
    auto renderer = std::make_unique<GpuRendererImpl>(config);
    TESSERA_RETURN_IF_ERROR(renderer->start());
    return std::unique_ptr<GpuRenderer>(std::move(renderer));
}

} // namespace tessera::gpu
