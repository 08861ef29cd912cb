// Error paths: missing files, bad pages, garbage, limits; content sniffing; threads.
#include "test_pdf.h"

#include <gtest/gtest.h>

#include <random>
#include <thread>

namespace tessera::import {
namespace {

using test::bytesOf;
using test::makePdf;

TEST(ImporterErrors, MissingFileIsIo) {
    auto r = importDocument("/nonexistent/dir/nothing.pdf");
    ASSERT_FALSE(r);
    EXPECT_EQ(r.status().code(), ErrorCode::kIo);
}

TEST(ImporterErrors, DirectoryIsIo) {
    auto r = importDocument("/tmp");
    ASSERT_FALSE(r);
    EXPECT_EQ(r.status().code(), ErrorCode::kIo);
}

TEST(ImporterErrors, PageOutOfRangeIsNotFound) {
    ImportOptions options;
    options.page = 1;
    auto r = importDocumentFromMemory(bytesOf(makePdf("0 0 10 10 re f")), "pdf", options);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.status().code(), ErrorCode::kNotFound);
    EXPECT_NE(r.status().message().find("1 pages"), std::string::npos) << r.status().message();
}

TEST(ImporterErrors, GarbageIsParseError) {
    std::mt19937 rng(7);
    std::string garbage(4096, '\0');
    for (char& c : garbage) c = static_cast<char>(rng());
    for (const char* magic : {"x.pdf", "svg", "xps", "png", "cbz", "epub", ""}) {
        auto r = importDocumentFromMemory(bytesOf(garbage), magic);
        ASSERT_FALSE(r) << magic;
        EXPECT_EQ(r.status().code(), ErrorCode::kParse) << magic << ": " << r.status().toString();
    }
}

TEST(ImporterErrors, TruncatedPdfNeverCrashes) {
    const std::string pdf = makePdf("q 1 0 0 rg 0 0 100 100 re f Q BT /F1 12 Tf (Hi) Tj ET");
    for (size_t n = 0; n < pdf.size(); n += 37) {
        auto r = importDocumentFromMemory(bytesOf(pdf.substr(0, n)), "pdf");
        if (!r) {
            const ErrorCode code = r.status().code();
            EXPECT_TRUE(code == ErrorCode::kParse || code == ErrorCode::kNotFound) << n;
        }
    }
}

TEST(ImporterErrors, ContentDecidesWhenMagicNamesNoHandler) {
    auto r = importDocumentFromMemory(bytesOf(makePdf("0 0 10 10 re f")), "upload.bin");
    ASSERT_TRUE(r) << r.status().toString();
    EXPECT_EQ(r->list.mainCommands().size(), 1u);
    auto svg = importDocumentFromMemory(
        bytesOf(R"svg(<?xml version="1.0"?><svg xmlns="http://www.w3.org/2000/svg" width="10"
                   height="10"><rect width="5" height="5"/></svg>)svg"),
        "");
    ASSERT_TRUE(svg) << svg.status().toString();
    EXPECT_EQ(svg->list.mainCommands().size(), 1u);
}

TEST(ImporterErrors, CommandLimitIsEnforced) {
    std::string content;
    for (int i = 0; i < 20; ++i) content += std::to_string(i) + " 0 5 5 re f\n";
    ImportOptions options;
    options.limits.maxCommands = 10;
    auto r = importDocumentFromMemory(bytesOf(makePdf(content)), "pdf", options);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.status().code(), ErrorCode::kLimitExceeded);
    options.limits.maxCommands = 20;
    EXPECT_TRUE(importDocumentFromMemory(bytesOf(makePdf(content)), "pdf", options));
}

TEST(ImporterErrors, NestingLimitComesFromValidation) {
    std::string content;
    for (int i = 0; i < 5; ++i) content += "q 0 0 100 100 re W n\n";
    content += "0 0 10 10 re f\n";
    for (int i = 0; i < 5; ++i) content += "Q\n";
    ImportOptions options;
    options.limits.maxNestingDepth = 4;
    auto r = importDocumentFromMemory(bytesOf(makePdf(content)), "pdf", options);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.status().code(), ErrorCode::kLimitExceeded);
    options.limits.maxNestingDepth = 5;
    EXPECT_TRUE(importDocumentFromMemory(bytesOf(makePdf(content)), "pdf", options));
}

TEST(ImporterErrors, ConcurrentImportsAgree) {
    const std::string pdf = makePdf("q 0 0 1 rg 10 10 50 50 re f Q q 10 10 m 90 90 l S Q");
    constexpr int kThreads = 4;
    std::vector<size_t> counts(kThreads, 0);
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t)
        threads.emplace_back([&, t] {
            for (int i = 0; i < 5; ++i) {
                auto r = importDocumentFromMemory(bytesOf(pdf), "pdf");
                counts[t] += r ? r->list.mainCommands().size() : 1000;
            }
        });
    for (auto& th : threads) th.join();
    for (size_t c : counts) EXPECT_EQ(c, 10u);
}

} // namespace
} // namespace tessera::import
