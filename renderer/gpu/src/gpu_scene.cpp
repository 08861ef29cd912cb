#include "gpu_scene.h"

#include <algorithm>
#include <cstring>
#include <limits>

namespace tessera::gpu {

Status GpuScene::upload(const GlApi& gl, const scene::SceneGeometry& geometry) {
    if (mGeometry == &geometry && mSerial == geometry.serial()) return Status::ok();
    mGeometry = nullptr;
    clearTextures(&gl);
    mVertices.clear();
    mRanges.assign(geometry.size(), Range{});
    for (uint32_t i = 0; i < geometry.size(); ++i) {
        const scene::PreparedCommand& c = geometry.command(i);
        Range& r = mRanges[i];
        r.first = uint32_t(mVertices.size() / 2);
        // A fan from each contour's first point: the triangles' signed areas sum to the
        // contour's winding number at every pixel (the contour is implicitly closed).
        const render::FlatPath& path = c.geometry;
        for (size_t k = 0; k < path.contourCount(); ++k) {
            const auto points = path.contour(k);
            for (size_t j = 1; j + 1 < points.size(); ++j) {
                for (const dl::Point& p : {points[0], points[j], points[j + 1]}) {
                    mVertices.push_back(p.x);
                    mVertices.push_back(p.y);
                }
            }
        }
        if (mVertices.size() / 2 > uint64_t(std::numeric_limits<int32_t>::max()))
            return {ErrorCode::kLimitExceeded,
                    "the prepared list has more than 2^31 fan vertices for the GPU"};
        r.count = uint32_t(mVertices.size() / 2) - r.first;
    }
    if (mVao == 0) {
        gl.GenVertexArrays(1, &mVao);
        gl.GenBuffers(1, &mVbo);
        gl.BindVertexArray(mVao);
        gl.BindBuffer(GL_ARRAY_BUFFER, mVbo);
        gl.EnableVertexAttribArray(0);
        gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
        gl.BindVertexArray(0);
    }
    mBytes = mVertices.size() * sizeof(float);
    gl.BindBuffer(GL_ARRAY_BUFFER, mVbo);
    // Orphan and refill: the driver may still be drawing from the previous contents.
    gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(std::max<uint64_t>(mBytes, 16)),
                  mVertices.empty() ? nullptr : mVertices.data(), GL_STATIC_DRAW);
    gl.BindBuffer(GL_ARRAY_BUFFER, 0);
    if (gl.GetError() == GL_OUT_OF_MEMORY)
        return {ErrorCode::kOutOfMemory,
                "the GPU refused a " + std::to_string(mBytes) + "-byte vertex buffer"};
    mGeometry = &geometry;
    mSerial = geometry.serial();
    return Status::ok();
}

void GpuScene::clearTextures(const GlApi* gl) {
    if (gl != nullptr) {
        for (auto& [source, t] : mTextures)
            gl->DeleteTextures(1, &t.id);
        for (auto& [source, w] : mWindows)
            gl->DeleteTextures(1, &w.second.id);
    }
    mTextures.clear();
    mWindows.clear();
    if (gl != nullptr)
        for (auto& [source, m] : mMeshes) {
            gl->DeleteVertexArrays(1, &m.vao);
            gl->DeleteBuffers(1, &m.vbo);
        }
    mMeshes.clear();
}

Result<GpuScene::MeshBuffer> GpuScene::meshBuffer(const GlApi& gl, const scene::MeshPaint& mesh,
                                                  uint32_t layers) {
    if (auto found = mMeshes.find(&mesh); found != mMeshes.end()) return found->second;
    std::vector<float> colors;
    if (!mesh.hasFunction()) {
        colors = mesh.outputVertexColors();
        if (colors.empty() && mesh.triangleCount() > 0)
            return Status(ErrorCode::kUnsupported,
                          "a mesh shading whose colors convert non-linearly to the output (they "
                          "are converted per pixel) is not drawn by the gpu backend yet");
    }
    const uint32_t inks = mesh.inks();
    MeshBuffer m;
    m.floatsPerVertex = mesh.hasFunction() ? 3 : 2 + 4 * layers;
    m.vertices = mesh.triangleCount() * 3;
    std::vector<float> data(size_t(m.vertices) * m.floatsPerVertex, 0.0f);
    for (uint32_t t = 0; t < mesh.triangleCount(); ++t)
        for (uint32_t k = 0; k < 3; ++k) {
            float* out = &data[(size_t(t) * 3 + k) * m.floatsPerVertex];
            const dl::Point p = mesh.vertex(t, k);
            out[0] = p.x;
            out[1] = p.y;
            if (mesh.hasFunction()) {
                out[2] = mesh.value(t, k)[0];
                continue;
            }
            // Layer l: inks 3l..3l+2 and alpha (the working samples of paint.frag's layers).
            const float* c = &colors[size_t(mesh.vertexIndex(t, k)) * (inks + 1)];
            for (uint32_t l = 0; l < layers; ++l) {
                for (uint32_t j = 0; j < 3; ++j)
                    if (3 * l + j < inks) out[2 + 4 * l + j] = c[3 * l + j];
                out[2 + 4 * l + 3] = c[inks];
            }
        }
    gl.GenVertexArrays(1, &m.vao);
    gl.GenBuffers(1, &m.vbo);
    gl.BindVertexArray(m.vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, m.vbo);
    gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(std::max<size_t>(data.size() * sizeof(float), 16)),
                  data.empty() ? nullptr : data.data(), GL_STATIC_DRAW);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, GLsizei(m.floatsPerVertex * sizeof(float)),
                           nullptr);
    gl.BindVertexArray(0);
    gl.BindBuffer(GL_ARRAY_BUFFER, 0);
    if (gl.GetError() == GL_OUT_OF_MEMORY) {
        gl.DeleteVertexArrays(1, &m.vao);
        gl.DeleteBuffers(1, &m.vbo);
        return Status(ErrorCode::kOutOfMemory, "the GPU refused a mesh's vertex buffer");
    }
    mBytes += data.size() * sizeof(float);
    mMeshes.emplace(&mesh, m);
    return m;
}

Result<GpuScene::Texture> GpuScene::texture(const GlApi& gl, const void* source,
                                            const uint8_t* texels, uint32_t width, uint32_t height,
                                            uint32_t pixelBytes, bool mask, uint32_t layers,
                                            bool deep, uint32_t maxSize, const Window* window) {
    if (window != nullptr) {
        if (auto found = mWindows.find(source);
            found != mWindows.end() && found->second.first == *window)
            return found->second.second;
    } else if (auto found = mTextures.find(source); found != mTextures.end()) {
        return found->second;
    }
    const uint32_t fullWidth = width;
    if (window != nullptr) {
        // A mask has one byte a texel; `pixelBytes` is the working pixel's size.
        texels += (size_t(window->y0) * fullWidth + window->x0) * (mask ? 1 : pixelBytes);
        width = window->x1 - window->x0;
        height = window->y1 - window->y0;
    }
    if (width > maxSize || height > maxSize)
        return Status(ErrorCode::kUnsupported,
                      "a " + std::to_string(width) + "x" + std::to_string(height) +
                          (window ? " part of an image (one tile's, the image minified past "
                                    "the texture limit)"
                                  : " texture") +
                          " is over the GPU's " + std::to_string(maxSize) + " texels a side");
    Texture t{0, width, height};
    const uint32_t count = mask ? 1 : layers;
    const size_t texelsPerLayer = size_t(width) * height;
    const uint32_t sampleBytes = deep ? 2 : 1;
    gl.GenTextures(1, &t.id);
    gl.BindTexture(GL_TEXTURE_2D_ARRAY, t.id);
    gl.TexStorage3D(GL_TEXTURE_2D_ARRAY, 1,
                    mask   ? GL_R8
                    : deep ? GL_RGBA16
                           : GL_RGBA8,
                    GLsizei(width), GLsizei(height), GLsizei(count));
    gl.TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl.TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    if (mask) {
        gl.PixelStorei(GL_UNPACK_ROW_LENGTH, GLint(fullWidth));
        gl.TexSubImage3D(GL_TEXTURE_2D_ARRAY, 0, 0, 0, 0, GLsizei(width), GLsizei(height), 1,
                         GL_RED, GL_UNSIGNED_BYTE, texels);
        gl.PixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    } else {
        // Working pixel (samples s[0..n−1], alpha last) → layer l: s[3l], s[3l+1], s[3l+2], alpha.
        const uint32_t samples = pixelBytes / sampleBytes;
        const uint32_t inks = samples - 1;
        mStaging.resize(texelsPerLayer * 4 * sampleBytes);
        for (uint32_t l = 0; l < count; ++l) {
            // Rows of `width` texels, `fullWidth` apart in `texels` (a window's are).
            for (uint32_t y = 0; y < height; ++y)
                for (uint32_t x = 0; x < width; ++x) {
                    const uint8_t* px = texels + (size_t(y) * fullWidth + x) * pixelBytes;
                    uint8_t* out = mStaging.data() + (size_t(y) * width + x) * 4 * sampleBytes;
                    for (uint32_t c = 0; c < 4; ++c) {
                        const uint32_t at = c == 3 ? inks : (samples == 4 ? c : 3 * l + c);
                        if (c < 3 && samples != 4 && at >= inks)
                            std::memset(out + c * sampleBytes, 0, sampleBytes);
                        else
                            std::memcpy(out + c * sampleBytes, px + at * sampleBytes, sampleBytes);
                    }
                }
            gl.TexSubImage3D(GL_TEXTURE_2D_ARRAY, 0, 0, 0, GLint(l), GLsizei(width),
                             GLsizei(height), 1, GL_RGBA,
                             deep ? GL_UNSIGNED_SHORT : GL_UNSIGNED_BYTE, mStaging.data());
        }
    }
    gl.BindTexture(GL_TEXTURE_2D_ARRAY, 0);
    if (gl.GetError() == GL_OUT_OF_MEMORY) {
        gl.DeleteTextures(1, &t.id);
        return Status(ErrorCode::kOutOfMemory, "the GPU refused a " + std::to_string(width) + "x" +
                                                   std::to_string(height) + " texture");
    }
    if (window != nullptr) {
        if (auto old = mWindows.find(source); old != mWindows.end()) {
            gl.DeleteTextures(1, &old->second.second.id);
            mWindows.erase(old);
        }
        mWindows.emplace(source, std::pair{*window, t});
        return t;
    }
    mTextures.emplace(source, t);
    return t;
}

void GpuScene::clear(const GlApi* gl) {
    clearTextures(gl);
    if (gl != nullptr && mVao != 0) {
        gl->DeleteVertexArrays(1, &mVao);
        gl->DeleteBuffers(1, &mVbo);
    }
    mVao = mVbo = 0;
    mGeometry = nullptr;
    mSerial = 0;
    mRanges.clear();
}

} // namespace tessera::gpu
