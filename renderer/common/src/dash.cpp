#include "tessera/render/dash.h"

#include "dash_internal.h"
#include "vec_math.h"

#include <algorithm>
#include <cmath>

namespace tessera::render {
namespace detail {
namespace {

using dl::Point;

/// Where a contour starts in the pattern: element index, its remaining length, on or off.
/// The pattern is walked with `on` toggling at every element, so an odd-length array repeats
/// with the roles swapped, which is PDF's concatenation rule (§8.4.3.6).
struct DashState {
    size_t index = 0;
    float remaining = 0;
    bool on = true;
};

DashState startState(std::span<const float> dashes, float phase) {
    float sum = 0;
    for (const float d : dashes) sum += d;
    const float period = dashes.size() % 2 == 0 ? sum : 2 * sum;
    float offset = std::fmod(phase, period);
    if (!(offset >= 0)) offset = offset < 0 ? offset + period : 0; // negative, or NaN phase
    DashState s;
    // Stop as soon as the offset reaches zero, so that a zero-length first dash (a dot) at
    // phase 0 is drawn rather than skipped (Cairo's rule).
    while (offset > 0 && offset >= dashes[s.index]) {
        offset -= dashes[s.index];
        s.on = !s.on;
        s.index = (s.index + 1) % dashes.size();
    }
    s.remaining = dashes[s.index] - offset;
    return s;
}

/// Appends dashes of one contour to the output, with the optional side data.
class DashWriter {
public:
    DashWriter(FlatPath& out, std::vector<uint8_t>* smooth, std::vector<Point>* directions)
        : mOut(out), mSmooth(smooth), mDirections(directions) {}

    void begin(Point p, Point direction) {
        push(p, 0);
        if (mDirections) mDirections->push_back(direction);
    }
    void vertex(Point p, uint8_t smooth) { push(p, smooth); }
    void end(Point p) {
        push(p, 0);
        endContour(0);
    }
    void endContour(uint8_t closed) {
        mOut.contourEnds.push_back(static_cast<uint32_t>(mOut.points.size()));
        mOut.contourClosed.push_back(closed);
    }
    /// Copies a contour unchanged.
    void copy(std::span<const Point> points, std::span<const uint8_t> smooth, uint8_t closed,
              Point direction) {
        if (mDirections) mDirections->push_back(direction);
        mOut.points.insert(mOut.points.end(), points.begin(), points.end());
        if (mSmooth) {
            if (smooth.empty()) mSmooth->resize(mOut.points.size(), 0);
            else mSmooth->insert(mSmooth->end(), smooth.begin(), smooth.end());
        }
        endContour(closed);
    }
    /// Turns the one dash covering a closed contour back into that closed contour: drops the
    /// repeated start point at its end.
    void closeSingleDash() {
        mOut.points.pop_back();
        if (mSmooth) mSmooth->pop_back();
        mOut.contourEnds.back() = static_cast<uint32_t>(mOut.points.size());
        mOut.contourClosed.back() = 1;
    }
    /// Joins the last dash to the first dash of the same contour, which starts at point
    /// `firstPoint` and is contour `firstContour`: the dash that runs through the closing point.
    void mergeLastIntoFirst(size_t firstPoint, size_t firstContour);

    FlatPath& out() { return mOut; }

private:
    void push(Point p, uint8_t smooth) {
        mOut.points.push_back(p);
        if (mSmooth) mSmooth->push_back(smooth);
    }

    FlatPath& mOut;
    std::vector<uint8_t>* mSmooth;
    std::vector<Point>* mDirections;
};

void DashWriter::mergeLastIntoFirst(size_t firstPoint, size_t firstContour) {
    auto& ends = mOut.contourEnds;
    const size_t firstEnd = ends[firstContour], firstCount = firstEnd - firstPoint;
    const size_t total = mOut.points.size();
    // Move the first dash behind the last one, then drop its first point, which repeats the
    // last dash's final point (the contour's start).
    auto rotateErase = [&](auto& v) {
        std::rotate(v.begin() + static_cast<ptrdiff_t>(firstPoint),
                    v.begin() + static_cast<ptrdiff_t>(firstEnd), v.end());
        v.erase(v.begin() + static_cast<ptrdiff_t>(total - firstCount));
    };
    rotateErase(mOut.points);
    if (mSmooth) rotateErase(*mSmooth);
    for (size_t c = firstContour + 1; c < ends.size(); ++c) ends[c] -= static_cast<uint32_t>(firstCount);
    ends.back() = static_cast<uint32_t>(mOut.points.size());
    ends.erase(ends.begin() + static_cast<ptrdiff_t>(firstContour));
    mOut.contourClosed.erase(mOut.contourClosed.begin() + static_cast<ptrdiff_t>(firstContour));
    if (mDirections) mDirections->erase(mDirections->begin() + static_cast<ptrdiff_t>(firstContour));
}

/// Total length of a contour, including the closing segment when closed.
float contourLength(std::span<const Point> points, bool closed) {
    float total = 0;
    for (size_t i = 1; i < points.size(); ++i) total += length(points[i] - points[i - 1]);
    if (closed && points.size() > 1) total += length(points.front() - points.back());
    return total;
}

/// Dashes one contour of non-zero length. Walks its segments, cutting where pattern elements
/// end; `smooth` is empty or has one flag per point.
void dashContour(std::span<const Point> points, std::span<const uint8_t> smooth, bool closed,
                 std::span<const float> dashes, DashState state, DashWriter& writer) {
    const size_t n = points.size();
    const size_t firstPoint = writer.out().points.size();
    const size_t firstContour = writer.out().contourCount();
    const bool startsOn = state.on;
    size_t dashCount = 0;
    bool first = true;
    const size_t segments = closed ? n : n - 1;
    for (size_t s = 0; s < segments; ++s) {
        const Point a = points[s], b = points[(s + 1) % n];
        const float len = length(b - a);
        if (!(len > 0)) continue; // zero-length segments neither advance nor cut
        const Point dir = (b - a) / len;
        if (first && state.on) writer.begin(a, dir);
        first = false;
        float pos = 0;
        while (len - pos > state.remaining) { // the element ends strictly inside the segment
            pos += state.remaining;
            const Point cut = lerp(a, b, pos / len);
            if (state.on) {
                writer.end(cut);
                ++dashCount;
            } else {
                writer.begin(cut, dir);
            }
            state.on = !state.on;
            state.index = (state.index + 1) % dashes.size();
            state.remaining = dashes[state.index];
        }
        state.remaining -= len - pos;
        const bool interior = s + 1 < n && !smooth.empty();
        if (state.on) writer.vertex(b, interior ? smooth[s + 1] : 0);
    }
    if (!state.on) return;
    writer.endContour(0); // the dash still open at the end of the contour
    if (!closed || !startsOn) return;
    if (dashCount == 0) writer.closeSingleDash();
    else writer.mergeLastIntoFirst(firstPoint, firstContour);
}

/// Rough count of the dashes `path` would produce, to refuse runaway patterns before any work.
double estimateDashCount(const FlatPath& path, std::span<const float> dashes) {
    double sum = 0;
    for (const float d : dashes) sum += d;
    const bool even = dashes.size() % 2 == 0;
    const double period = even ? sum : 2 * sum;
    const double onPerPeriod = even ? static_cast<double>(dashes.size() / 2)
                                    : static_cast<double>(dashes.size());
    double count = 0;
    for (size_t c = 0; c < path.contourCount(); ++c) {
        const double len = contourLength(path.contour(c), path.contourClosed[c] != 0);
        count += (len / period + 1) * onPerPeriod;
    }
    return count;
}

} // namespace

bool dashPolyline(const FlatPath& path, std::span<const uint8_t> smoothIn,
                  std::span<const float> dashes, float phase, FlatPath& out,
                  std::vector<uint8_t>* smoothOut, std::vector<Point>* startDirections) {
    if (!isDashPatternUsable(dashes)) return false;
    if (!(estimateDashCount(path, dashes) <= static_cast<double>(kMaxDashes))) return false;
    const DashState start = startState(dashes, phase);
    DashWriter writer(out, smoothOut, startDirections);
    for (size_t c = 0; c < path.contourCount(); ++c) {
        const std::span<const Point> points = path.contour(c);
        const bool closed = path.contourClosed[c] != 0;
        const std::span<const uint8_t> smooth =
            smoothIn.empty() ? smoothIn : smoothIn.subspan(path.contourBegin(c), points.size());
        if (contourLength(points, closed) > 0) {
            dashContour(points, smooth, closed, dashes, start, writer);
        } else if (start.on) {
            writer.copy(points, smooth, closed ? 1 : 0, {1, 0});
        }
    }
    return true;
}

} // namespace detail

bool isDashPatternUsable(std::span<const float> dashes) {
    if (dashes.empty()) return false;
    float sum = 0;
    for (const float d : dashes) {
        if (!(d >= 0) || !std::isfinite(d)) return false;
        sum += d;
    }
    return sum > 0 && std::isfinite(sum);
}

bool dashPath(const FlatPath& path, std::span<const float> dashes, float phase, FlatPath& out) {
    return detail::dashPolyline(path, {}, dashes, phase, out, nullptr, nullptr);
}

} // namespace tessera::render
