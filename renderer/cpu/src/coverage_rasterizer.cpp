#include "coverage_rasterizer.h"

#include <algorithm>
#include <bit>
#include <cmath>

namespace tessera::cpu {

void CoverageRasterizer::reset(uint32_t width, uint32_t height) {
    mWidth = width;
    mHeight = height;
    // Two spare columns: an edge at the right border writes one or two cells past the last
    // pixel. Those cells only feed prefix sums of pixels we never read, so they are never
    // marked or cleared. A different width lays rows out differently and would expose that
    // residue as coverage, so then the whole area is cleared once.
    const uint32_t stride = width + 2;
    mWordsPerRow = (width + 63) / 64;
    const size_t cells = size_t(stride) * height;
    if (stride != mStride || mArea.size() < cells)
        mArea.assign(std::max(cells, mArea.size()), 0.0f);
    mStride = stride;
    if (mTouched.size() < size_t(mWordsPerRow) * height)
        mTouched.assign(size_t(mWordsPerRow) * height, 0);
    if (mRowCoverage.size() < width) mRowCoverage.resize(width);
    mMinRow = int32_t(height);
    mMaxRow = -1;
}

void CoverageRasterizer::addPath(const render::FlatPath& path, float originX, float originY,
                                 const dl::Rect& bounds) {
    // A path within a million pixels of the page (all of them, in practice) clips its edges in
    // float; one reaching further, or with non-finite points, in double (addFarPath), where
    // float differences would overflow.
    constexpr float kNear = 1e6f;
    if (!(bounds.x0 > -kNear && bounds.y0 > -kNear && bounds.x1 < kNear && bounds.y1 < kNear))
        return addFarPath(path, originX, originY);
    addEdges<false>(path, originX, originY);
}

void CoverageRasterizer::addFarPath(const render::FlatPath& path, float originX, float originY) {
    addEdges<true>(path, originX, originY);
}

template <bool kFar>
void CoverageRasterizer::addEdges(const render::FlatPath& path, float originX, float originY) {
    uint32_t begin = 0;
    for (uint32_t end : path.contourEnds) {
        if (end - begin >= 2) {
            const dl::Point* p = &path.points[begin];
            const uint32_t n = end - begin;
            for (uint32_t i = 0; i < n; ++i) {
                const dl::Point a = p[i], b = p[i + 1 == n ? 0 : i + 1];
                const float x0 = a.x - originX, y0 = a.y - originY;
                const float x1 = b.x - originX, y1 = b.y - originY;
                if constexpr (kFar) {
                    // Beyond ±1e15 a coordinate is held at that bound (an infinite one
                    // included), which keeps every edge's effect on the tile within 1e-15 of a
                    // pixel of its own; NaN drops the edge.
                    if (std::isnan(x0) || std::isnan(y0) || std::isnan(x1) || std::isnan(y1))
                        continue;
                    const auto held = [](float v) { return std::clamp(double(v), -1e15, 1e15); };
                    clipToRows(held(x0), held(y0), held(x1), held(y1));
                } else {
                    clipToRows(x0, y0, x1, y1);
                }
            }
        }
        begin = end;
    }
}

template <typename T> void CoverageRasterizer::clipToRows(T x0, T y0, T x1, T y1) {
    const T w = T(mWidth), h = T(mHeight);
    if (y0 == y1 || std::max(y0, y1) <= T(0) || std::min(y0, y1) >= h) return;
    if (std::min(x0, x1) >= w) return; // right of the tile: no pixel's prefix sum sees it
    // Clip to the tile's rows.
    if (y0 < T(0) || y0 > h || y1 < T(0) || y1 > h) {
        const T dxdy = (x1 - x0) / (y1 - y0);
        auto clampY = [&](T& x, T& y) {
            const T yc = std::clamp(y, T(0), h);
            x += (yc - y) * dxdy;
            y = yc;
        };
        clampY(x0, y0);
        clampY(x1, y1);
        if (y0 == y1) return;
    }
    clipToColumns(x0, y0, x1, y1);
}

template <typename T> void CoverageRasterizer::clipToColumns(T x0, T y0, T x1, T y1) {
    const T w = T(mWidth);
    const auto add = [this](T ax, T ay, T bx, T by) {
        accumulate(float(ax), float(ay), float(bx), float(by));
    };
    if (x0 >= T(0) && x1 >= T(0) && x0 <= w && x1 <= w) return add(x0, y0, x1, y1);
    if (std::max(x0, x1) <= T(0)) return add(T(0), y0, T(0), y1);
    // Split where the edge crosses x = 0 and x = w. Left of the tile the edge still changes the
    // winding of every pixel to its right, so it becomes a vertical edge on the border; right
    // of the tile it affects nothing.
    const T dydx = (y1 - y0) / (x1 - x0);
    if ((x0 < T(0)) != (x1 < T(0))) {
        const T ym = y0 + (T(0) - x0) * dydx;
        if (x0 < T(0)) {
            add(T(0), y0, T(0), ym);
            x0 = T(0), y0 = ym;
        } else {
            clipToColumns(x0, y0, T(0), ym);
            add(T(0), ym, T(0), y1);
            return;
        }
    }
    if ((x0 > w) != (x1 > w)) {
        const T ym = y0 + (w - x0) * dydx;
        if (x0 > w)
            x0 = w, y0 = ym;
        else
            x1 = w, y1 = ym;
    } else if (x0 > w) {
        return;
    }
    add(x0, y0, x1, y1);
}

void CoverageRasterizer::markCells(uint32_t row, uint32_t from, uint32_t to) {
    to = std::min(to, mWidth - 1);
    if (from > to) return;
    uint64_t* bits = &mTouched[size_t(row) * mWordsPerRow];
    const uint32_t wf = from >> 6, wt = to >> 6;
    const uint64_t lo = ~0ull << (from & 63), hi = ~0ull >> (63 - (to & 63));
    if (wf == wt) {
        bits[wf] |= lo & hi;
        return;
    }
    bits[wf] |= lo;
    for (uint32_t i = wf + 1; i < wt; ++i)
        bits[i] = ~0ull;
    bits[wt] |= hi;
}

// Adds one edge, already inside [0, w] × [0, h], to the accumulation buffer: for each row
// it crosses, the exact area of each pixel lying to the right of the edge, times the edge's
// vertical extent in that row and its direction.
void CoverageRasterizer::accumulate(float x0, float y0, float x1, float y1) {
    if (y0 == y1) return;
    float dir = 1.0f;
    if (y0 > y1) {
        std::swap(x0, x1);
        std::swap(y0, y1);
        dir = -1.0f;
    }
    const float w = float(mWidth);
    const float dxdy = (x1 - x0) / (y1 - y0);
    // An edge whose height is too small for its slope to be a float covers no area worth a
    // level (and would make its x NaN).
    if (!(std::fabs(dxdy) < 3e38f)) return;
    const int32_t rowBegin = int32_t(y0);
    const int32_t rowEnd = std::min(int32_t(mHeight), int32_t(std::ceil(y1)));
    mMinRow = std::min(mMinRow, rowBegin);
    mMaxRow = std::max(mMaxRow, rowEnd - 1);
    float x = x0;
    for (int32_t row = rowBegin; row < rowEnd; ++row) {
        const float bottom = std::min(float(row + 1), y1);
        const float d = (bottom - std::max(float(row), y0)) * dir;
        const float xNext = std::clamp(x0 + (bottom - y0) * dxdy, 0.0f, w);
        const float xa = std::min(x, xNext), xb = std::max(x, xNext);
        x = xNext;
        float* a = &mArea[size_t(row) * mStride];
        const float xaFloor = std::floor(xa);
        const int32_t ia = int32_t(xaFloor), ib = int32_t(std::ceil(xb));
        if (ib <= ia + 1) {
            // Inside one pixel column: the covered part is 1 − (mean x − column start).
            const float xm = 0.5f * (xa + xb) - xaFloor;
            a[ia] += d - d * xm;
            a[ia + 1] += d * xm;
            markCells(uint32_t(row), uint32_t(ia), uint32_t(ia + 1));
            continue;
        }
        // Across several columns: a triangle in the first, trapezoids in between, the rest of
        // the area in the last (prefix sums reach exactly d after ib).
        const float s = 1.0f / (xb - xa);
        const float fa = xa - xaFloor;
        const float a0 = 0.5f * s * (1.0f - fa) * (1.0f - fa);
        const float fb = xb - float(ib - 1);
        const float am = 0.5f * s * fb * fb;
        a[ia] += d * a0;
        if (ib == ia + 2) {
            a[ia + 1] += d * (1.0f - a0 - am);
        } else {
            const float a1 = s * (1.5f - fa);
            a[ia + 1] += d * (a1 - a0);
            const float ds = d * s;
            for (int32_t i = ia + 2; i < ib - 1; ++i)
                a[i] += ds;
            const float a2 = a1 + float(ib - ia - 3) * s;
            a[ib - 1] += d * (1.0f - a2 - am);
        }
        a[ib] += d * am;
        markCells(uint32_t(row), uint32_t(ia), uint32_t(ib));
    }
}

namespace {

template <bool kEvenOdd> inline uint32_t coverageOf(float accumulated, bool antialias) {
    float v = std::fabs(accumulated);
    if constexpr (kEvenOdd) {
        v -= 2.0f * std::floor(v * 0.5f);
        if (v > 1.0f) v = 2.0f - v;
    } else {
        v = std::min(v, 1.0f);
    }
    if (!antialias) return v >= 0.5f ? 255u : 0u;
    return uint32_t(v * 255.0f + 0.5f);
}

} // namespace

template <bool kEvenOdd>
void CoverageRasterizer::sweepRows(bool antialias, CoverageSink& sink, RowObserver* rows) {
    for (int32_t row = mMinRow; row <= mMaxRow; ++row) {
        uint64_t* bits = &mTouched[size_t(row) * mWordsPerRow];
        float* a = &mArea[size_t(row) * mStride];
        if (rows != nullptr) {
            // The runs go from the first touched cell to the last (a span runs on past it
            // only to the tile's edge, told apart below).
            uint32_t first = 0, last = mWordsPerRow;
            while (first < mWordsPerRow && bits[first] == 0)
                ++first;
            if (first == mWordsPerRow) continue; // nothing in this row
            while (bits[last - 1] == 0)
                --last;
            const uint32_t x0 = first * 64 + uint32_t(std::countr_zero(bits[first]));
            const uint32_t x1 = (last - 1) * 64 + 64 - uint32_t(std::countl_zero(bits[last - 1]));
            rows->row(uint32_t(row), x0, std::min(x1, mWidth));
        }
        float sum = 0.0f;
        uint32_t x = 0;
        for (uint32_t wi = 0; wi < mWordsPerRow; ++wi) {
            uint64_t word = bits[wi];
            if (word == 0) continue;
            bits[wi] = 0;
            while (word != 0) {
                const uint32_t bit = uint32_t(std::countr_zero(word));
                const uint64_t rest = ~(word >> bit);
                const uint32_t len = rest == 0 ? 64 - bit : uint32_t(std::countr_zero(rest));
                word &= len + bit >= 64 ? 0 : ~0ull << (bit + len);
                const uint32_t cx = wi * 64 + bit;
                if (cx > x) {
                    const uint32_t c = coverageOf<kEvenOdd>(sum, antialias);
                    if (c != 0) sink.span(uint32_t(row), x, cx, c);
                }
                uint8_t* cov = &mRowCoverage[cx];
                for (uint32_t i = 0; i < len; ++i) {
                    sum += a[cx + i];
                    a[cx + i] = 0.0f;
                    cov[i] = uint8_t(coverageOf<kEvenOdd>(sum, antialias));
                }
                sink.cells(uint32_t(row), cx, len, cov);
                x = cx + len;
            }
        }
        if (x < mWidth) {
            const uint32_t c = coverageOf<kEvenOdd>(sum, antialias);
            if (c != 0) {
                if (rows != nullptr) rows->row(uint32_t(row), x, mWidth);
                sink.span(uint32_t(row), x, mWidth, c);
            }
        }
    }
    mMinRow = int32_t(mHeight);
    mMaxRow = -1;
}

void CoverageRasterizer::sweep(dl::FillRule rule, bool antialias, CoverageSink& sink,
                               RowObserver* rows) {
    if (isEmpty()) return;
    if (rule == dl::FillRule::kEvenOdd)
        sweepRows<true>(antialias, sink, rows);
    else
        sweepRows<false>(antialias, sink, rows);
}

} // namespace tessera::cpu
