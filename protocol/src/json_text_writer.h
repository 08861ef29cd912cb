#pragma once
/// \file
/// Private to tessera_dl: a small streaming JSON writer for the display list's text form.
/// We write the text ourselves (rather than through nlohmann::json::dump) so floats print in
/// their shortest form that reads back to the same float, and pretty output keeps arrays of
/// numbers on one line.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace tessera::dl::detail {

/// Shortest decimal text that reads back (as a JSON number parsed to double, then rounded to
/// float) to exactly `value`. Negative zero prints as "-0.0" so it does not read back as the
/// integer 0. Precondition: `value` is finite.
std::string formatFloat(float value);

class JsonTextWriter {
public:
    explicit JsonTextWriter(bool pretty) : mPretty(pretty) {}

    /// `inlined`: in pretty mode, keep the whole object on one line (for small records).
    void beginObject(bool inlined = false);
    void endObject();
    /// `inlined`: in pretty mode, keep every element on one line (for arrays of scalars).
    void beginArray(bool inlined = false);
    void endArray();
    void key(std::string_view name);

    void value(float v);
    void value(uint64_t v);
    void value(bool v);
    void value(std::string_view v);
    void null();
    /// An index field: kNone prints as null.
    void index(uint32_t v);

    /// The text so far; the writer should be balanced.
    std::string take() { return std::move(mOut); }

private:
    struct Level {
        bool inlined;
        bool empty;
    };
    void beforeValue();
    void newline();
    void open(char bracket, bool inlined);
    void close(char bracket);

    bool mPretty;
    bool mAfterKey = false;
    std::string mOut;
    std::vector<Level> mLevels;
};

} // namespace tessera::dl::detail
