#include "gpu_scene.h"

#include <limits>

namespace tessera::gpu {

Status GpuScene::upload(const GlApi& gl, const scene::SceneGeometry& geometry) {
    if (mGeometry == &geometry && mSerial == geometry.serial()) return Status::ok();
    mGeometry = nullptr;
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

void GpuScene::clear(const GlApi* gl) {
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
