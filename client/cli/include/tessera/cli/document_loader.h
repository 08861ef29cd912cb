#pragma once
/// \file
/// Turns an input file into a display list: `.json` through the JSON text form, anything else
/// through the document importer. Shared by the `tessera` CLI and `tessera-bench`.

#include "tessera/dl/display_list.h"

#include <cstdint>
#include <string>
#include <vector>

namespace tessera::cli {

/// A construct of the input the importer could not translate, and how often it occurred.
struct LoadWarning {
    std::string construct;
    uint32_t count = 0;
};

/// A loaded page.
struct LoadedDocument {
    dl::DisplayList list;
    std::vector<LoadWarning> warnings;
    uint32_t pageCount = 1;
};

/// True when `path` names a JSON display list (extension `.json`, any case).
bool isJsonPath(const std::string& path);

/// Loads page `page` (1-based) of `path`. A JSON display list has exactly one page.
/// Errors: kNotFound (no file, no such page), kIo, kParse, and the validator's and importer's
/// codes (kInvalidArgument, kLimitExceeded, kUnbalanced, kUnsupported, ...).
Result<LoadedDocument> loadDocument(const std::string& path, uint32_t page,
                                    const dl::Limits& limits = {});

/// Writes `list` in its pretty JSON text form to `path`. Errors: kIo.
Status writeJsonFile(const std::string& path, const dl::DisplayList& list);

/// The one-line stderr text for a warning: "warning: <construct> (<count>×) not translated".
std::string formatWarning(const LoadWarning& warning);

} // namespace tessera::cli
