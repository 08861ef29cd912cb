#pragma once
/// \file
/// Private to tessera_dl: the JSON reader's pieces, split by construct (json_read.cpp: the
/// document, paths, commands, paints, strokes, groups, transforms; json_read_resources.cpp:
/// the other resources). Each appends to `ctx.data`; validate() runs once at the end.

#include "json_object_reader.h"

namespace tessera::dl::detail {

struct ReadContext {
    const Limits& limits;
    DisplayListData& data;
    bool explicitFloats = false;   ///< top-level "floats" present
    bool explicitPaths = false;    ///< top-level "verbs" / "points" present
    bool explicitCommands = false; ///< top-level "main" present
};

/// Reads each element of the array `j` (absent: nothing) with `readOne(element, path, item)`
/// and appends the items to `out`, after checking the array against `maxSize`.
template <typename T, typename Fn>
Status readArray(const Json* j, const std::string& path, uint64_t maxSize, const char* limitName,
                 std::vector<T>& out, Fn&& readOne) {
    if (!j) return Status::ok();
    TESSERA_RETURN_IF_ERROR(checkArray(*j, path, maxSize, limitName));
    out.reserve(out.size() + j->size());
    for (size_t i = 0; i < j->size(); ++i) {
        T item{};
        TESSERA_RETURN_IF_ERROR(readOne((*j)[i], elementPath(path, i), item));
        out.push_back(std::move(item));
    }
    return Status::ok();
}

// json_read_resources.cpp; `j` is the top-level value of the key (null when absent).
Status readFunctions(ReadContext& ctx, const Json* j);
Status readIccProfiles(ReadContext& ctx, const Json* j);
Status readColorSpaces(ReadContext& ctx, const Json* j);
Status readSoftMasks(ReadContext& ctx, const Json* j);
Status readImages(ReadContext& ctx, const Json* j);
Status readShadings(ReadContext& ctx, const Json* j);
Status readPatterns(ReadContext& ctx, const Json* j);

} // namespace tessera::dl::detail
