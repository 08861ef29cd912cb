#pragma once
/// \file
/// Private to tessera_dl: typed, located access to nlohmann::json values for the JSON reader.
///
/// ObjectReader reads optional keys of one object into fields (leaving defaults when a key is
/// absent), remembers the first error with its location ("paints[2].alpha: expected number"),
/// and finally rejects keys nobody asked for. nlohmann's accessors that throw are never used.

#include "tessera/dl/display_list.h"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tessera::dl::detail {

using Json = nlohmann::json;

inline Status parseError(const std::string& path, const std::string& what) {
    return Status(ErrorCode::kParse, path + ": " + what);
}

/// "page" + 3 → "page[3]"; "" + "page" → "page"; "paints[2]" + "alpha" → "paints[2].alpha".
std::string childPath(const std::string& path, std::string_view key);
std::string elementPath(const std::string& path, size_t index);

// Scalar conversions; each returns a kParse status naming `path` when the type is wrong.
Status toUint(const Json& j, const std::string& path, uint32_t& out);
/// An index: an unsigned integer, or null for kNone.
Status toIndex(const Json& j, const std::string& path, uint32_t& out);
/// Any JSON number within float range.
Status toFloat(const Json& j, const std::string& path, float& out);
Status toBool(const Json& j, const std::string& path, bool& out);
Status toString(const Json& j, const std::string& path, std::string& out);
/// An array of at most `maxSize` numbers (kLimitExceeded naming `limitName` beyond).
Status toFloats(const Json& j, const std::string& path, std::vector<float>& out, size_t maxSize,
                const char* limitName = "array size");
Status toRect(const Json& j, const std::string& path, Rect& out);
Status toAffine(const Json& j, const std::string& path, Affine& out);
/// A base64 string no longer than `maxBytes` decoded.
Status toBytes(const Json& j, const std::string& path, std::vector<uint8_t>& out,
               uint64_t maxBytes, const char* limitName);

/// Checks `j` is an array of at most `maxSize` entries (kLimitExceeded "limitName (N) exceeded:
/// M entries of path"). Run before reserving anything for the entries.
Status checkArray(const Json& j, const std::string& path, uint64_t maxSize,
                  const char* limitName);

class ObjectReader {
public:
    ObjectReader(const Json& j, std::string path);

    /// The value of `key`, or null when absent (or after an error). Marks the key as known.
    const Json* get(std::string_view key);
    /// Fails with "missing key" unless `key` is present.
    ObjectReader& require(std::string_view key);

    ObjectReader& count(std::string_view key, uint32_t& out);
    ObjectReader& index(std::string_view key, uint32_t& out);
    ObjectReader& number(std::string_view key, float& out);
    ObjectReader& boolean(std::string_view key, bool& out);
    ObjectReader& string(std::string_view key, std::string& out);
    ObjectReader& floats(std::string_view key, std::vector<float>& out, size_t maxSize,
                         const char* limitName = "array size");
    ObjectReader& rect(std::string_view key, Rect& out);
    ObjectReader& affine(std::string_view key, Affine& out);
    /// A name from `nameOf(E(first..last))`.
    template <typename E, typename NameFn>
    ObjectReader& name(std::string_view key, E& out, int first, int last, NameFn nameOf);

    /// Records an error found by the caller (kept only if it is the first).
    void fail(Status status);
    bool ok() const { return mStatus.isOk(); }
    std::string pathOf(std::string_view key) const { return childPath(mPath, key); }
    const std::string& path() const { return mPath; }

    /// The first error, else an error for a key that was never asked for, else ok.
    Status finish();

private:
    template <typename T, typename Fn> ObjectReader& read(std::string_view key, T& out, Fn fn);

    const Json& mJson;
    std::string mPath;
    Status mStatus;
    std::vector<std::string_view> mKnown;
};

template <typename T, typename Fn>
ObjectReader& ObjectReader::read(std::string_view key, T& out, Fn fn) {
    if (const Json* v = get(key)) fail(fn(*v, pathOf(key), out));
    return *this;
}

template <typename E, typename NameFn>
ObjectReader& ObjectReader::name(std::string_view key, E& out, int first, int last,
                                 NameFn nameOf) {
    const Json* v = get(key);
    if (!v) return *this;
    if (!v->is_string()) {
        fail(parseError(pathOf(key), "expected string"));
        return *this;
    }
    const auto& text = v->get_ref<const std::string&>();
    for (int i = first; i <= last; ++i) {
        if (text == nameOf(static_cast<E>(i))) {
            out = static_cast<E>(i);
            return *this;
        }
    }
    fail(parseError(pathOf(key), "unknown name \"" + text.substr(0, 64) + "\""));
    return *this;
}

} // namespace tessera::dl::detail
