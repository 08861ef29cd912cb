#pragma once
/// \file
/// The GPU backend's shader programs, compiled and linked when a context starts (warm state:
/// DESIGN "Server"), from the GLSL under renderer/gpu/shaders embedded at build time. With a
/// cache directory and a driver that offers program binaries, a linked program is stored and
/// the next start loads it instead of compiling.

#include "gl_api.h"
#include "tessera/dl/status.h"

#include <array>
#include <string>

namespace tessera::gpu {

/// The uniforms the backend sets, by name (programs that lack one report location −1, which GL
/// ignores).
enum class U : uint8_t {
    kDevice,
    kRect,
    kDepth,
    kColor,
    kLayers,
    kFirstLayer,
    kLayerCount,
    kOpacity,
    kComplemented,
    kPaint,
    kOrigin,
    kMax,
    kTexels,
    kTexSize,
    kToTexelX,
    kToTexelY,
    kFilter,
    kShadingKind,
    kToShadingX,
    kToShadingY,
    kCoords0,
    kCoords1,
    kExtend,
    kHasBBox,
    kBBox,
    kToDomainX,
    kToDomainY,
    kDomain,
    kBackdrop,
    kBlend,
    kInks,
    kMask,
    kMaskKind,
    kHasTransfer,
    kTransfer,
    kClearBackdrop,
    kNonIsolated,
    kGroupAlpha,
    kKeepInks,
    kAliasCoverage,
    kHasFunction,
    kTableDomain,
    kGroupShape,
    kKnockoutShape,
    kShapeOnly,
    kKeepFromCurrent,
    kCurrent,
    kCount
};

/// One linked program and its uniform locations.
struct Program {
    GLuint id = 0;
    std::array<GLint, size_t(U::kCount)> at{};
    GLint operator[](U u) const { return at[size_t(u)]; }
};

class Programs {
  public:
    /// Builds every program on the current context. Errors: kInternal with the compile or link
    /// log of the first program that fails.
    Status build(const GlApi& gl, const std::string& cacheDir, const std::string& driverId,
                 bool binaries);
    void release(const GlApi& gl);

    Program path;        ///< path.vert + empty.frag: stencil fans
    Program rectStencil; ///< rect.vert + empty.frag: clip covers, stencil resets
    Program paint;       ///< rect.vert + paint.frag: covers (solid, image, shading)
    /// paint.frag with BLEND: covers of a paint with a blend mode, against a copy of the
    /// target's layers (single-sample; Ms: multisample, sample by sample).
    Program paintBlend, paintBlendMs;
    /// The three with ALIASED: an aliased paint's covers, drawn where its coverage texture
    /// says (the others keep the early stencil test, which a shader that discards loses).
    Program paintAliased, paintBlendAliased, paintBlendMsAliased;
    Program composite;   ///< rect.vert + composite.frag, single-sample layers
    Program compositeMs; ///< the same over multisample layers, sample by sample
    /// composite.frag with BLEND: a group with a blend mode, against a copy of its parent.
    Program compositeBlend, compositeBlendMs;
    Program mesh; ///< mesh.vert + mesh.frag: a mesh shading's triangles into a paint layer
    uint32_t cacheHits = 0; ///< programs loaded from the binary cache
    uint32_t compiled = 0;  ///< programs compiled from source

  private:
    Status link(const GlApi& gl, Program& program, const char* name, const char* vertex,
                const char* fragment, const char* defines);

    std::string mCacheDir, mDriverId;
    bool mBinaries = false;
};

} // namespace tessera::gpu
