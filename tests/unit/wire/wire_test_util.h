#pragma once
// Helpers shared by the wire unit tests: status checks, comparisons of decoded values, and a
// seeded generator of random display lists the CPU backend draws.

#include "sample_lists.h"
#include "tessera/dl/json.h"
#include "tessera/wire/submit_job.h"

#include <gtest/gtest.h>
#include <random>
#include <string>

namespace tessera::wire::testing {

template <typename T>
void expectError(const Result<T>& result, ErrorCode code, const std::string& fragment) {
    ASSERT_FALSE(result.isOk()) << "expected " << errorCodeName(code) << " containing '" << fragment
                                << "'";
    EXPECT_EQ(result.status().code(), code) << result.status().toString();
    EXPECT_NE(result.status().message().find(fragment), std::string::npos)
        << "message: " << result.status().message() << "\nexpected fragment: " << fragment;
}

inline void expectError(const Status& status, ErrorCode code, const std::string& fragment) {
    ASSERT_FALSE(status.isOk()) << "expected " << errorCodeName(code);
    EXPECT_EQ(status.code(), code) << status.toString();
    EXPECT_NE(status.message().find(fragment), std::string::npos)
        << "message: " << status.message() << "\nexpected fragment: " << fragment;
}

template <typename T> T mustOk(Result<T> result) {
    EXPECT_TRUE(result.isOk()) << result.status().toString();
    if (!result.isOk()) std::abort(); // the caller would use the value
    return std::move(result).value();
}

/// Same arrays field by field, and the same JSON text.
inline void expectSameList(const dl::DisplayList& a, const dl::DisplayList& b) {
    dl::testing::expectSameData(a.data(), b.data());
    EXPECT_EQ(dl::writeJson(a), dl::writeJson(b));
}

void expectSameParams(const JobParams& a, const JobParams& b);

/// Job parameters with every field away from its default (and valid).
JobParams unusualParams();

/// A random list of fills, strokes (some dashed), clips and groups with Normal blending, which
/// the CPU backend draws; the same seed gives the same list. Page 0..64 × 0..64.
dl::DisplayList randomDrawableList(uint32_t seed);

/// `n` bytes of a fixed pattern.
std::vector<uint8_t> patternBytes(size_t n, uint8_t salt = 0);

} // namespace tessera::wire::testing
