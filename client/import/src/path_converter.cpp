#include "path_converter.h"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace tessera::import {
namespace {

PathConverter& self(void* arg) { return *static_cast<PathConverter*>(arg); }

// C callbacks for fz_walk_path. They run inside MuPDF's walker, so no C++ exception may leave
// them: allocation failure sets mFailed and later steps are skipped.
template <typename F> void guarded(void* arg, F&& step) {
    PathConverter& c = self(arg);
    if (c.mFailed) return;
    try {
        step(c);
    } catch (...) {
        c.mFailed = true;
    }
}

void walkMoveTo(fz_context*, void* arg, float x, float y) {
    guarded(arg, [&](PathConverter& c) { c.moveTo(x, y); });
}
void walkLineTo(fz_context*, void* arg, float x, float y) {
    guarded(arg, [&](PathConverter& c) { c.lineTo(x, y); });
}
void walkCurveTo(fz_context*, void* arg, float x1, float y1, float x2, float y2, float x3,
                 float y3) {
    guarded(arg, [&](PathConverter& c) { c.cubicTo(x1, y1, x2, y2, x3, y3); });
}
void walkClose(fz_context*, void* arg) {
    guarded(arg, [&](PathConverter& c) { c.close(); });
}
void walkQuadTo(fz_context*, void* arg, float x1, float y1, float x2, float y2) {
    guarded(arg, [&](PathConverter& c) { c.quadTo(x1, y1, x2, y2); });
}
void walkRectTo(fz_context*, void* arg, float x1, float y1, float x2, float y2) {
    guarded(arg, [&](PathConverter& c) { c.rect(x1, y1, x2, y2); });
}

// curvetov / curvetoy are left null: fz_walk_path then calls curveto with the implied control
// point (fitz/path.h), which is exactly PDF's v and y.
const fz_path_walker kWalker = {walkMoveTo, walkLineTo, walkCurveTo, walkClose,
                                walkQuadTo, nullptr,    nullptr,     walkRectTo};

dl::LineJoin convertJoin(fz_linejoin join) {
    switch (join) {
    case FZ_LINEJOIN_ROUND: return dl::LineJoin::kRound;
    case FZ_LINEJOIN_BEVEL: return dl::LineJoin::kBevel;
    case FZ_LINEJOIN_MITER:
    case FZ_LINEJOIN_MITER_XPS: // XPS clips over-long miters instead of bevelling: close enough
    default: return dl::LineJoin::kMiter;
    }
}

dl::LineCap convertCap(fz_linecap cap, Warnings& warnings) {
    switch (cap) {
    case FZ_LINECAP_ROUND: return dl::LineCap::kRound;
    case FZ_LINECAP_SQUARE: return dl::LineCap::kSquare;
    case FZ_LINECAP_TRIANGLE: // XPS only; round is the nearest shape the display list has
        warnings.add("triangle line cap");
        return dl::LineCap::kRound;
    case FZ_LINECAP_BUTT:
    default: return dl::LineCap::kButt;
    }
}

/// Dashes valid for the display list, or empty (solid) for arrays PDF calls errors.
std::vector<float> convertDashes(const fz_stroke_state& s, float& phase, Warnings& warnings) {
    std::vector<float> dashes;
    const int count = std::min(s.dash_len, static_cast<int>(std::size(s.dash_list)));
    double sum = 0;
    for (int i = 0; i < count; ++i) {
        const float d = s.dash_list[i];
        if (!std::isfinite(d) || d < 0) {
            warnings.add("invalid dash array");
            return {};
        }
        sum += d;
        dashes.push_back(d);
    }
    if (count > 0 && !(sum > 0)) {
        warnings.add("invalid dash array");
        return {};
    }
    // An odd count repeats the array, so the pattern's period is twice its sum (PDF §8.4.3.6).
    const double period = (count % 2 == 1) ? 2 * sum : sum;
    double p = std::isfinite(s.dash_phase) ? s.dash_phase : 0.0;
    if (period > 0) {
        p = std::fmod(p, period);
        if (p < 0) p += period;
    }
    phase = static_cast<float>(p);
    return dashes;
}

} // namespace

bool PathConverter::append(fz_context* ctx, const fz_path* path) {
    if (path) fz_walk_path(ctx, path, &kWalker, this);
    return !mFailed;
}

void PathConverter::ensureSubpath() {
    // After a close MuPDF continues from the subpath's start without telling the walker.
    if (!mOpen && mHasStart) {
        mTarget.moveTo(mStartX, mStartY);
        mOpen = true;
    }
}

void PathConverter::moveTo(float x, float y) {
    mTarget.moveTo(x, y);
    mStartX = x;
    mStartY = y;
    mOpen = mHasStart = true;
}

void PathConverter::lineTo(float x, float y) {
    ensureSubpath();
    if (mOpen) mTarget.lineTo(x, y);
}

void PathConverter::quadTo(float x1, float y1, float x2, float y2) {
    ensureSubpath();
    if (mOpen) mTarget.quadTo(x1, y1, x2, y2);
}

void PathConverter::cubicTo(float x1, float y1, float x2, float y2, float x3, float y3) {
    ensureSubpath();
    if (mOpen) mTarget.cubicTo(x1, y1, x2, y2, x3, y3);
}

void PathConverter::close() {
    if (!mOpen) return;
    mTarget.close();
    mOpen = false;
}

void PathConverter::rect(float x1, float y1, float x2, float y2) {
    // fz_rectto: moveto x1 y1, lineto x2 y1, x2 y2, x1 y2, closepath (fitz/path.h).
    moveTo(x1, y1);
    mTarget.lineTo(x2, y1).lineTo(x2, y2).lineTo(x1, y2).close();
    mOpen = false;
}

bool ConvertedStroke::operator==(const ConvertedStroke& o) const {
    const dl::StrokeStyle &a = style, &b = o.style;
    return a.width == b.width && a.join == b.join && a.cap == b.cap &&
           a.miterLimit == b.miterLimit && a.dashPhase == b.dashPhase && dashes == o.dashes;
}

ConvertedStroke convertStroke(const fz_stroke_state* state, Warnings& warnings) {
    const fz_stroke_state& s = state ? *state : fz_default_stroke_state;
    ConvertedStroke out;
    out.style.width = std::isfinite(s.linewidth) ? std::fabs(s.linewidth) : 1.0f;
    out.style.join = convertJoin(s.linejoin);
    out.style.cap = convertCap(s.start_cap, warnings);
    if (s.end_cap != s.start_cap) warnings.add("differing line caps");
    out.style.miterLimit = std::isfinite(s.miterlimit) ? std::max(1.0f, s.miterlimit) : 10.0f;
    out.dashes = convertDashes(s, out.style.dashPhase, warnings);
    if (!out.dashes.empty() && s.dash_cap != s.start_cap) warnings.add("differing dash caps");
    return out;
}

} // namespace tessera::import
