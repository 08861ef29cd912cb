#pragma once
/// \file
/// Private to tessera_dl: the pieces of validate(), split by construct.
/// Each check assumes the ones validate() runs before it have passed (see validate.cpp for the
/// order): array sizes first, then the flat arrays, then resources, then command lists.

#include "tessera/dl/display_list.h"

#include <cmath>
#include <cstring>
#include <string>

namespace tessera::dl::detail {

/// What every check reads.
struct ValidationContext {
    const DisplayListData& data;
    const Limits& limits;
};

inline Status invalid(std::string message) {
    return Status(ErrorCode::kInvalidArgument, std::move(message));
}

/// "maxDashes (64) exceeded: 65 dashes".
inline Status limitExceeded(const char* limitName, uint64_t limit, uint64_t actual,
                            const char* what) {
    return Status(ErrorCode::kLimitExceeded, std::string(limitName) + " (" +
                                                 std::to_string(limit) + ") exceeded: " +
                                                 std::to_string(actual) + " " + what);
}

/// Prefixes a failed status' message with `context`; passes ok through.
inline Status withContext(Status status, const std::string& context) {
    if (status.isOk()) return status;
    return Status(status.code(), context + status.message());
}

inline bool finite(float v) { return std::isfinite(v); }
inline bool finite(const Rect& r) {
    return finite(r.x0) && finite(r.y0) && finite(r.x1) && finite(r.y1);
}
inline bool finite(Point p) { return finite(p.x) && finite(p.y); }

/// A bool whose byte is 0 or 1 (data may come from a decoder that memcpy'd bytes, and reading
/// any other byte as bool is undefined).
inline bool validBool(const bool& b) {
    unsigned char byte = 0;
    std::memcpy(&byte, &b, 1);
    return byte <= 1;
}

/// Index in range of an array of `size`.
inline bool inRange(uint32_t index, size_t size) { return index < size; }
/// kNone or in range.
inline bool noneOrInRange(uint32_t index, size_t size) { return index == kNone || index < size; }
/// [first, first + count) inside an array of `size`, without overflow.
inline bool rangeInside(uint32_t first, uint64_t count, size_t size) {
    return uint64_t{first} + count <= size;
}

// validate.cpp
Status validateCounts(const ValidationContext& ctx);
Status validateFlatArrays(const ValidationContext& ctx);
Status validatePaths(const ValidationContext& ctx);
Status validateStrokes(const ValidationContext& ctx);

// validate_color.cpp
Status validateFunctions(const ValidationContext& ctx);
Status validateIccProfiles(const ValidationContext& ctx);
Status validateColorSpaces(const ValidationContext& ctx);

// validate_resources.cpp
Status validatePaints(const ValidationContext& ctx);
Status validateGroups(const ValidationContext& ctx);
Status validateSoftMasks(const ValidationContext& ctx);
Status validatePatterns(const ValidationContext& ctx);
Status validateImages(const ValidationContext& ctx);

// validate_shading.cpp
Status validateShadings(const ValidationContext& ctx);

// validate_commands.cpp
Status validateCommands(const ValidationContext& ctx);
/// Sub-list ranges, per-list balance and the sub-list reference graph. Sets `mainNesting` to
/// the deepest clip + group nesting of the main list.
Status validateCommandLists(const ValidationContext& ctx, uint32_t& mainNesting);

} // namespace tessera::dl::detail
