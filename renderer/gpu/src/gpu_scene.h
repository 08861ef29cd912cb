#pragma once
/// \file
/// One SceneGeometry's paths on the GPU (paper §4.1, stencil pass): every command's device-space
/// contours as triangle fans in one vertex buffer, uploaded once and drawn by every tile of the
/// render (and of later renders of the same prepared list).

#include "gl_api.h"
#include "tessera/dl/status.h"
#include "tessera/scene/mesh_paint.h"
#include "tessera/scene/prepared_scene.h"

#include <unordered_map>
#include <vector>

namespace tessera::gpu {

class GpuScene {
  public:
    struct Range {
        uint32_t first = 0, count = 0; ///< vertices of the command's fan triangles
    };

    /// Uploads `geometry`'s fans unless they already are. Errors: kOutOfMemory when the driver
    /// refuses the buffer, kLimitExceeded past 2^31 vertices.
    Status upload(const GlApi& gl, const scene::SceneGeometry& geometry);
    /// True when `geometry` is what this holds (same object, same serial).
    bool holds(const scene::SceneGeometry& geometry) const {
        return mGeometry == &geometry && mSerial == geometry.serial();
    }
    /// Deletes the GL objects (or forgets them after a lost context).
    void clear(const GlApi* gl);

    /// A texture of an image's texels or a shading's table (renderer/scene's ImagePaint,
    /// ShadingPaint), laid out as the framebuffer's layers: RGB one RGBA layer; NChannel inks
    /// 3l..3l+2 and alpha in layer l; a stencil mask one R8 layer.
    struct Texture {
        GLuint id = 0;
        uint32_t width = 0, height = 0;
    };
    /// Texels [x0, x1) × [y0, y1) of an image: the part of it one tile samples.
    struct Window {
        uint32_t x0 = 0, y0 = 0, x1 = 0, y1 = 0;
        bool operator==(const Window&) const = default;
    };
    /// The texture of `source` (an ImagePaint or ShadingPaint of the uploaded geometry), made on
    /// first use. `layers` and `deep` describe the working pixels. `window`: only those texels
    /// (an image over `maxSize` a side), kept until another window of `source` is asked for.
    /// Errors: kUnsupported past `maxSize` texels a side, kOutOfMemory when the driver refuses.
    Result<Texture> texture(const GlApi& gl, const void* source, const uint8_t* texels,
                            uint32_t width, uint32_t height, uint32_t pixelBytes, bool mask,
                            uint32_t layers, bool deep, uint32_t maxSize,
                            const Window* window = nullptr);

    /// A mesh shading's triangles (paper §7.2; renderer/scene's MeshPaint) as vertices: a
    /// position, then t (a mesh with a function: floatsPerVertex 3) or the colors of every one
    /// of the `layers` layers (2 + 4 × layers floats).
    struct MeshBuffer {
        GLuint vao = 0, vbo = 0;
        uint32_t vertices = 0, floatsPerVertex = 0;
    };
    /// The buffer of `mesh` (of the uploaded geometry), made on first use. Errors:
    /// kUnsupported when its colors cannot be converted before they are interpolated (an ICC
    /// conversion that is not affine over them: the CPU converts per pixel), kOutOfMemory.
    Result<MeshBuffer> meshBuffer(const GlApi& gl, const scene::MeshPaint& mesh, uint32_t layers);

    const Range& range(uint32_t command) const { return mRanges[command]; }
    GLuint vertexArray() const { return mVao; }
    uint64_t bytes() const { return mBytes; }

  private:
    const scene::SceneGeometry* mGeometry = nullptr;
    uint64_t mSerial = 0;
    std::vector<Range> mRanges;
    std::vector<float> mVertices;                       ///< staging, kept to reuse its capacity
    std::unordered_map<const void*, Texture> mTextures; ///< of the uploaded geometry
    /// Windows of images over the size limit, the last one asked for per image.
    std::unordered_map<const void*, std::pair<Window, Texture>> mWindows;
    std::unordered_map<const void*, MeshBuffer> mMeshes; ///< of the uploaded geometry
    std::vector<uint8_t> mStaging;
    void clearTextures(const GlApi* gl);
    GLuint mVao = 0, mVbo = 0;
    uint64_t mBytes = 0;
};

} // namespace tessera::gpu
