// Readback through two pixel-pack buffers with fences; paper removal; the complement undone.
#include "gpu_renderer_impl.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace tessera::gpu::detail {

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

} // namespace tessera::gpu::detail
