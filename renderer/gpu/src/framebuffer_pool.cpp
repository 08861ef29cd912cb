#include "framebuffer_pool.h"

#include <string>

namespace tessera::gpu {
namespace {

/// GPU memory of `layers` layers of `samples` samples, 4 or 8 bytes a texel.
uint64_t textureBytes(uint32_t width, uint32_t height, uint32_t samples, uint32_t layers,
                      bool deep) {
    return uint64_t(width) * height * samples * layers * (deep ? 8 : 4);
}

std::string sizeText(uint32_t width, uint32_t height, uint32_t samples) {
    return std::to_string(width) + "x" + std::to_string(height) + " (" + std::to_string(samples) +
           " samples)";
}

} // namespace

void FramebufferPool::init(const GlApi* gl, uint64_t budgetBytes, uint32_t maxDrawBuffers) {
    mGl = gl;
    mBudget = budgetBytes;
    mMaxDrawBuffers = std::max(1u, std::min(maxDrawBuffers, 8u));
}

void FramebufferPool::clear(bool contextLost) {
    if (!contextLost && mGl != nullptr) {
        const GlApi& gl = *mGl;
        for (auto& i : mInstances) {
            gl.DeleteFramebuffers(GLsizei(i->fbos.size()), i->fbos.data());
            gl.DeleteTextures(1, &i->texture);
        }
        for (auto& s : mStencils)
            gl.DeleteRenderbuffers(1, &s.renderbuffer);
        for (auto& r : mResolves) {
            gl.DeleteFramebuffers(1, &r.fbo);
            gl.DeleteTextures(1, &r.texture);
        }
    }
    mInstances.clear();
    mStencils.clear();
    mResolves.clear();
    mBytes = 0;
}

Result<GLuint> FramebufferPool::depthStencil(uint32_t width, uint32_t height, uint32_t samples) {
    for (const DepthStencil& s : mStencils)
        if (s.width == width && s.height == height && s.samples == samples) return s.renderbuffer;
    const uint64_t bytes = textureBytes(width, height, samples, 1, false); // D24S8: 4 bytes
    if (mBytes + bytes > mBudget) {
        ++mRefusals;
        return Status(ErrorCode::kOutOfMemory,
                      "the GPU framebuffer pool's budget (" + std::to_string(mBudget) +
                          " bytes) has no room for a " + sizeText(width, height, samples) +
                          " depth-stencil buffer");
    }
    const GlApi& gl = *mGl;
    GLuint rb = 0;
    gl.GenRenderbuffers(1, &rb);
    gl.BindRenderbuffer(GL_RENDERBUFFER, rb);
    gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples > 1 ? GLsizei(samples) : 0,
                                      GL_DEPTH24_STENCIL8, GLsizei(width), GLsizei(height));
    gl.BindRenderbuffer(GL_RENDERBUFFER, 0);
    if (gl.GetError() != GL_NO_ERROR) {
        gl.DeleteRenderbuffers(1, &rb);
        return Status(ErrorCode::kOutOfMemory, "the GPU refused a " +
                                                   sizeText(width, height, samples) +
                                                   " depth-stencil buffer");
    }
    mStencils.push_back({width, height, samples, rb, bytes});
    mBytes += bytes;
    return rb;
}

Result<std::unique_ptr<FramebufferInstance>> FramebufferPool::make(const FramebufferKey& key,
                                                                   GLuint stencil) {
    const GlApi& gl = *mGl;
    auto instance = std::make_unique<FramebufferInstance>();
    instance->key = key;
    instance->layersPerFbo = mMaxDrawBuffers;
    instance->bytes = textureBytes(key.width, key.height, key.samples, key.layers, key.deep);
    const GLenum target = key.samples > 1 ? GL_TEXTURE_2D_MULTISAMPLE_ARRAY : GL_TEXTURE_2D_ARRAY;
    const GLenum format = key.deep ? GL_RGBA16 : GL_RGBA8;
    gl.GenTextures(1, &instance->texture);
    gl.BindTexture(target, instance->texture);
    if (key.samples > 1) {
        // Fixed sample locations: the layers share a depth-stencil renderbuffer.
        gl.TexStorage3DMultisample(target, GLsizei(key.samples), format, GLsizei(key.width),
                                   GLsizei(key.height), GLsizei(key.layers), GL_TRUE);
    } else {
        gl.TexStorage3D(target, 1, format, GLsizei(key.width), GLsizei(key.height),
                        GLsizei(key.layers));
        gl.TexParameteri(target, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        gl.TexParameteri(target, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    }
    gl.BindTexture(target, 0);
    const uint32_t fbos = (key.layers + mMaxDrawBuffers - 1) / mMaxDrawBuffers;
    instance->fbos.resize(fbos);
    gl.GenFramebuffers(GLsizei(fbos), instance->fbos.data());
    GLenum status = GL_FRAMEBUFFER_COMPLETE;
    for (uint32_t f = 0; f < fbos && status == GL_FRAMEBUFFER_COMPLETE; ++f) {
        gl.BindFramebuffer(GL_FRAMEBUFFER, instance->fbos[f]);
        GLenum buffers[8];
        const uint32_t n = instance->layersOf(f);
        for (uint32_t i = 0; i < n; ++i) {
            gl.FramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + i, instance->texture,
                                       0, GLint(f * mMaxDrawBuffers + i));
            buffers[i] = GL_COLOR_ATTACHMENT0 + i;
        }
        gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                                   stencil);
        gl.DrawBuffers(GLsizei(n), buffers);
        status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
    }
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    if (status != GL_FRAMEBUFFER_COMPLETE || gl.GetError() != GL_NO_ERROR) {
        gl.DeleteFramebuffers(GLsizei(fbos), instance->fbos.data());
        gl.DeleteTextures(1, &instance->texture);
        char code[16];
        std::snprintf(code, sizeof code, "0x%04x", unsigned(status));
        return Status(ErrorCode::kInternal, "the GPU refused a framebuffer instance of " +
                                                std::to_string(key.layers) + " layers, " +
                                                sizeText(key.width, key.height, key.samples) +
                                                " (status " + code + ")");
    }
    return instance;
}

Result<FramebufferInstance*> FramebufferPool::acquire(const FramebufferKey& key) {
    for (auto& i : mInstances)
        if (!i->inUse && i->key == key) {
            ++mHits;
            i->inUse = true;
            return i.get();
        }
    ++mMisses;
    auto stencil = depthStencil(key.width, key.height, key.samples);
    if (!stencil) return stencil.status();
    const uint64_t bytes = textureBytes(key.width, key.height, key.samples, key.layers, key.deep);
    if (mBytes + bytes > mBudget) {
        ++mRefusals;
        return Status(ErrorCode::kOutOfMemory,
                      "the GPU framebuffer pool's budget (" + std::to_string(mBudget) + " bytes, " +
                          std::to_string(mBytes) + " in use) has no room for " +
                          std::to_string(key.layers) + " layers of " +
                          sizeText(key.width, key.height, key.samples));
    }
    auto made = make(key, *stencil);
    if (!made) return made.status();
    mBytes += (*made)->bytes;
    mInstances.push_back(std::move(made).value());
    mInstances.back()->inUse = true;
    return mInstances.back().get();
}

Result<const ResolveTarget*> FramebufferPool::resolveTarget(uint32_t width, uint32_t height,
                                                            bool deep) {
    for (const ResolveTarget& r : mResolves)
        if (r.width == width && r.height == height && r.deep == deep) return &r;
    const GlApi& gl = *mGl;
    ResolveTarget r{width, height, deep, 0, 0};
    gl.GenTextures(1, &r.texture);
    gl.BindTexture(GL_TEXTURE_2D_ARRAY, r.texture);
    gl.TexStorage3D(GL_TEXTURE_2D_ARRAY, 1, deep ? GL_RGBA16 : GL_RGBA8, GLsizei(width),
                    GLsizei(height), 1);
    gl.BindTexture(GL_TEXTURE_2D_ARRAY, 0);
    gl.GenFramebuffers(1, &r.fbo);
    gl.BindFramebuffer(GL_FRAMEBUFFER, r.fbo);
    gl.FramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, r.texture, 0, 0);
    const GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
        gl.DeleteFramebuffers(1, &r.fbo);
        gl.DeleteTextures(1, &r.texture);
        return Status(ErrorCode::kInternal, "the GPU refused a resolve framebuffer");
    }
    // Counted, not refused: a render that got its instances must be able to read them back.
    mBytes += textureBytes(width, height, 1, 1, deep);
    mResolves.push_back(r);
    return &mResolves.back();
}

PoolStats FramebufferPool::stats() const {
    PoolStats s;
    s.instances = mInstances.size();
    s.bytes = mBytes;
    s.budgetBytes = mBudget;
    s.hits = mHits;
    s.misses = mMisses;
    s.refusals = mRefusals;
    return s;
}

} // namespace tessera::gpu
