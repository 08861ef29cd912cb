// Value grammars. Path data and transform lists go through SVG++'s parsers (value_parser with
// a quiet error policy, so an error returns false after the events before it were delivered);
// colors, numbers and lengths are small enough to read here, with SVG++'s keyword table.
#include "svg_values.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <numbers>
#include <string>
#include <svgpp/parser/path_data.hpp>
#include <svgpp/parser/transform_list.hpp>
#include <svgpp/policy/path.hpp>
#include <svgpp/policy/transform.hpp>

namespace tessera::import::svg {
namespace {

namespace tag = svgpp::tag;

/// Receives SVG++'s path events (absolute coordinates, no shorthands, arcs as arcs).
class PathEvents {
  public:
    explicit PathEvents(dl::PathBuilder& path) : mPath(path) {}

    void path_move_to(double x, double y, tag::coordinate::absolute) {
        mPath.moveTo(float(x), float(y));
        mStart = mCurrent = {float(x), float(y)};
        mOpen = true;
    }
    void path_line_to(double x, double y, tag::coordinate::absolute) {
        reopen();
        mPath.lineTo(float(x), float(y));
        mCurrent = {float(x), float(y)};
    }
    void path_cubic_bezier_to(double x1, double y1, double x2, double y2, double x, double y,
                              tag::coordinate::absolute) {
        reopen();
        mPath.cubicTo(float(x1), float(y1), float(x2), float(y2), float(x), float(y));
        mCurrent = {float(x), float(y)};
    }
    void path_quadratic_bezier_to(double x1, double y1, double x, double y,
                                  tag::coordinate::absolute) {
        reopen();
        mPath.quadTo(float(x1), float(y1), float(x), float(y));
        mCurrent = {float(x), float(y)};
    }
    void path_elliptical_arc_to(double rx, double ry, double rotation, bool large, bool sweep,
                                double x, double y, tag::coordinate::absolute) {
        reopen();
        appendArc(mPath, mCurrent, rx, ry, rotation, large, sweep, {float(x), float(y)});
        mCurrent = {float(x), float(y)};
    }
    void path_close_subpath() {
        if (!mOpen) return;
        mPath.close();
        mCurrent = mStart;
        mOpen = false;
    }
    void path_exit() {}
    void transform_matrix(const boost::array<double, 6>& m) {
        mMatrix = {float(m[0]), float(m[1]), float(m[2]), float(m[3]), float(m[4]), float(m[5])};
    }

    dl::Affine matrix() const { return mMatrix; }

  private:
    /// A segment after a close starts a new subpath at the closed one's start (SVG 1.1 §8.3.3).
    void reopen() {
        if (mOpen) return;
        mPath.moveTo(mStart.x, mStart.y);
        mOpen = true;
    }

    dl::PathBuilder& mPath;
    dl::Point mStart{0, 0}, mCurrent{0, 0};
    bool mOpen = false;
    dl::Affine mMatrix;
};

/// SVG++ error policy: a syntax error is a `false`, not an exception.
struct QuietErrors {
    using context_type = PathEvents;
    template <class Tag, class Value> static bool parse_failed(PathEvents&, Tag, const Value&) {
        return false;
    }
};

struct PathPolicy : svgpp::policy::path::no_shorthands {};

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f'; }

struct NamedColor {
    const char* name;
    uint8_t r, g, b;
};

constexpr NamedColor kNamedColors[] = {
#define SVGPP_ON(name, r, g, b) {#name, r, g, b},
#include <svgpp/detail/dict/enumerate_colors.inc>
#undef SVGPP_ON
};

bool equalsIgnoreCase(std::string_view a, std::string_view b) {
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
               return std::tolower(static_cast<unsigned char>(x)) ==
                      std::tolower(static_cast<unsigned char>(y));
           });
}

int hexDigit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

std::optional<Color> parseHexColor(std::string_view hex) {
    std::array<int, 8> d{};
    for (size_t i = 0; i < hex.size(); ++i)
        if ((d[i % 8] = hexDigit(hex[i])) < 0) return std::nullopt;
    const auto pair = [&](int i) { return float(d[i] * 16 + d[i + 1]) / 255.0f; };
    const auto single = [&](int i) { return float(d[i] * 17) / 255.0f; };
    switch (hex.size()) {
    case 3: return Color{single(0), single(1), single(2), 1};
    case 4: return Color{single(0), single(1), single(2), single(3)};
    case 6: return Color{pair(0), pair(2), pair(4), 1};
    case 8: return Color{pair(0), pair(2), pair(4), pair(6)};
    default: return std::nullopt;
    }
}

/// Reads a number at the start of `text` (CSS/SVG number syntax) and advances past it.
std::optional<double> readNumber(std::string_view& text) {
    size_t i = 0;
    if (i < text.size() && (text[i] == '+' || text[i] == '-')) ++i;
    const size_t digitsStart = i;
    while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])))
        ++i;
    if (i < text.size() && text[i] == '.') {
        ++i;
        while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])))
            ++i;
    }
    if (i == digitsStart || (i == digitsStart + 1 && text[digitsStart] == '.')) return std::nullopt;
    if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
        size_t j = i + 1;
        if (j < text.size() && (text[j] == '+' || text[j] == '-')) ++j;
        if (j < text.size() && std::isdigit(static_cast<unsigned char>(text[j]))) {
            while (j < text.size() && std::isdigit(static_cast<unsigned char>(text[j])))
                ++j;
            i = j;
        }
    }
    const std::string copy(text.substr(text[0] == '+' ? 1 : 0, text[0] == '+' ? i - 1 : i));
    char* end = nullptr;
    const double value = std::strtod(copy.c_str(), &end);
    if (!std::isfinite(value)) return std::nullopt;
    text.remove_prefix(i);
    return value;
}

void skipSpaces(std::string_view& text) {
    while (!text.empty() && isSpace(text.front()))
        text.remove_prefix(1);
}

void skipSeparator(std::string_view& text) {
    skipSpaces(text);
    if (!text.empty() && text.front() == ',') text.remove_prefix(1);
    skipSpaces(text);
}

/// The arguments of a CSS color function: numbers, each optionally a percentage.
struct ColorArgument {
    double value;
    bool percent;
};

std::optional<std::vector<ColorArgument>> readColorArguments(std::string_view body) {
    std::vector<ColorArgument> out;
    skipSpaces(body);
    while (!body.empty()) {
        const auto value = readNumber(body);
        if (!value) return std::nullopt;
        bool percent = false;
        if (!body.empty() && body.front() == '%') {
            percent = true;
            body.remove_prefix(1);
        } else if (body.starts_with("deg")) {
            body.remove_prefix(3);
        }
        out.push_back({*value, percent});
        skipSpaces(body);
        if (!body.empty() && (body.front() == ',' || body.front() == '/')) body.remove_prefix(1);
        skipSpaces(body);
    }
    return out;
}

float clamp01(double v) { return float(std::clamp(v, 0.0, 1.0)); }

float hueToRgb(float m1, float m2, float h) {
    h -= std::floor(h);
    if (h * 6 < 1) return m1 + (m2 - m1) * h * 6;
    if (h * 2 < 1) return m2;
    if (h * 3 < 2) return m1 + (m2 - m1) * (2.0f / 3 - h) * 6;
    return m1;
}

std::optional<Color> parseColorFunction(std::string_view name, std::string_view body) {
    const auto args = readColorArguments(body);
    if (!args || (args->size() != 3 && args->size() != 4)) return std::nullopt;
    const auto& a = *args;
    // CSS Color 3 §4.2: the alpha is a number, and rgb()'s three components are all numbers or
    // all percentages (resvg's painting/fill/rgba-0-127-0-50percent and -0-50percent-0-0.5).
    if (a.size() == 4 && a[3].percent) return std::nullopt;
    const float alpha = a.size() == 4 ? clamp01(a[3].value) : 1.0f;
    if (equalsIgnoreCase(name, "rgb") || equalsIgnoreCase(name, "rgba")) {
        if (a[0].percent != a[1].percent || a[1].percent != a[2].percent) return std::nullopt;
        const auto channel = [](const ColorArgument& c) {
            return clamp01(c.percent ? c.value / 100 : c.value / 255);
        };
        return Color{channel(a[0]), channel(a[1]), channel(a[2]), alpha};
    }
    if (equalsIgnoreCase(name, "hsl") || equalsIgnoreCase(name, "hsla")) {
        // CSS Color 3 §4.2.4.
        const float h = float(a[0].value / 360.0);
        const float s = clamp01(a[1].value / 100), l = clamp01(a[2].value / 100);
        const float m2 = l <= 0.5f ? l * (s + 1) : l + s - l * s, m1 = l * 2 - m2;
        return Color{hueToRgb(m1, m2, h + 1.0f / 3), hueToRgb(m1, m2, h),
                     hueToRgb(m1, m2, h - 1.0f / 3), alpha};
    }
    return std::nullopt;
}

std::optional<LengthUnit> unitNamed(std::string_view unit) {
    static constexpr std::pair<std::string_view, LengthUnit> kUnits[] = {
        {"", LengthUnit::kNone},    {"px", LengthUnit::kPx}, {"pt", LengthUnit::kPt},
        {"pc", LengthUnit::kPc},    {"mm", LengthUnit::kMm}, {"cm", LengthUnit::kCm},
        {"in", LengthUnit::kIn},    {"em", LengthUnit::kEm}, {"ex", LengthUnit::kEx},
        {"%", LengthUnit::kPercent}};
    for (const auto& [name, value] : kUnits)
        if (equalsIgnoreCase(unit, name)) return value;
    return std::nullopt;
}

/// Reads one length at the start of `text` and advances past it.
std::optional<Length> readLength(std::string_view& text) {
    const auto value = readNumber(text);
    if (!value) return std::nullopt;
    size_t n = 0;
    while (n < text.size() && (std::isalpha(static_cast<unsigned char>(text[n])) || text[n] == '%'))
        ++n;
    const auto unit = unitNamed(text.substr(0, n));
    if (!unit) return std::nullopt;
    text.remove_prefix(n);
    return Length{*value, *unit};
}

/// A comma/whitespace separated list of what `read` reads; nullopt on any bad entry.
template <class Read> auto readList(std::string_view text, Read read) {
    std::vector<typename decltype(read(text))::value_type> out;
    text = trim(text);
    while (!text.empty()) {
        const auto value = read(text);
        if (!value) return std::optional<decltype(out)>();
        out.push_back(*value);
        skipSeparator(text);
    }
    return std::optional<decltype(out)>(std::move(out));
}

} // namespace

bool parsePathData(std::string_view data, dl::PathBuilder& path) {
    PathEvents events(path);
    const std::string text(data);
    return svgpp::value_parser<tag::type::path_data, svgpp::path_policy<PathPolicy>,
                               svgpp::error_policy<QuietErrors>>::parse(tag::attribute::d(), events,
                                                                        text,
                                                                        tag::source::attribute());
}

std::optional<dl::Affine> parseTransform(std::string_view text) {
    dl::PathBuilder unused;
    PathEvents events(unused);
    const std::string copy(trim(text));
    if (copy.empty()) return dl::Affine::identity();
    const bool ok =
        svgpp::value_parser<tag::type::transform_list,
                            svgpp::transform_policy<svgpp::policy::transform::matrix>,
                            svgpp::error_policy<QuietErrors>>::parse(tag::attribute::transform(),
                                                                     events, copy,
                                                                     tag::source::attribute());
    if (!ok) return std::nullopt;
    return events.matrix(); // may be non-finite (scale(1e30) twice): the caller leaves it out
}

std::optional<Color> parseColor(std::string_view text) {
    text = trim(text);
    if (text.empty()) return std::nullopt;
    if (text.front() == '#') return parseHexColor(text.substr(1));
    const size_t open = text.find('(');
    if (open != std::string_view::npos) {
        if (text.back() != ')') return std::nullopt;
        return parseColorFunction(trim(text.substr(0, open)),
                                  text.substr(open + 1, text.size() - open - 2));
    }
    if (equalsIgnoreCase(text, "transparent")) return Color{0, 0, 0, 0};
    for (const NamedColor& c : kNamedColors)
        if (equalsIgnoreCase(text, c.name))
            return Color{c.r / 255.0f, c.g / 255.0f, c.b / 255.0f, 1};
    return std::nullopt;
}

std::optional<Length> parseLength(std::string_view text) {
    text = trim(text);
    const auto length = readLength(text);
    if (!length || !text.empty()) return std::nullopt;
    return length;
}

std::optional<double> parseAngle(std::string_view text) {
    text = trim(text);
    const auto value = readNumber(text);
    if (!value) return std::nullopt;
    if (text.empty() || text == "deg") return *value;
    if (text == "grad") return *value * 0.9;
    if (text == "rad") return *value * 180.0 / std::numbers::pi;
    if (text == "turn") return *value * 360.0;
    return std::nullopt;
}

std::optional<double> parseNumber(std::string_view text) {
    text = trim(text);
    const auto value = readNumber(text);
    if (!value || !text.empty()) return std::nullopt;
    return value;
}

std::optional<std::vector<double>> parseNumberList(std::string_view text) {
    return readList(text, readNumber);
}

std::optional<std::vector<Length>> parseLengthList(std::string_view text) {
    return readList(text, readLength);
}

std::optional<std::string_view> parseFuncIri(std::string_view text, std::string_view* rest) {
    text = trim(text);
    if (!text.starts_with("url(")) return std::nullopt;
    const size_t close = text.find(')');
    if (close == std::string_view::npos) return std::nullopt;
    std::string_view inner = trim(text.substr(4, close - 4));
    if (inner.size() >= 2 && (inner.front() == '\'' || inner.front() == '"') &&
        inner.back() == inner.front())
        inner = trim(inner.substr(1, inner.size() - 2));
    if (rest) *rest = trim(text.substr(close + 1));
    const size_t hash = inner.find('#');
    if (hash == std::string_view::npos) return std::string_view{};
    return inner.substr(hash + 1);
}

std::optional<std::string_view> parseLocalIri(std::string_view text) {
    text = trim(text);
    if (text.empty() || text.front() != '#') return std::nullopt;
    return text.substr(1);
}

void appendArc(dl::PathBuilder& path, dl::Point from, double rx, double ry, double xAxisRotationDeg,
               bool largeArc, bool sweep, dl::Point to) {
    rx = std::fabs(rx);
    ry = std::fabs(ry);
    if (from == to) return; // F.6.2: identical endpoints omit the arc
    // A radius of 0 (F.6.2) draws the chord; so does an arc whose numbers are not finite (an
    // endpoint past float's range): the list's validator then names the bad point, as it does
    // for a line to it.
    const bool finite = std::isfinite(rx) && std::isfinite(ry) && std::isfinite(xAxisRotationDeg) &&
                        std::isfinite(from.x) && std::isfinite(from.y) && std::isfinite(to.x) &&
                        std::isfinite(to.y);
    if (rx == 0 || ry == 0 || !finite) {
        path.lineTo(to.x, to.y);
        return;
    }
    const double phi = xAxisRotationDeg * std::numbers::pi / 180.0;
    const double cosPhi = std::cos(phi), sinPhi = std::sin(phi);
    // F.6.5.1: the midpoint in the ellipse's frame.
    const double dx = (from.x - to.x) / 2.0, dy = (from.y - to.y) / 2.0;
    const double x1 = cosPhi * dx + sinPhi * dy, y1 = -sinPhi * dx + cosPhi * dy;
    // F.6.6: scale radii up until the ellipse reaches both endpoints.
    const double lambda = (x1 * x1) / (rx * rx) + (y1 * y1) / (ry * ry);
    if (lambda > 1) {
        rx *= std::sqrt(lambda);
        ry *= std::sqrt(lambda);
    }
    // F.6.5.2: the centre.
    const double num = rx * rx * ry * ry - rx * rx * y1 * y1 - ry * ry * x1 * x1;
    const double den = rx * rx * y1 * y1 + ry * ry * x1 * x1;
    double coef = den > 0 ? std::sqrt(std::max(0.0, num / den)) : 0;
    if (largeArc == sweep) coef = -coef;
    const double cx1 = coef * rx * y1 / ry, cy1 = -coef * ry * x1 / rx;
    const double cx = cosPhi * cx1 - sinPhi * cy1 + (from.x + to.x) / 2.0;
    const double cy = sinPhi * cx1 + cosPhi * cy1 + (from.y + to.y) / 2.0;
    // F.6.5.5-6: start angle and sweep.
    const auto angle = [](double ux, double uy, double vx, double vy) {
        return std::atan2(ux * vy - uy * vx, ux * vx + uy * vy);
    };
    const double theta1 = angle(1, 0, (x1 - cx1) / rx, (y1 - cy1) / ry);
    double delta = angle((x1 - cx1) / rx, (y1 - cy1) / ry, (-x1 - cx1) / rx, (-y1 - cy1) / ry);
    if (!sweep && delta > 0) delta -= 2 * std::numbers::pi;
    if (sweep && delta < 0) delta += 2 * std::numbers::pi;
    if (!std::isfinite(delta) || !std::isfinite(theta1) || !std::isfinite(cx) ||
        !std::isfinite(cy)) {
        path.lineTo(to.x, to.y); // overflow inside the construction (radii near float's limit)
        return;
    }
    // One cubic per quarter turn at most (error < 3e-4 of the radius).
    const int segments =
        std::max(1, int(std::ceil(std::fabs(delta) / (std::numbers::pi / 2) - 1e-7)));
    const double step = delta / segments;
    const double k = 4.0 / 3.0 * std::tan(step / 4);
    const auto point = [&](double ex, double ey) {
        return dl::Point{float(cosPhi * ex - sinPhi * ey + cx),
                         float(sinPhi * ex + cosPhi * ey + cy)};
    };
    double t = theta1;
    for (int i = 0; i < segments; ++i) {
        const double c0 = std::cos(t), s0 = std::sin(t);
        const double c1 = std::cos(t + step), s1 = std::sin(t + step);
        const dl::Point p1 = point(rx * (c0 - k * s0), ry * (s0 + k * c0));
        const dl::Point p2 = point(rx * (c1 + k * s1), ry * (s1 - k * c1));
        const dl::Point p3 = i + 1 == segments ? to : point(rx * c1, ry * s1);
        path.cubicTo(p1.x, p1.y, p2.x, p2.y, p3.x, p3.y);
        t += step;
    }
}

} // namespace tessera::import::svg
