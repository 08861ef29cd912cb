#include "tessera/scene/mesh_paint.h"

#include "tessera/render/color_convert.h"
#include "tessera/scene/working_pixel.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

namespace tessera::scene {
namespace {

/// Sub-pixel bits of the fixed-point device coordinates (1/256 pixel) where the mesh fits.
constexpr int kSubpixelBits = 8;
/// Fixed-point coordinates stay within ±2^29, so that an edge function (a sum of two products
/// of coordinate differences, each under 2^30) is exact in an int64.
constexpr double kFixedRange = double(1 << 29);
/// Target side of a patch's cells, device pixels.
constexpr double kCellPixels = 1.0;
/// Pixels resolved and shaded per batch in shadeRow (stack scratch).
constexpr uint32_t kChunk = 32;
/// Most components of a direct vertex color (shadeRow's stack scratch holds kChunk of them).
constexpr uint32_t kMaxComponents = 64;
/// Bounds on the bucket grid: cells, and triangle entries in all cells together (~64 MiB).
constexpr uint64_t kMaxBuckets = 1u << 22;
constexpr uint64_t kMaxBucketEntries = 16u << 20;
constexpr uint32_t kNoTriangle = std::numeric_limits<uint32_t>::max();

static_assert(kMaxBucketEntries >= MeshPaint::kMaxTriangles, "a 1 × 1 grid always fits");

struct DPoint {
    double x = 0, y = 0;
};
DPoint operator+(DPoint a, DPoint b) { return {a.x + b.x, a.y + b.y}; }
DPoint operator-(DPoint a, DPoint b) { return {a.x - b.x, a.y - b.y}; }
DPoint operator*(double s, DPoint a) { return {s * a.x, s * a.y}; }

DPoint toDevice(const dl::Affine& m, dl::Point p) {
    return {double(m.a) * p.x + double(m.c) * p.y + m.e,
            double(m.b) * p.x + double(m.d) * p.y + m.f};
}

int64_t floorDiv(int64_t a, int64_t b) { // b > 0
    const int64_t q = a / b;
    return (a % b != 0 && a < 0) ? q - 1 : q;
}

bool isMesh(dl::ShadingKind k) { return k >= dl::ShadingKind::kFreeFormTriangles; }
bool isPatch(dl::ShadingKind k) {
    return k == dl::ShadingKind::kCoonsPatch || k == dl::ShadingKind::kTensorPatch;
}
size_t pointsPerPatch(dl::ShadingKind k) { return k == dl::ShadingKind::kCoonsPatch ? 12 : 16; }

/// The cubic Bernstein polynomials at t (Bézier curves, PDF §8.5.2.2).
std::array<double, 4> bernstein(double t) {
    const double s = 1 - t;
    return {s * s * s, 3 * s * s * t, 3 * s * t * t, t * t * t};
}

/// A patch's control net p[i][j] (i: u index, j: v index), device space.
using PatchNet = std::array<std::array<DPoint, 4>, 4>;

/// Where the k-th point of a patch in stream order (edge flag 0) sits in the net: §8.7.4.5.7
/// (Coons, the 12 boundary points) and §8.7.4.5.8 (tensor, then p11 p12 p22 p21).
constexpr uint8_t kStreamToNet[16][2] = {{0, 0}, {0, 1}, {0, 2}, {0, 3}, {1, 3}, {2, 3},
                                         {3, 3}, {3, 2}, {3, 1}, {3, 0}, {2, 0}, {1, 0},
                                         {1, 1}, {1, 2}, {2, 2}, {2, 1}};

PatchNet patchNet(const dl::Shading& s, size_t patch, const dl::Affine& shadingToDevice) {
    const size_t n = pointsPerPatch(s.kind);
    PatchNet net{};
    for (size_t k = 0; k < n; ++k)
        net[kStreamToNet[k][0]][kStreamToNet[k][1]] =
            toDevice(shadingToDevice, s.meshPoints[patch * n + k]);
    return net;
}

/// S(u, v) of a Coons patch (§8.7.4.5.7): S = S_C + S_D − S_B with the boundary curves
/// C1(u) = p00 p10 p20 p30 (v = 0), C2(u) = p03 p13 p23 p33 (v = 1), D1(v) = p00 … p03
/// (u = 0), D2(v) = p30 … p33 (u = 1); S_B is the bilinear blend of the four corners.
DPoint coonsPoint(const PatchNet& p, double u, double v) {
    const auto bu = bernstein(u), bv = bernstein(v);
    DPoint c1, c2, d1, d2;
    for (int k = 0; k < 4; ++k) {
        c1 = c1 + bu[k] * p[k][0];
        c2 = c2 + bu[k] * p[k][3];
        d1 = d1 + bv[k] * p[0][k];
        d2 = d2 + bv[k] * p[3][k];
    }
    const DPoint sc = (1 - v) * c1 + v * c2;
    const DPoint sd = (1 - u) * d1 + u * d2;
    const DPoint sb =
        (1 - v) * ((1 - u) * p[0][0] + u * p[3][0]) + v * ((1 - u) * p[0][3] + u * p[3][3]);
    return sc + sd - sb;
}

/// S(u, v) of a tensor-product patch (§8.7.4.5.8): Σ_i Σ_j p_ij · B_i(u) · B_j(v).
DPoint tensorPoint(const PatchNet& p, double u, double v) {
    const auto bu = bernstein(u), bv = bernstein(v);
    DPoint out;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            out = out + (bu[i] * bv[j]) * p[i][j];
    return out;
}

double polylineLength(DPoint a, DPoint b, DPoint c, DPoint d) {
    return std::hypot(b.x - a.x, b.y - a.y) + std::hypot(c.x - b.x, c.y - b.y) +
           std::hypot(d.x - c.x, d.y - c.y);
}

uint32_t cellsFor(double length) {
    const double n = std::ceil(length / kCellPixels);
    return n >= double(MeshPaint::kMaxPatchCells) ? MeshPaint::kMaxPatchCells
                                                  : std::max(1u, uint32_t(n));
}

/// Cells of a patch along u and v: the longest control polygon of a curve in each direction,
/// in device pixels, over kCellPixels, capped at kMaxPatchCells. The curve lies within its
/// control polygon's length, so cells are at most about a pixel long under the cap. A Coons
/// patch is measured on its boundary curves (C1, C2 along u; D1, D2 along v), a tensor patch
/// on all four rows and columns of its net.
std::array<uint32_t, 2> patchCells(const PatchNet& p, bool tensor) {
    double lu = 0, lv = 0;
    for (int k = 0; k < 4; ++k) {
        if (!tensor && k != 0 && k != 3) continue;
        lu = std::max(lu, polylineLength(p[0][k], p[1][k], p[2][k], p[3][k]));
        lv = std::max(lv, polylineLength(p[k][0], p[k][1], p[k][2], p[k][3]));
    }
    return {cellsFor(lu), cellsFor(lv)};
}

/// Fixed-point shift for the mesh: kSubpixelBits unless its device coordinates would leave
/// ±kFixedRange, then as many fewer as needed. `bound`: the largest |coordinate| any vertex
/// can have.
int fixedShift(double bound) {
    int shift = kSubpixelBits;
    while (std::ldexp(bound, shift) > kFixedRange)
        --shift;
    return shift;
}

} // namespace

/// Fills a MeshPaint's vertices and triangles (the class is a friend by nesting).
class MeshPaint::Builder {
  public:
    Builder(MeshPaint& paint, const dl::Shading& shading, const dl::Affine& shadingToDevice)
        : mPaint(paint), mShading(shading), mToDevice(shadingToDevice) {}

    /// Triangles the mesh will have (patch cells computed here and kept for emit()).
    uint64_t countTriangles();
    /// The largest |device coordinate| of any vertex the mesh can produce.
    double coordinateBound() const;
    void emit();

  private:
    uint32_t addVertex(DPoint p, const float* values);
    void addTriangle(uint32_t a, uint32_t b, uint32_t c);
    void emitPatch(size_t patch, std::array<uint32_t, 2> cells);

    MeshPaint& mPaint;
    const dl::Shading& mShading;
    dl::Affine mToDevice;
    std::vector<std::array<uint32_t, 2>> mCells; ///< per patch: cells along u, v
};

uint64_t MeshPaint::Builder::countTriangles() {
    const size_t n = mShading.meshPoints.size();
    switch (mShading.kind) {
    case dl::ShadingKind::kFreeFormTriangles: return n / 3;
    case dl::ShadingKind::kLatticeTriangles: {
        const uint64_t columns = mShading.verticesPerRow, rows = n / columns;
        return 2 * (columns - 1) * (rows - 1);
    }
    default: break;
    }
    const size_t patches = n / pointsPerPatch(mShading.kind);
    const bool tensor = mShading.kind == dl::ShadingKind::kTensorPatch;
    mCells.resize(patches);
    uint64_t total = 0;
    for (size_t p = 0; p < patches; ++p) {
        mCells[p] = patchCells(patchNet(mShading, p, mToDevice), tensor);
        total += 2ull * mCells[p][0] * mCells[p][1];
    }
    return total;
}

double MeshPaint::Builder::coordinateBound() const {
    double bound = 0;
    for (dl::Point p : mShading.meshPoints) {
        const DPoint d = toDevice(mToDevice, p);
        bound = std::max({bound, std::fabs(d.x), std::fabs(d.y)});
    }
    // A Coons surface is S_C + S_D − S_B, each a convex combination of control points, so it
    // stays within three times their bound; the others within their control points' hull.
    return mShading.kind == dl::ShadingKind::kCoonsPatch ? 3 * bound : bound;
}

uint32_t MeshPaint::Builder::addVertex(DPoint p, const float* values) {
    const auto fixed = [&](double v) {
        const double f =
            std::clamp(std::round(std::ldexp(v, mPaint.mFixedShift)), -kFixedRange, kFixedRange);
        return int32_t(f);
    };
    const auto index = uint32_t(mPaint.mFixed.size() / 2);
    mPaint.mFixed.push_back(fixed(p.x));
    mPaint.mFixed.push_back(fixed(p.y));
    mPaint.mValues.insert(mPaint.mValues.end(), values, values + mPaint.mValueCount);
    return index;
}

void MeshPaint::Builder::addTriangle(uint32_t a, uint32_t b, uint32_t c) {
    const int32_t* pa = &mPaint.mFixed[2 * size_t(a)];
    const int32_t* pb = &mPaint.mFixed[2 * size_t(b)];
    const int32_t* pc = &mPaint.mFixed[2 * size_t(c)];
    const int64_t area2 = (int64_t(pb[0]) - pa[0]) * (int64_t(pc[1]) - pa[1]) -
                          (int64_t(pb[1]) - pa[1]) * (int64_t(pc[0]) - pa[0]);
    if (area2 == 0) return; // degenerate: paints nothing (and would divide by zero)
    Triangle t;
    t.v = area2 > 0 ? std::array<uint32_t, 3>{a, b, c} : std::array<uint32_t, 3>{a, c, b};
    t.minX = std::min({pa[0], pb[0], pc[0]});
    t.maxX = std::max({pa[0], pb[0], pc[0]});
    t.minY = std::min({pa[1], pb[1], pc[1]});
    t.maxY = std::max({pa[1], pb[1], pc[1]});
    mPaint.mTriangles.push_back(t);
}

void MeshPaint::Builder::emitPatch(size_t patch, std::array<uint32_t, 2> cells) {
    const PatchNet net = patchNet(mShading, patch, mToDevice);
    const bool tensor = mShading.kind == dl::ShadingKind::kTensorPatch;
    const uint32_t nu = cells[0], nv = cells[1], n = mPaint.mValueCount;
    // Corner colors in stream order: c00, c03, c33, c30 (§8.7.4.5.7).
    const float* corner = mShading.meshColors.data() + patch * 4 * n;
    const float *c00 = corner, *c03 = corner + n, *c33 = c03 + n, *c30 = c33 + n;
    float values[kMaxComponents];
    const uint32_t base = uint32_t(mPaint.mFixed.size() / 2);
    for (uint32_t j = 0; j <= nv; ++j)
        for (uint32_t i = 0; i <= nu; ++i) {
            const double u = double(i) / nu, v = double(j) / nv;
            // Colors are the bilinear blend of the corners over the unit square (§8.7.4.5.7).
            for (uint32_t k = 0; k < n; ++k)
                values[k] = float((1 - u) * (1 - v) * c00[k] + (1 - u) * v * c03[k] +
                                  u * v * c33[k] + u * (1 - v) * c30[k]);
            addVertex(tensor ? tensorPoint(net, u, v) : coonsPoint(net, u, v), values);
        }
    // Increasing v, then u: where the patch folds over itself, the cells with larger v and
    // then larger u paint over the others (§8.7.4.5.7), as later triangles win.
    const auto node = [&](uint32_t i, uint32_t j) { return base + j * (nu + 1) + i; };
    for (uint32_t j = 0; j < nv; ++j)
        for (uint32_t i = 0; i < nu; ++i) {
            addTriangle(node(i, j), node(i + 1, j), node(i + 1, j + 1));
            addTriangle(node(i, j), node(i + 1, j + 1), node(i, j + 1));
        }
}

void MeshPaint::Builder::emit() {
    const auto& points = mShading.meshPoints;
    const float* colors = mShading.meshColors.data();
    const uint32_t n = mPaint.mValueCount;
    if (!isPatch(mShading.kind)) {
        mPaint.mFixed.reserve(2 * points.size());
        mPaint.mValues.reserve(points.size() * n);
    }
    switch (mShading.kind) {
    case dl::ShadingKind::kFreeFormTriangles: // §8.7.4.5.5: three vertices per triangle
        for (size_t i = 0; i < points.size(); ++i)
            addVertex(toDevice(mToDevice, points[i]), colors + i * n);
        for (uint32_t i = 0; i + 2 < points.size(); i += 3)
            addTriangle(i, i + 1, i + 2);
        return;
    case dl::ShadingKind::kLatticeTriangles: { // §8.7.4.5.6
        for (size_t i = 0; i < points.size(); ++i)
            addVertex(toDevice(mToDevice, points[i]), colors + i * n);
        const uint32_t columns = mShading.verticesPerRow;
        const uint32_t rows = uint32_t(points.size() / columns);
        // Each quad of neighbours V(r, c), V(r, c+1), V(r+1, c), V(r+1, c+1) is the triangles
        // (V(r, c), V(r, c+1), V(r+1, c)) and (V(r, c+1), V(r+1, c), V(r+1, c+1)).
        for (uint32_t r = 0; r + 1 < rows; ++r)
            for (uint32_t c = 0; c + 1 < columns; ++c) {
                const uint32_t v = r * columns + c;
                addTriangle(v, v + 1, v + columns);
                addTriangle(v + 1, v + columns, v + columns + 1);
            }
        return;
    }
    default: {
        size_t vertices = 0;
        for (const auto& cells : mCells)
            vertices += size_t(cells[0] + 1) * (cells[1] + 1);
        mPaint.mFixed.reserve(2 * vertices);
        mPaint.mValues.reserve(vertices * n);
        for (size_t p = 0; p < mCells.size(); ++p)
            emitPatch(p, mCells[p]);
        return;
    }
    }
}

Result<std::unique_ptr<MeshPaint>>
MeshPaint::build(const dl::DisplayList& list, const dl::Paint& paint,
                 const dl::Affine& pageToDevice, const render::ColorConverter& converter,
                 render::PixelFormat format, uint32_t pixelBytes) {
    const dl::Shading& s = list.data().shadings[paint.shading];
    if (!isMesh(s.kind))
        return Status(ErrorCode::kInvalidArgument,
                      std::string("MeshPaint draws mesh shadings, not ") +
                          dl::shadingKindName(s.kind));
    std::unique_ptr<MeshPaint> out(new MeshPaint());
    MeshPaint& m = *out;
    m.mHasFunction = s.function != dl::kNone;
    m.mSpace = s.space;
    const uint32_t components = list.colorSpace(s.space).components;
    m.mValueCount = m.mHasFunction ? 1 : components;
    if (components > kMaxComponents)
        return Status(ErrorCode::kUnsupported, "mesh shading colors of more than " +
                                                   std::to_string(kMaxComponents) + " components");
    m.mAlpha = std::clamp(paint.alpha, 0.0f, 1.0f);
    m.mFormat = format;
    m.mPixelBytes = pixelBytes;
    m.mInks = converter.output().inks();
    m.mConverter = &converter;

    const dl::Affine shadingToDevice = list.transform(paint.transform).then(pageToDevice);
    Builder builder(m, s, shadingToDevice);
    const double bound = builder.coordinateBound();
    if (!(bound <= double(std::numeric_limits<float>::max())))
        return Status(ErrorCode::kUnsupported,
                      "mesh shading's device coordinates overflow the float range");
    // Sizes are checked before anything is allocated for the triangles.
    const uint64_t triangles = builder.countTriangles();
    if (triangles > kMaxTriangles)
        return Status(ErrorCode::kLimitExceeded,
                      "MeshPaint::kMaxTriangles (" + std::to_string(kMaxTriangles) +
                          ") exceeded: the " + dl::shadingKindName(s.kind) + " mesh shading has " +
                          std::to_string(triangles) + " triangles after subdivision");
    m.mFixedShift = fixedShift(bound);
    if (m.mHasFunction) m.buildTable(list, s, converter);
    m.mTriangles.reserve(size_t(triangles));
    builder.emit();

    m.mHasBBox = !s.bbox.isEmpty();
    m.mBBox = s.bbox;
    if (shadingToDevice.determinant() != 0) m.mDeviceToShading = shadingToDevice.inverse();
    m.buildGrid();
    if (m.mHasBBox && !m.mTriangles.empty())
        m.mDeviceBounds = m.mDeviceBounds.intersect(shadingToDevice.mapRect(s.bbox));
    return out;
}

void MeshPaint::buildTable(const dl::DisplayList& list, const dl::Shading& s,
                           const render::ColorConverter& converter) {
    // §8.7.4.5.5: with a Function, each vertex carries t and the color is f(t); t is
    // interpolated and then looked up here, at kTableEntries steps over the function's domain
    // (evaluateFunction clamps t to it as well).
    const dl::SampledFunction& f = list.data().functions[s.function];
    mTableDomain = {f.domain[0], f.domain[1]};
    mTable.resize(size_t(kTableEntries) * mPixelBytes);
    float components[kMaxComponents] = {};
    float inks[render::kMaxOutputInks];
    const uint32_t n = list.colorSpace(s.space).components;
    for (uint32_t i = 0; i < kTableEntries; ++i) {
        const float t =
            mTableDomain[0] + (mTableDomain[1] - mTableDomain[0]) * float(i) / (kTableEntries - 1);
        render::evaluateFunction(f, std::span<const float>(&t, 1),
                                 std::span<float>(components, std::min(f.outputs, kMaxComponents)));
        converter.convert(s.space, std::span<const float>(components, n),
                          std::span<float>(inks, mInks));
        toWorkingPixel(inks, mInks, mAlpha, mFormat, mTable.data() + size_t(i) * mPixelBytes);
    }
}

void MeshPaint::buildGrid() {
    if (mTriangles.empty()) {
        mDeviceBounds = dl::Rect{};
        return;
    }
    int64_t x0 = std::numeric_limits<int64_t>::max(), y0 = x0;
    int64_t x1 = std::numeric_limits<int64_t>::min(), y1 = x1;
    for (const Triangle& t : mTriangles) {
        x0 = std::min<int64_t>(x0, t.minX);
        y0 = std::min<int64_t>(y0, t.minY);
        x1 = std::max<int64_t>(x1, t.maxX);
        y1 = std::max<int64_t>(y1, t.maxY);
    }
    const auto px = [&](int64_t v) { return std::ldexp(double(v), -mFixedShift); };
    mPixelMinX = px(x0), mPixelMinY = px(y0), mPixelMaxX = px(x1), mPixelMaxY = px(y1);
    mDeviceBounds = {float(mPixelMinX), float(mPixelMinY), float(mPixelMaxX), float(mPixelMaxY)};

    // Cells of about 4 triangles each if the triangles were spread evenly over the bounds;
    // coarser (doubling) while the grid or its entries (triangles × cells they overlap) would
    // pass their bounds. A 1 × 1 grid always fits (kMaxBucketEntries >= kMaxTriangles).
    const double area = std::max(1.0, (mPixelMaxX - mPixelMinX) * (mPixelMaxY - mPixelMinY));
    const double side = 2 * std::sqrt(area / double(mTriangles.size()));
    int64_t cell = std::max<int64_t>(1, std::llround(std::ldexp(std::max(1.0, side), mFixedShift)));
    BucketGrid& g = mGrid;
    for (;; cell *= 2) {
        const uint64_t columns = uint64_t((x1 - x0) / cell) + 1;
        const uint64_t rows = uint64_t((y1 - y0) / cell) + 1;
        if (columns * rows > kMaxBuckets) continue;
        uint64_t entries = 0;
        for (const Triangle& t : mTriangles) {
            entries += uint64_t((t.maxX - x0) / cell - (t.minX - x0) / cell + 1) *
                       uint64_t((t.maxY - y0) / cell - (t.minY - y0) / cell + 1);
            if (entries > kMaxBucketEntries) break;
        }
        if (entries > kMaxBucketEntries) continue;
        g.columns = uint32_t(columns);
        g.rows = uint32_t(rows);
        break;
    }
    g.x0 = x0, g.y0 = y0, g.cell = cell;
    g.offsets.assign(size_t(g.columns) * g.rows + 1, 0);
    const auto forEachCell = [&](const Triangle& t, auto&& visit) {
        const auto cx0 = uint32_t((t.minX - x0) / cell), cx1 = uint32_t((t.maxX - x0) / cell);
        const auto cy0 = uint32_t((t.minY - y0) / cell), cy1 = uint32_t((t.maxY - y0) / cell);
        for (uint32_t cy = cy0; cy <= cy1; ++cy)
            for (uint32_t cx = cx0; cx <= cx1; ++cx)
                visit(size_t(cy) * g.columns + cx);
    };
    for (const Triangle& t : mTriangles)
        forEachCell(t, [&](size_t c) { ++g.offsets[c + 1]; });
    for (size_t c = 1; c < g.offsets.size(); ++c)
        g.offsets[c] += g.offsets[c - 1];
    g.entries.resize(g.offsets.back());
    std::vector<uint32_t> cursor(g.offsets.begin(), g.offsets.end() - 1);
    for (uint32_t i = 0; i < mTriangles.size(); ++i) // ascending: paint order within each cell
        forEachCell(mTriangles[i], [&](size_t c) { g.entries[cursor[c]++] = i; });
}

bool MeshPaint::edgeWeights(const Triangle& t, int64_t X, int64_t Y,
                            std::array<int64_t, 3>& e) const {
    // Edge i runs from vertex i+1 to vertex i+2; E_i = A·(X − P.x) + B·(Y − P.y) with
    // A = P.y − Q.y, B = Q.x − P.x is twice the area of the sub-triangle opposite vertex i,
    // positive inside (the triangle's signed area is). A centre on an edge (E_i = 0) belongs
    // to the triangle that holds the centre moved by (+ε, +ε²), i.e. where E_i + A·ε + B·ε² > 0:
    // the top-left rule of GPU rasterizers (y down; left edges, then top edges own their
    // centres). Of two triangles sharing an edge exactly one has such a centre, and a vertex
    // shared by a fan belongs to one of them, so nothing is missed or painted twice. Exact
    // integers make both triangles see the same E_i, with opposite signs.
    bool inside = true;
    for (int i = 0; i < 3; ++i) {
        const int32_t* p = &mFixed[2 * size_t(t.v[(i + 1) % 3])];
        const int32_t* q = &mFixed[2 * size_t(t.v[(i + 2) % 3])];
        const int64_t a = int64_t(p[1]) - q[1], b = int64_t(q[0]) - p[0];
        e[i] = a * (X - p[0]) + b * (Y - p[1]);
        const bool ownsZero = a > 0 || (a == 0 && b > 0);
        inside = inside && (e[i] > 0 || (e[i] == 0 && ownsZero));
    }
    return inside;
}

void MeshPaint::resolveWinners(const int64_t* X, int64_t Y, uint32_t n, uint32_t* winner) const {
    const BucketGrid& g = mGrid;
    const int64_t row = floorDiv(Y - g.y0, g.cell);
    if (row < 0 || row >= g.rows) return;
    std::array<int64_t, 3> e;
    for (uint32_t k = 0; k < n;) {
        // The run of centres [k, end) that fall in the same bucket column.
        const int64_t column = floorDiv(X[k] - g.x0, g.cell);
        uint32_t end = k + 1;
        while (end < n && floorDiv(X[end] - g.x0, g.cell) == column)
            ++end;
        if (column >= 0 && column < g.columns) {
            const size_t c = size_t(row) * g.columns + size_t(column);
            // Ascending paint order: a later triangle that contains a centre overwrites.
            for (uint32_t i = g.offsets[c]; i < g.offsets[c + 1]; ++i) {
                const Triangle& t = mTriangles[g.entries[i]];
                if (Y < t.minY || Y > t.maxY) continue;
                for (uint32_t j = k; j < end && X[j] <= t.maxX; ++j)
                    if (X[j] >= t.minX && edgeWeights(t, X[j], Y, e)) winner[j] = g.entries[i];
            }
        }
        k = end;
    }
}

void MeshPaint::shadeWinners(float x, float y, const int64_t* X, int64_t Y, const uint32_t* winner,
                             uint32_t n, uint8_t* out) const {
    // Gouraud shading (§8.7.4.5.5): the vertex quantities are interpolated linearly (by the
    // barycentric weights E_i / ΣE) in the shading's space, then turned into a color. With a
    // function, t goes through the table; direct components are converted per pixel (batched
    // through convertMany), since conversions (ICC, tint transforms) are not linear and the
    // interpolation must happen before them.
    float components[kChunk * kMaxComponents];
    float inks[kChunk * render::kMaxOutputInks];
    uint32_t slot[kChunk];
    uint32_t shaded = 0;
    std::array<int64_t, 3> e;
    for (uint32_t k = 0; k < n; ++k) {
        if (winner[k] == kNoTriangle) continue;
        if (mHasBBox) {
            const dl::Point p = mDeviceToShading.apply({x + float(k) + 0.5f, y + 0.5f});
            if (p.x < mBBox.x0 || p.x > mBBox.x1 || p.y < mBBox.y0 || p.y > mBBox.y1) continue;
        }
        const Triangle& t = mTriangles[winner[k]];
        edgeWeights(t, X[k], Y, e);
        const double sum = double(e[0] + e[1] + e[2]);
        const double w[3] = {double(e[0]) / sum, double(e[1]) / sum, double(e[2]) / sum};
        const float* v0 = &mValues[size_t(t.v[0]) * mValueCount];
        const float* v1 = &mValues[size_t(t.v[1]) * mValueCount];
        const float* v2 = &mValues[size_t(t.v[2]) * mValueCount];
        if (mHasFunction) {
            const double value = w[0] * v0[0] + w[1] * v1[0] + w[2] * v2[0];
            const double span = double(mTableDomain[1]) - mTableDomain[0];
            const double s = span != 0 ? std::clamp((value - mTableDomain[0]) / span, 0.0, 1.0) : 0;
            const auto i = size_t(std::lround(s * (kTableEntries - 1)));
            std::memcpy(out + size_t(k) * mPixelBytes, &mTable[i * mPixelBytes], mPixelBytes);
            continue;
        }
        float* c = components + size_t(shaded) * mValueCount;
        for (uint32_t j = 0; j < mValueCount; ++j)
            c[j] = float(w[0] * v0[j] + w[1] * v1[j] + w[2] * v2[j]);
        slot[shaded++] = k;
    }
    if (shaded == 0) return;
    mConverter->convertMany(mSpace, components, shaded, inks);
    for (uint32_t j = 0; j < shaded; ++j)
        toWorkingPixel(inks + size_t(j) * mInks, mInks, mAlpha, mFormat,
                       out + size_t(slot[j]) * mPixelBytes);
}

void MeshPaint::shadeRow(float x, float y, uint32_t count, uint8_t* out) const {
    std::memset(out, 0, size_t(count) * mPixelBytes);
    if (mTriangles.empty() || count == 0) return;
    // Only centres within the mesh's bounds (a pixel of margin; the exact test follows) are
    // converted to fixed point, so that no far-off centre leaves the fixed range.
    const double cy = double(y) + 0.5;
    if (!(cy >= mPixelMinY - 1 && cy <= mPixelMaxY + 1)) return;
    const int64_t Y = std::llround(std::ldexp(cy, mFixedShift));
    const double first = std::ceil(mPixelMinX - 0.5 - double(x)) - 1;
    const double last = std::floor(mPixelMaxX - 0.5 - double(x)) + 1;
    if (!(first < double(count)) || !(last >= 0)) return;
    const auto begin = uint32_t(std::max(0.0, first));
    const auto end = uint32_t(std::min(double(count) - 1, last)) + 1;
    int64_t X[kChunk];
    uint32_t winner[kChunk];
    for (uint32_t k0 = begin; k0 < end; k0 += kChunk) {
        const uint32_t n = std::min(kChunk, end - k0);
        for (uint32_t k = 0; k < n; ++k) {
            X[k] = std::llround(std::ldexp(double(x) + double(k0 + k) + 0.5, mFixedShift));
            winner[k] = kNoTriangle;
        }
        resolveWinners(X, Y, n, winner);
        shadeWinners(x + float(k0), y, X, Y, winner, n, out + size_t(k0) * mPixelBytes);
    }
}

dl::Point MeshPaint::vertex(uint32_t t, uint32_t k) const {
    const int32_t* f = &mFixed[2 * size_t(mTriangles[t].v[k])];
    return {float(std::ldexp(double(f[0]), -mFixedShift)),
            float(std::ldexp(double(f[1]), -mFixedShift))};
}

std::vector<float> MeshPaint::outputVertexColors() const {
    if (mHasFunction || mTriangles.empty()) return {};
    const size_t vertices = mValues.size() / mValueCount;
    std::vector<float> inks(vertices * mInks);
    mConverter->convertMany(mSpace, mValues.data(), vertices, inks.data());
    // Probes: each triangle's centroid and edge midpoints, converted in batches, against the
    // same mix of its converted vertices.
    constexpr float kProbe[4][3] = {
        {1.0f / 3, 1.0f / 3, 1.0f / 3}, {0.5f, 0.5f, 0}, {0, 0.5f, 0.5f}, {0.5f, 0, 0.5f}};
    constexpr size_t kBatchTriangles = 2048;
    std::vector<float> probes, mixed, converted;
    for (size_t first = 0; first < mTriangles.size(); first += kBatchTriangles) {
        const size_t count = std::min(kBatchTriangles, mTriangles.size() - first);
        probes.assign(count * 4 * mValueCount, 0.0f);
        mixed.assign(count * 4 * mInks, 0.0f);
        for (size_t t = 0; t < count; ++t)
            for (uint32_t k = 0; k < 4; ++k)
                for (uint32_t v = 0; v < 3; ++v) {
                    const uint32_t vertex = mTriangles[first + t].v[v];
                    const float w = kProbe[k][v];
                    for (uint32_t j = 0; j < mValueCount; ++j)
                        probes[(t * 4 + k) * mValueCount + j] +=
                            w * mValues[size_t(vertex) * mValueCount + j];
                    for (uint32_t j = 0; j < mInks; ++j)
                        mixed[(t * 4 + k) * mInks + j] += w * inks[size_t(vertex) * mInks + j];
                }
        converted.resize(mixed.size());
        mConverter->convertMany(mSpace, probes.data(), count * 4, converted.data());
        for (size_t i = 0; i < mixed.size(); ++i)
            if (std::fabs(converted[i] - mixed[i]) > kAffineTolerance) return {};
    }
    const bool complement = render::isNChannel(mFormat);
    std::vector<float> out(vertices * (mInks + 1));
    for (size_t v = 0; v < vertices; ++v) {
        float* o = &out[v * (mInks + 1)];
        for (uint32_t j = 0; j < mInks; ++j) {
            const float ink = inks[v * mInks + j];
            o[j] = std::clamp(complement ? 1.0f - ink : ink, 0.0f, 1.0f) * mAlpha;
        }
        o[mInks] = mAlpha;
    }
    return out;
}

std::span<const float> MeshPaint::value(uint32_t t, uint32_t k) const {
    return std::span<const float>(mValues).subspan(size_t(mTriangles[t].v[k]) * mValueCount,
                                                   mValueCount);
}

} // namespace tessera::scene
