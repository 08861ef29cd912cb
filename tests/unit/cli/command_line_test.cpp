#include "tessera/cli/command_line.h"

#include <algorithm>
#include <gtest/gtest.h>
#include <sstream>
#include <string>
#include <vector>

namespace tessera::cli {
namespace {

std::vector<std::string> argv(std::initializer_list<const char*> args) {
    std::vector<std::string> out{"tessera"};
    out.insert(out.end(), args.begin(), args.end());
    return out;
}

Result<std::optional<RenderRequest>> parse(std::initializer_list<const char*> args) {
    std::ostringstream out;
    return parseCommandLine(argv(args), out);
}

/// Runs the CLI in-process; returns the exit status and what went to stderr.
std::pair<int, std::string> run(std::initializer_list<const char*> args) {
    std::ostringstream out, err;
    const int status = runCli(argv(args), out, err);
    return {status, err.str()};
}

int lineCount(const std::string& text) { return int(std::count(text.begin(), text.end(), '\n')); }

TEST(CommandLine, ParsesRenderWithWidthOnly) {
    auto parsed = parse({"render", "page.json", "-o", "out.png", "--width", "800"});
    ASSERT_TRUE(parsed.isOk()) << parsed.status().toString();
    ASSERT_TRUE(parsed->has_value());
    const RenderRequest& r = **parsed;
    EXPECT_EQ(r.input, "page.json");
    EXPECT_EQ(r.output, "out.png");
    EXPECT_EQ(r.width, std::optional<uint32_t>(800));
    EXPECT_FALSE(r.height.has_value());
    EXPECT_FALSE(r.dpi.has_value());
    EXPECT_EQ(r.page, 1u);
    EXPECT_EQ(r.backend, render::BackendKind::kAuto);
    EXPECT_EQ(r.tileSize, 256u);
}

TEST(CommandLine, ParsesEveryOption) {
    auto parsed = parse({"render",    "doc.pdf",   "-o",     "x.tif",        "--dpi",
                         "150",       "--page",    "3",      "--backend",    "cpu",
                         "--threads", "2",         "--tile", "128",          "--dump-json",
                         "d.json",    "--samples", "8",      "--gpu-device", "software"});
    ASSERT_TRUE(parsed.isOk()) << parsed.status().toString();
    const RenderRequest& r = **parsed;
    EXPECT_FLOAT_EQ(r.dpi.value_or(0), 150.0f);
    EXPECT_EQ(r.page, 3u);
    EXPECT_EQ(r.backend, render::BackendKind::kCpu);
    EXPECT_EQ(r.threads, 2u);
    EXPECT_EQ(r.tileSize, 128u);
    EXPECT_EQ(r.dumpJson, "d.json");
    EXPECT_EQ(r.samples, 8u);
    EXPECT_EQ(r.gpuDevice, "software");
}

TEST(CommandLine, DumpJsonAloneNeedsNoOutput) {
    auto parsed = parse({"render", "doc.svg", "--dump-json", "d.json"});
    ASSERT_TRUE(parsed.isOk()) << parsed.status().toString();
    EXPECT_TRUE((*parsed)->output.empty());
}

TEST(CommandLine, UsageErrorsAreInvalidArgument) {
    for (auto args : std::vector<std::vector<std::string>>{
             {"render", "a.json", "-o", "b.png", "--dpi", "96", "--width", "10"},
             {"render", "a.json", "-o", "b.png", "--dpi", "96", "--height", "10"},
             {"render", "a.json"},                                 // nothing to do
             {"render", "-o", "b.png"},                            // no INPUT
             {"render", "a.json", "-o", "b.png", "--width", "-5"}, // not a number ≥ 0
             {"render", "a.json", "-o", "b.png", "--width", "0"},
             {"render", "a.json", "-o", "b.png", "--page", "0"},
             {"render", "a.json", "-o", "b.png", "--tile", "8"},
             {"render", "a.json", "-o", "b.png", "--backend", "vulkan"},
             {"render", "a.json", "-o", "b.png", "--samples", "0"},
             {"render", "a.json", "-o", "b.png", "--samples", "33"},
             {"render", "a.json", "-o", "b.png", "--gpu-device", "tpu"},
             {"render", "a.json", "-o", "b.png", "--frobnicate"},
             {"draw", "a.json"},
             {},
         }) {
        args.insert(args.begin(), "tessera");
        std::ostringstream out;
        auto parsed = parseCommandLine(args, out);
        ASSERT_FALSE(parsed.isOk()) << "accepted: " << ::testing::PrintToString(args);
        EXPECT_EQ(parsed.status().code(), ErrorCode::kInvalidArgument);
    }
}

TEST(CommandLine, HelpAndVersionPrintAndStop) {
    std::ostringstream out;
    auto help = parseCommandLine(argv({"render", "--help"}), out);
    ASSERT_TRUE(help.isOk());
    EXPECT_FALSE(help->has_value());
    EXPECT_NE(out.str().find("--width"), std::string::npos) << out.str();
    EXPECT_NE(out.str().find("--dump-json"), std::string::npos);

    std::ostringstream versionOut;
    auto version = parseCommandLine(argv({"--version"}), versionOut);
    ASSERT_TRUE(version.isOk());
    EXPECT_FALSE(version->has_value());
    EXPECT_EQ(versionOut.str().rfind("tessera ", 0), 0u) << versionOut.str();
}

TEST(CommandLine, UsageErrorExitsTwoWithOneLine) {
    auto [status, err] = run({"render", "a.json", "-o", "b.png", "--dpi", "96", "--width", "10"});
    EXPECT_EQ(status, kExitUsage);
    EXPECT_EQ(lineCount(err), 1) << err;
    EXPECT_EQ(err.rfind("tessera: error: InvalidArgument: ", 0), 0u) << err;
}

TEST(CommandLine, MissingInputExitsOneWithOneLine) {
    auto [status, err] = run({"render", "/nonexistent/tessera/page.json", "-o", "b.png"});
    EXPECT_EQ(status, kExitFailure);
    EXPECT_EQ(lineCount(err), 1) << err;
    EXPECT_EQ(err.rfind("tessera: error: NotFound: ", 0), 0u) << err;
}

TEST(CommandLine, HelpExitsZero) {
    auto [status, err] = run({"render", "--help"});
    EXPECT_EQ(status, kExitOk);
    EXPECT_TRUE(err.empty()) << err;
}

} // namespace
} // namespace tessera::cli
