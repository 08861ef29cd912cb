#pragma once
/// \file
/// The GPU backend's renderer (GpuRendererImpl), shared by its source files: gpu_renderer.cpp
/// (context, tiles, stencil-then-cover, paints), gpu_clips.cpp (clip levels set aside),
/// gpu_transparency.cpp (groups, knockout, soft masks) and gpu_readback.cpp (fenced PBOs).

#include "egl_context.h"
#include "framebuffer_pool.h"
#include "gpu_scene.h"
#include "programs.h"
#include "tessera/cpu/pattern_painter.h"
#include "tessera/gpu/gpu_renderer.h"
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

namespace tessera::gpu::detail {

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
inline float levelDepth(double level) { return float(std::max(0.0, level) / 256.0); }

/// What this backend draws: everything the scene prepares (scene::checkSupported()), tiling
/// patterns included.
inline Status checkGpuSupported(const dl::DisplayList& list) {
    return scene::checkSupported(list, render::BackendKind::kGpu, /*drawsPatterns=*/true);
}

/// True when some command of `geometry` blends with a mode other than Normal or is masked: its
/// render needs an instance beyond the group nesting (a backdrop copy, a mask's group).
inline bool readsBackdrops(const scene::SceneGeometry& geometry) {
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
inline uint32_t layersFor(render::PixelFormat format, size_t spots) {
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

} // namespace tessera::gpu::detail
