#pragma once
/// \file
/// Counts of constructs the importer met but did not translate.

#include "tessera/import/importer.h"

#include <map>
#include <string>
#include <vector>

namespace tessera::import {

/// A multiset of construct names, exported sorted by name.
class Warnings {
public:
    void add(const std::string& construct, uint32_t count = 1) { mCounts[construct] += count; }
    uint32_t count(const std::string& construct) const {
        const auto it = mCounts.find(construct);
        return it == mCounts.end() ? 0 : it->second;
    }
    std::vector<ImportWarning> sorted() const {
        std::vector<ImportWarning> out;
        out.reserve(mCounts.size());
        for (const auto& [name, n] : mCounts) out.push_back({name, n});
        return out;
    }

private:
    std::map<std::string, uint32_t> mCounts;
};

} // namespace tessera::import
