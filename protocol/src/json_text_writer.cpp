#include "json_text_writer.h"

#include "tessera/dl/types.h"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace tessera::dl::detail {

std::string formatFloat(float value) {
    if (value == 0 && std::signbit(value)) return "-0.0";
    char buf[64];
    auto res = std::to_chars(buf, buf + sizeof buf, value);
    // A JSON reader parses to double and we round that to float: double rounding can, very
    // rarely, land on the other float. Then print the double's exact shortest form instead.
    // (from_chars, unlike strtod, ignores the C locale's decimal point.)
    double asDouble = 0;
    std::from_chars(buf, res.ptr, asDouble);
    if (static_cast<float>(asDouble) != value)
        res = std::to_chars(buf, buf + sizeof buf, static_cast<double>(value));
    return std::string(buf, res.ptr);
}

void JsonTextWriter::newline() {
    mOut += '\n';
    mOut.append(2 * mLevels.size(), ' ');
}

void JsonTextWriter::beforeValue() {
    if (mAfterKey) {
        mAfterKey = false;
        return;
    }
    if (mLevels.empty()) return;
    Level& level = mLevels.back();
    if (!level.empty) mOut += ',';
    level.empty = false;
    if (!mPretty) return;
    if (level.inlined) {
        if (mOut.back() == ',') mOut += ' ';
    } else {
        newline();
    }
}

void JsonTextWriter::open(char bracket, bool inlined) {
    beforeValue();
    mOut += bracket;
    const bool parentInlined = !mLevels.empty() && mLevels.back().inlined;
    mLevels.push_back({inlined || parentInlined, true});
}

void JsonTextWriter::close(char bracket) {
    const Level level = mLevels.back();
    mLevels.pop_back();
    if (mPretty && !level.inlined && !level.empty) newline();
    mOut += bracket;
}

void JsonTextWriter::beginObject(bool inlined) { open('{', inlined); }
void JsonTextWriter::endObject() { close('}'); }
void JsonTextWriter::beginArray(bool inlined) { open('[', inlined); }
void JsonTextWriter::endArray() { close(']'); }

void JsonTextWriter::key(std::string_view name) {
    value(name);
    mOut += mPretty ? ": " : ":";
    mAfterKey = true;
}

void JsonTextWriter::value(float v) {
    beforeValue();
    mOut += formatFloat(v);
}

void JsonTextWriter::value(uint64_t v) {
    beforeValue();
    mOut += std::to_string(v);
}

void JsonTextWriter::value(bool v) {
    beforeValue();
    mOut += v ? "true" : "false";
}

void JsonTextWriter::value(std::string_view v) {
    beforeValue();
    mOut += '"';
    for (char ch : v) {
        const auto c = static_cast<unsigned char>(ch);
        if (c == '"' || c == '\\') {
            mOut += '\\';
            mOut += ch;
        } else if (c < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            mOut += buf;
        } else {
            mOut += ch; // UTF-8 passes through; JSON allows it unescaped
        }
    }
    mOut += '"';
}

void JsonTextWriter::null() {
    beforeValue();
    mOut += "null";
}

void JsonTextWriter::index(uint32_t v) {
    if (v == kNone)
        null();
    else
        value(uint64_t{v});
}

} // namespace tessera::dl::detail
