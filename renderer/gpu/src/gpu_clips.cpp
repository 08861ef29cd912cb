// Clip levels in the depth buffer, set aside past kMaxClipDepth and for a soft mask's content
// (gpu_renderer_impl.h).
#include "gpu_renderer_impl.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace tessera::gpu::detail {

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

} // namespace tessera::gpu::detail
