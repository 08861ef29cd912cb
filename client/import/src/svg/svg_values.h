#pragma once
/// \file
/// Attribute and property value grammars of SVG: path data and transform lists through SVG++
/// (the only translation unit that instantiates its Spirit grammars: they take ~15 s to
/// compile), colors (SVG 1.1 keywords from SVG++'s table, CSS Color 3 hex, rgb(a), hsl(a)),
/// numbers, lengths and lists. Pure functions, thread-safe, no exceptions.

#include "svg_dom.h"
#include "tessera/dl/builder.h"
#include "tessera/dl/geometry.h"

#include <optional>
#include <string_view>
#include <vector>

namespace tessera::import::svg {

/// Parses SVG path data (SVG 1.1 §8.3, SVG 2 §9.3) into absolute moveTo/lineTo/quadTo/cubicTo/
/// close; elliptical arcs become cubics (SVG 1.1 F.6, out-of-range radii scaled up). On an error
/// the segments before it are kept, as SVG 1.1 F.2 requires; returns whether the whole string
/// parsed.
bool parsePathData(std::string_view data, dl::PathBuilder& path);

/// Parses a transform list ("translate(10) rotate(30 5 5)"); nullopt on a syntax error. The
/// product may be non-finite when its numbers are huge.
std::optional<dl::Affine> parseTransform(std::string_view text);

/// A color with straight alpha, components in [0, 1].
struct Color {
    float r = 0, g = 0, b = 0, a = 1;
};

/// Parses a color value: keyword, `transparent`, #rgb, #rgba, #rrggbb, #rrggbbaa, rgb()/rgba()
/// with numbers or percentages, hsl()/hsla(). Not `currentColor` (the caller resolves it).
std::optional<Color> parseColor(std::string_view text);

enum class LengthUnit : uint8_t { kNone, kPx, kPt, kPc, kMm, kCm, kIn, kEm, kEx, kPercent };

struct Length {
    double value = 0;
    LengthUnit unit = LengthUnit::kNone;
};

/// Parses one length ("12", "1.5em", "50%"); nullopt when it is not exactly one length.
std::optional<Length> parseLength(std::string_view text);
/// Parses an angle in degrees: a number, or with a unit deg, grad, rad or turn (CSS Values §6.1).
std::optional<double> parseAngle(std::string_view text);
/// Parses one number (no unit); nullopt otherwise.
std::optional<double> parseNumber(std::string_view text);
/// Parses a comma/whitespace separated list of numbers; nullopt on any bad entry.
std::optional<std::vector<double>> parseNumberList(std::string_view text);
/// Parses a comma/whitespace separated list of lengths; nullopt on any bad entry.
std::optional<std::vector<Length>> parseLengthList(std::string_view text);

/// The id inside a FuncIRI `url(#id)` or `url('#id')` (and the rest of the value after it, for
/// paint fallbacks, in `rest`); nullopt if `text` does not start with url(.
std::optional<std::string_view> parseFuncIri(std::string_view text,
                                             std::string_view* rest = nullptr);
/// The id of an IRI `#id` (href); nullopt when it is not a local reference.
std::optional<std::string_view> parseLocalIri(std::string_view text);

/// Appends an elliptical arc from `from` to `to` as cubics (SVG 1.1 F.6.5, F.6.6): zero radii
/// give a line; radii too small are scaled up.
void appendArc(dl::PathBuilder& path, dl::Point from, double rx, double ry, double xAxisRotationDeg,
               bool largeArc, bool sweep, dl::Point to);

} // namespace tessera::import::svg
