// The GPU backend: context, warm state, tiles, stencil-then-cover, paints (gpu_renderer_impl.h).
#include "gpu_renderer_impl.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace tessera::gpu::detail {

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

} // namespace tessera::gpu::detail

namespace tessera::gpu {

Result<std::unique_ptr<GpuRenderer>> createGpuRenderer(const GpuConfig& config) {
    auto renderer = std::make_unique<detail::GpuRendererImpl>(config);
    TESSERA_RETURN_IF_ERROR(renderer->start());
    return std::unique_ptr<GpuRenderer>(std::move(renderer));
}

} // namespace tessera::gpu
