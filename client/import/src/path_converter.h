#pragma once
/// \file
/// fz_path → dl path verbs and points, and fz_stroke_state → dl::StrokeStyle.

#include "mupdf.h"
#include "warnings.h"

#include "tessera/dl/builder.h"

#include <vector>

namespace tessera::import {

/// Appends MuPDF paths to one dl::PathBuilder, in the path's own coordinates.
///
/// MuPDF's walker continues a subpath after closepath without a moveto (the current point is
/// back at the subpath's start); the display list needs an explicit kMoveTo there, which this
/// inserts. Not thread-safe; one per translation.
class PathConverter {
public:
    explicit PathConverter(dl::PathBuilder& target) : mTarget(target) {}

    /// Walks `path` into the target. Returns false if memory ran out (the target is then
    /// partial). Never throws, never longjmps (the walker callbacks do not raise MuPDF errors).
    bool append(fz_context* ctx, const fz_path* path);

    // Walker steps, public for the C callbacks in the .cpp.
    void moveTo(float x, float y);
    void lineTo(float x, float y);
    void quadTo(float x1, float y1, float x2, float y2);
    void cubicTo(float x1, float y1, float x2, float y2, float x3, float y3);
    void close();
    void rect(float x1, float y1, float x2, float y2);
    bool mFailed = false;

private:
    void ensureSubpath();

    dl::PathBuilder& mTarget;
    float mStartX = 0, mStartY = 0;
    bool mOpen = false;      ///< a subpath is open (a moveTo was emitted since the last close)
    bool mHasStart = false;  ///< a start point exists to continue from after a close
};

/// The stroke style of `state` plus its dash array, sanitised to what dl validation accepts:
/// a negative or all-zero dash array (a PDF error, which viewers draw solid) becomes solid, the
/// phase is reduced to one period, miter limits below 1 become 1 (they bevel every join alike).
struct ConvertedStroke {
    dl::StrokeStyle style;
    std::vector<float> dashes;
    bool operator==(const ConvertedStroke& o) const;
};

/// Converts `state` (null = MuPDF's default stroke), counting what it cannot express.
ConvertedStroke convertStroke(const fz_stroke_state* state, Warnings& warnings);

} // namespace tessera::import
