#pragma once
/// \file
/// Framebuffer instances (paper §6.1.1): an FBO whose color buffers are layers of one 2D texture
/// array — multisample for antialiased renders — one RGBA layer for RGB, ceil(inks / 3) layers
/// for NChannel (three complemented inks per layer, alpha replicated in each: §5.2.1). All
/// instances of one size and sample count share one depth-stencil buffer, so the clip bits in
/// the stencil hold across a group's layer and its parent. Instances are kept and reused across
/// renders and jobs; the pool makes new ones under a memory budget.

#include "gl_api.h"
#include "tessera/dl/status.h"
#include "tessera/gpu/gpu_renderer.h"

#include <deque>
#include <memory>
#include <vector>

namespace tessera::gpu {

struct FramebufferKey {
    uint32_t width = 0, height = 0;
    uint32_t samples = 1; ///< 1 = single-sample textures (sampler2DArray)
    uint32_t layers = 1;  ///< RGBA layers
    bool deep = false;    ///< 16 bits per channel (GL_RGBA16) instead of 8 (GL_RGBA8)
    bool operator==(const FramebufferKey&) const = default;
};

struct FramebufferInstance {
    FramebufferKey key;
    GLuint texture = 0; ///< the layers: GL_TEXTURE_2D_ARRAY or GL_TEXTURE_2D_MULTISAMPLE_ARRAY
    /// One FBO per run of at most maxDrawBuffers layers (several only when the layers outnumber
    /// the draw buffers); color attachment i of fbos[k] is layer k·layersPerFbo + i.
    std::vector<GLuint> fbos;
    uint32_t layersPerFbo = 0;
    uint64_t bytes = 0;
    bool inUse = false;

    uint32_t layersOf(uint32_t fbo) const {
        return std::min(layersPerFbo, key.layers - fbo * layersPerFbo);
    }
};

/// A single-sample RGBA texture of one size and depth that multisample layers resolve into
/// before glReadPixels.
struct ResolveTarget {
    uint32_t width = 0, height = 0;
    bool deep = false;
    GLuint texture = 0, fbo = 0;
};

class FramebufferPool {
  public:
    void init(const GlApi* gl, uint64_t budgetBytes, uint32_t maxDrawBuffers);
    /// Deletes every GL object (the context must be current), or forgets them after a lost
    /// context (`contextLost`: the objects died with it).
    void clear(bool contextLost);

    /// A free instance of `key`, made when none is kept. Errors: kOutOfMemory over the budget,
    /// kInternal when the driver refuses the framebuffer.
    Result<FramebufferInstance*> acquire(const FramebufferKey& key);
    void release(FramebufferInstance* instance) { instance->inUse = false; }
    Result<const ResolveTarget*> resolveTarget(uint32_t width, uint32_t height, bool deep);

    PoolStats stats() const;

  private:
    struct DepthStencil {
        uint32_t width, height, samples;
        GLuint renderbuffer;
        uint64_t bytes;
    };
    Result<GLuint> depthStencil(uint32_t width, uint32_t height, uint32_t samples);
    Result<std::unique_ptr<FramebufferInstance>> make(const FramebufferKey& key, GLuint stencil);

    const GlApi* mGl = nullptr;
    uint64_t mBudget = 0;
    uint32_t mMaxDrawBuffers = 8;
    std::vector<std::unique_ptr<FramebufferInstance>> mInstances;
    std::vector<DepthStencil> mStencils;
    std::deque<ResolveTarget> mResolves; // deque: handed-out pointers stay valid
    uint64_t mBytes = 0, mHits = 0, mMisses = 0, mRefusals = 0;
};

} // namespace tessera::gpu
