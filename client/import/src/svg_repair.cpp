#include "svg_repair.h"

#include <string_view>

namespace tessera::import {
namespace {

bool isXmlSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
bool isDigit(char c) { return c >= '0' && c <= '9'; }

/// Length of the SVG number at the start of `s` (sign, digits, fraction, exponent), or 0 when
/// `s` does not start with one.
size_t numberLength(std::string_view s) {
    size_t i = 0;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    size_t digits = 0;
    while (i < s.size() && isDigit(s[i]))
        ++i, ++digits;
    if (i < s.size() && s[i] == '.') {
        ++i;
        while (i < s.size() && isDigit(s[i]))
            ++i, ++digits;
    }
    if (digits == 0) return 0;
    if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
        size_t j = i + 1;
        if (j < s.size() && (s[j] == '+' || s[j] == '-')) ++j;
        const size_t expStart = j;
        while (j < s.size() && isDigit(s[j]))
            ++j;
        if (j > expStart) i = j;
    }
    return i;
}

/// Length of the longest prefix of a points value that is a list of numbers separated by
/// white space and commas.
size_t validPointsPrefix(std::string_view value) {
    size_t i = 0;
    while (true) {
        size_t next = i;
        while (next < value.size() && (isXmlSpace(value[next]) || value[next] == ','))
            ++next;
        if (next == value.size()) return value.size();
        const size_t n = numberLength(value.substr(next));
        if (n == 0) return i;
        i = next + n;
    }
}

} // namespace

std::optional<std::vector<uint8_t>> repairSvgPoints(std::span<const uint8_t> svg) {
    const std::string_view text(reinterpret_cast<const char*>(svg.data()), svg.size());
    constexpr std::string_view kName = "points";
    std::vector<uint8_t> out;
    size_t copied = 0; // text[0, copied) is in `out` (once out is in use)
    bool changed = false;
    for (size_t at = text.find(kName); at != std::string_view::npos;
         at = text.find(kName, at + 1)) {
        if (at == 0 || !isXmlSpace(text[at - 1])) continue; // part of another name
        size_t i = at + kName.size();
        while (i < text.size() && isXmlSpace(text[i]))
            ++i;
        if (i == text.size() || text[i] != '=') continue;
        ++i;
        while (i < text.size() && isXmlSpace(text[i]))
            ++i;
        if (i == text.size() || (text[i] != '"' && text[i] != '\'')) continue;
        const char quote = text[i];
        const size_t valueStart = i + 1, valueEnd = text.find(quote, valueStart);
        if (valueEnd == std::string_view::npos) break;
        const size_t keep = validPointsPrefix(text.substr(valueStart, valueEnd - valueStart));
        if (valueStart + keep != valueEnd) {
            if (!changed) out.reserve(text.size());
            changed = true;
            out.insert(out.end(), svg.begin() + copied, svg.begin() + valueStart + keep);
            copied = valueEnd;
        }
        at = valueEnd;
    }
    if (!changed) return std::nullopt;
    out.insert(out.end(), svg.begin() + copied, svg.end());
    return out;
}

} // namespace tessera::import
