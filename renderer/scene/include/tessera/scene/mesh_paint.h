#pragma once
/// \file
/// Mesh shadings of the CPU backend (PDF 32000-1:2008 §8.7.4.5.5 – §8.7.4.5.8): free-form and
/// lattice-form Gouraud-shaded triangle meshes (types 4, 5), Coons and tensor-product patch
/// meshes (types 6, 7). Patches are subdivided into a grid of cells of about one device pixel,
/// each cell two triangles, so every kind is drawn as one list of device-space triangles in
/// paint order. Each vertex carries the quantity that is interpolated linearly across its
/// triangle (Gouraud, §8.7.4.5.5): the color components in the shading's space, or the
/// parameter t when the shading has a function. A pixel centre takes the interpolated color of
/// the last triangle that contains it.
///
/// Patch control points, in the display list's order (the PDF stream order of a patch with edge
/// flag 0, §8.7.4.5.7 Figure 55 and §8.7.4.5.8 Figure 56; p_ij is the point at u index i, v
/// index j, so p00 → p03 is the curve D1 at u = 0 and p00 → p30 the curve C1 at v = 0):
///   Coons (12):  p00 p01 p02 p03 p13 p23 p33 p32 p31 p30 p20 p10
///   tensor (16): the same 12, then p11 p12 p22 p21
/// and 4 corner colors per patch in the order p00, p03, p33, p30.

#include "tessera/dl/display_list.h"
#include "tessera/render/color_manager.h"
#include "tessera/render/renderer.h"
#include "tessera/scene/row_source.h"

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace tessera::scene {

class MeshPaint final : public RowSource {
  public:
    /// Most triangles a mesh may have after patch subdivision (kLimitExceeded beyond it). Each
    /// costs 28 bytes, its share of the vertices (8 bytes + 4 per value) and 4-byte entries in
    /// the bucket grid (which holds at most 16 Mi): about 250 MB for an RGB mesh at the limit.
    static constexpr uint32_t kMaxTriangles = 4'000'000;
    /// Most cells per side of one patch: a patch is cut into at most 64 × 64 cells however
    /// large it is drawn (cells of more than a pixel then, still Gouraud-shaded).
    static constexpr uint32_t kMaxPatchCells = 64;
    /// Entries of the color table over t (meshes with a function), as ShadingPaint's axial one.
    static constexpr uint32_t kTableEntries = 1024;

    /// `paint` is a kShading paint of `list` whose shading is a mesh (kFreeFormTriangles,
    /// kLatticeTriangles, kCoonsPatch, kTensorPatch). `pageToDevice`: the render's transform
    /// (the paint's own `transform` maps shading space to page space first). `format`,
    /// `pixelBytes`: the working pixel format, as ShadingPaint::build takes them. `converter`
    /// must outlive the paint: direct vertex colors are converted per pixel in shadeRow().
    /// Errors: kInvalidArgument when the shading is not a mesh; kLimitExceeded when the mesh
    /// has more than kMaxTriangles triangles after subdivision (checked before allocating);
    /// kUnsupported when its device coordinates overflow float or its space has more than 64
    /// components.
    static Result<std::unique_ptr<MeshPaint>>
    build(const dl::DisplayList& list, const dl::Paint& paint, const dl::Affine& pageToDevice,
          const render::ColorConverter& converter, render::PixelFormat format, uint32_t pixelBytes);

    /// Working pixels of the `count` pixels of device row `y` starting at device column `x`
    /// (centres at +0.5) into `out` (count × pixelBytes bytes). Pixels no triangle covers, or
    /// outside the shading's BBox, are transparent. Thread-safe (const, no shared scratch).
    void shadeRow(float x, float y, uint32_t count, uint8_t* out) const override;
    uint64_t bytes() const override {
        return sizeof(*this) + mFixed.capacity() * sizeof(int32_t) +
               mValues.capacity() * sizeof(float) + mTriangles.capacity() * sizeof(Triangle) +
               (mGrid.offsets.capacity() + mGrid.entries.capacity()) * sizeof(uint32_t) +
               mTable.capacity();
    }

    /// Device-space bounds of the mesh (union of its triangles; cut to the shading's BBox if it
    /// has one). Empty only when it paints nothing at all (every triangle degenerate, or the
    /// BBox misses them) — unlike ShadingPaint, where empty means unbounded.
    const dl::Rect& deviceBounds() const { return mDeviceBounds; }

    // The device-space triangles, in paint order, for the GPU backend (the same triangles and
    // vertex quantities shadeRow() draws):
    uint32_t triangleCount() const { return uint32_t(mTriangles.size()); }
    /// Vertex `k` (0–2) of triangle `t` in device pixels, as shadeRow() rasterizes it (snapped
    /// to 1/256 pixel, coarser only for meshes beyond ±2²¹ pixels). Each triangle's signed area
    /// (b − a) × (c − a) is positive (x right, y down: clockwise on screen); degenerate ones
    /// are left out. A centre on an edge belongs to one triangle by the top-left rule.
    dl::Point vertex(uint32_t t, uint32_t k) const;
    /// The index of vertex `k` of triangle `t` among the mesh's vertices (outputVertexColors()).
    uint32_t vertexIndex(uint32_t t, uint32_t k) const { return mTriangles[t].v[k]; }
    /// The interpolated quantity at vertex `k` of triangle `t`: valueCount() floats.
    std::span<const float> value(uint32_t t, uint32_t k) const;
    /// 1 (t) when hasFunction(), else the components of space().
    uint32_t valueCount() const { return mValueCount; }
    /// True when the vertices carry t and the color is table() at t; false when they carry
    /// components of space(), converted per pixel.
    bool hasFunction() const { return mHasFunction; }
    /// The shading's color space (display-list id).
    uint32_t space() const { return mSpace; }
    /// hasFunction(): kTableEntries working pixels (pixelBytes() each) of f(t) for t evenly from
    /// tableDomain()[0] to [1] (the function's domain), the paint's alpha included.
    const std::vector<uint8_t>& table() const { return mTable; }
    const std::array<float, 2>& tableDomain() const { return mTableDomain; }
    /// The paint's constant alpha, clamped to [0, 1].
    float alpha() const { return mAlpha; }
    /// The output's ink (or r, g, b) count.
    uint32_t inks() const { return mInks; }
    /// For the GPU backend, which converts vertex colors and interpolates the results: each
    /// vertex's color as working samples in [0, 1] (premultiplied by alpha(), NChannel inks
    /// complemented; inks() + 1 floats, alpha last), when that gives the pixels shadeRow() gives
    /// — the conversion is affine over the mesh's colors, to within kAffineTolerance at every
    /// triangle's centroid and edge midpoints (identity and device-space conversions are). Empty
    /// when it is not (an ICC conversion across a wide range of colors), and for meshes with a
    /// function (they have table()).
    std::vector<float> outputVertexColors() const;
    static constexpr float kAffineTolerance = 1.0f / 1024.0f;
    uint32_t pixelBytes() const { return mPixelBytes; }
    bool hasBBox() const { return mHasBBox; }
    /// The shading's BBox in shading space, tested at each pixel centre through
    /// deviceToShading().
    const dl::Rect& bbox() const { return mBBox; }
    const dl::Affine& deviceToShading() const { return mDeviceToShading; }

  private:
    struct Triangle {
        std::array<uint32_t, 3> v = {};                 ///< vertex indices; positive signed area
        int32_t minX = 0, minY = 0, maxX = 0, maxY = 0; ///< fixed-point bounds
    };
    class Builder;
    /// The bucket grid: which triangles (in paint order) may contain a centre in each cell.
    struct BucketGrid {
        int64_t x0 = 0, y0 = 0; ///< fixed-point origin
        int64_t cell = 1;       ///< fixed-point cell side
        uint32_t columns = 0, rows = 0;
        std::vector<uint32_t> offsets; ///< columns × rows + 1, into entries
        std::vector<uint32_t> entries; ///< triangle indices, ascending within a cell
    };

    MeshPaint() = default;
    /// Fills mTable with f(t) over the function's domain (meshes with a function).
    void buildTable(const dl::DisplayList& list, const dl::Shading& shading,
                    const render::ColorConverter& converter);
    /// Sets the bounds and the bucket grid from mTriangles.
    void buildGrid();
    /// The last triangle (or none, left as is) containing each of the `n` fixed-point centres
    /// X[0..n) (ascending) on fixed row `Y`, into `winner`.
    void resolveWinners(const int64_t* X, int64_t Y, uint32_t n, uint32_t* winner) const;
    /// The working pixels of the `n` centres from device column `x` of row `y` into `out`
    /// (pixels without a winner, or outside the BBox, are left as they are).
    void shadeWinners(float x, float y, const int64_t* X, int64_t Y, const uint32_t* winner,
                      uint32_t n, uint8_t* out) const;
    /// Edge functions of triangle `t` at fixed point (X, Y) into `e`: twice the areas of the
    /// sub-triangles opposite each vertex. Returns whether the point is inside under the edge
    /// rule.
    bool edgeWeights(const Triangle& t, int64_t X, int64_t Y, std::array<int64_t, 3>& e) const;

    // Geometry: vertices in fixed point (x, y pairs; units of 2^-mFixedShift device pixels).
    int mFixedShift = 8;
    std::vector<int32_t> mFixed;
    std::vector<float> mValues; ///< valueCount() per vertex
    std::vector<Triangle> mTriangles;
    BucketGrid mGrid;
    dl::Rect mDeviceBounds = {};
    double mPixelMinX = 0, mPixelMinY = 0, mPixelMaxX = 0, mPixelMaxY = 0; ///< device px
    // Color.
    uint32_t mValueCount = 1;
    bool mHasFunction = false;
    uint32_t mSpace = 0;
    float mAlpha = 1;
    render::PixelFormat mFormat = render::PixelFormat::kRgba8Premultiplied;
    uint32_t mPixelBytes = 4;
    uint32_t mInks = 3;
    const render::ColorConverter* mConverter = nullptr; ///< direct colors; outlives the paint
    std::vector<uint8_t> mTable;
    std::array<float, 2> mTableDomain = {0, 1};
    bool mHasBBox = false;
    dl::Rect mBBox = {};
    dl::Affine mDeviceToShading;
};

} // namespace tessera::scene
