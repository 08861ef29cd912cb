// Unit tests of the benchmark's own pieces: timing statistics and the Cairo replay (the peer
// comparison is only fair if Cairo draws the same thing).

#include "tessera/bench/cairo_replay.h"
#include "tessera/bench/scene_bench.h"
#include "tessera/bench/timing_stats.h"
#include "tessera/dl/builder.h"
#include "tessera/dl/json.h"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <sstream>
#include <vector>

namespace tessera::bench {
namespace {

TEST(TimingStats, MedianExtremesAndMad) {
    const std::vector<double> t = {5, 1, 100, 3, 4}; // sorted 1 3 4 5 100
    const TimingStats s = summarize(t);
    EXPECT_DOUBLE_EQ(s.median, 4);
    EXPECT_DOUBLE_EQ(s.min, 1);
    EXPECT_DOUBLE_EQ(s.max, 100);
    EXPECT_DOUBLE_EQ(s.mad, 1); // deviations 0 1 1 3 96
}

TEST(TimingStats, EvenCountAveragesTheMiddle) {
    const std::vector<double> t = {2, 4, 6, 10};
    EXPECT_DOUBLE_EQ(summarize(t).median, 5);
    EXPECT_DOUBLE_EQ(summarize(std::vector<double>{}).median, 0);
}

struct Pixel {
    uint8_t r, g, b, a;
};

Pixel at(const CairoCanvas& canvas, uint32_t x, uint32_t y) {
    uint8_t p[4];
    canvas.readPixel(x, y, p);
    return {p[0], p[1], p[2], p[3]};
}

/// A 100 × 100 page rendered at 100 × 100 (identity page → device).
struct Scene {
    dl::DisplayListBuilder builder{{0, 0, 100, 100}};
    uint32_t solid(float r, float g, float b, float alpha = 1) {
        const float rgb[3] = {r, g, b};
        return builder.addSolidPaint(dl::kDeviceRGB, rgb, alpha);
    }
    uint32_t rect(float x, float y, float w, float h) {
        dl::PathBuilder p;
        p.rect(x, y, w, h);
        return builder.addPath(p);
    }
    CairoReplayStats render(CairoCanvas& canvas, const dl::Affine& pageToDevice = {}) {
        auto list = builder.build();
        EXPECT_TRUE(list.isOk()) << list.status().toString();
        return canvas.replay(*list, pageToDevice);
    }
};

TEST(CairoReplay, FillsWithTransformAndPageMatrix) {
    Scene s;
    // A 10 × 10 square moved by the command transform to (20, 0); the page matrix doubles it.
    s.builder.fillPath(s.rect(0, 0, 10, 10), s.builder.addTransform(dl::Affine::translate(20, 0)),
                       dl::FillRule::kNonZero, s.solid(0, 0, 1));
    auto canvas = CairoCanvas::create(100, 100);
    ASSERT_TRUE(canvas.isOk());
    const CairoReplayStats stats = s.render(*canvas, dl::Affine::scale(2, 2));
    EXPECT_EQ(stats.skippedCommands, 0u);
    const Pixel inside = at(*canvas, 50, 10), outside = at(*canvas, 30, 10);
    EXPECT_EQ(inside.b, 255);
    EXPECT_EQ(inside.a, 255);
    EXPECT_EQ(outside.a, 0); // the untransformed square would cover (30, 10) only without `then`
}

TEST(CairoReplay, QuadraticBecomesTheSameCurve) {
    Scene s;
    dl::PathBuilder p;
    p.moveTo(0, 100).quadTo(50, -100, 100, 100).close(); // apex at y = 0
    s.builder.fillPath(s.builder.addPath(p), 0, dl::FillRule::kNonZero, s.solid(1, 0, 0));
    auto canvas = CairoCanvas::create(100, 100);
    ASSERT_TRUE(canvas.isOk());
    s.render(*canvas);
    EXPECT_EQ(at(*canvas, 50, 2).a, 255); // just under the apex
    EXPECT_EQ(at(*canvas, 5, 5).a, 0);
}

TEST(CairoReplay, ClipGroupOpacityAndCmyk) {
    Scene s;
    s.builder.pushClipPath(s.rect(0, 0, 50, 100), 0, dl::FillRule::kNonZero);
    dl::Group group;
    group.opacity = 0.5f;
    s.builder.beginGroup(s.builder.addGroup(group));
    const float cyan[4] = {1, 0, 0, 0};
    s.builder.fillPath(s.rect(0, 0, 100, 100), 0, dl::FillRule::kNonZero,
                       s.builder.addSolidPaint(dl::kDeviceCMYK, cyan));
    s.builder.endGroup();
    s.builder.popClip();
    auto canvas = CairoCanvas::create(100, 100);
    ASSERT_TRUE(canvas.isOk());
    s.render(*canvas);
    const Pixel in = at(*canvas, 25, 50), clipped = at(*canvas, 75, 50);
    EXPECT_NEAR(in.a, 128, 1);
    EXPECT_EQ(in.r, 0);        // cyan: no red
    EXPECT_NEAR(in.g, 128, 1); // premultiplied
    EXPECT_EQ(clipped.a, 0);
}

TEST(CairoReplay, HairlineIsOneDevicePixel) {
    Scene s;
    dl::PathBuilder line;
    line.moveTo(0, 50.5f).lineTo(100, 50.5f);
    dl::StrokeStyle hairline;
    hairline.width = 0;
    s.builder.strokePath(s.builder.addPath(line), 0, s.builder.addStroke(hairline),
                         s.solid(0, 0, 0));
    auto canvas = CairoCanvas::create(200, 200);
    ASSERT_TRUE(canvas.isOk());
    s.render(*canvas, dl::Affine::scale(2, 2)); // the line lands on y = 101 (covers 100.5..101.5)
    EXPECT_GT(at(*canvas, 100, 101).a, 100);
    EXPECT_EQ(at(*canvas, 100, 99).a, 0);
    EXPECT_EQ(at(*canvas, 100, 103).a, 0);
}

TEST(CairoReplay, CountsWhatItSkips) {
    Scene s;
    dl::SampledFunction ramp;
    ramp.outputs = 3;
    ramp.domain = {0, 1};
    ramp.size = {2};
    ramp.samples = {0, 0, 0, 1, 1, 1};
    dl::Shading shading;
    shading.coords = {0, 0, 100, 0};
    shading.function = s.builder.addFunction(ramp);
    dl::Paint paint;
    paint.kind = dl::PaintKind::kShading;
    paint.shading = s.builder.addShading(shading);
    const uint32_t shadingPaint = s.builder.addPaint(paint);
    s.builder.fillShading(shadingPaint);
    s.builder.fillPath(s.rect(0, 0, 10, 10), 0, dl::FillRule::kNonZero, shadingPaint);
    auto canvas = CairoCanvas::create(16, 16);
    ASSERT_TRUE(canvas.isOk());
    auto list = s.builder.build();
    ASSERT_TRUE(list.isOk()) << list.status().toString();
    EXPECT_EQ(canvas->replay(*list, {}).skippedCommands, 2u);
}

TEST(BenchArgs, ParsesAndRejects) {
    std::ostringstream out;
    const std::vector<std::string> good = {"tessera-bench", "--scene",  "tiger.svg", "--width",
                                           "800",           "--engine", "cairo",     "--json"};
    auto parsed = parseBenchArgs(good, out);
    ASSERT_TRUE(parsed.isOk()) << parsed.status().toString();
    EXPECT_EQ((*parsed)->engine, Engine::kCairo);
    EXPECT_EQ((*parsed)->width, std::optional<uint32_t>(800));
    EXPECT_FALSE((*parsed)->height.has_value());
    EXPECT_EQ((*parsed)->iterations, 20u);
    EXPECT_TRUE((*parsed)->json);

    const std::vector<std::string> bad = {"tessera-bench", "--scene", "x.svg", "--engine", "skia"};
    auto rejected = parseBenchArgs(bad, out);
    ASSERT_FALSE(rejected.isOk());
    EXPECT_EQ(rejected.status().code(), ErrorCode::kInvalidArgument);
}

TEST(BenchArgs, SeveralScenesAreRenderedInTurnByTesseraOnly) {
    std::ostringstream out;
    const std::vector<std::string> args = {"tessera-bench", "--scene", "a.json", "--scene",
                                           "b.json",        "--scene", "c.json"};
    auto parsed = parseBenchArgs(args, out);
    ASSERT_TRUE(parsed.isOk()) << parsed.status().toString();
    EXPECT_EQ((*parsed)->scene, "a.json");
    EXPECT_EQ((*parsed)->alongside, (std::vector<std::string>{"b.json", "c.json"}));
    for (const char* extra : {"--import-only", "--engine=cairo"}) {
        std::vector<std::string> refused = args;
        refused.push_back(extra);
        auto rejected = parseBenchArgs(refused, out);
        ASSERT_FALSE(rejected.isOk()) << extra;
        EXPECT_EQ(rejected.status().code(), ErrorCode::kInvalidArgument);
    }
}

TEST(InterleavedBench, EachSceneGetsItsOwnTimesInCommandLineOrder) {
    // Two lists of different sizes: each result is its own scene's, iterations counted once
    // per scene.
    const auto dir = std::filesystem::temp_directory_path() / "tessera_interleaved_bench";
    std::filesystem::create_directories(dir);
    std::vector<std::string> files;
    for (int n : {1, 40}) {
        Scene s;
        const uint32_t red = s.solid(1, 0, 0);
        for (int i = 0; i < n; ++i)
            s.builder.fillPath(s.rect(float(i), 0, 50, 50), 0, dl::FillRule::kNonZero, red);
        const auto list = s.builder.build();
        ASSERT_TRUE(list.isOk()) << list.status().toString();
        files.push_back((dir / ("scene" + std::to_string(n) + ".json")).string());
        std::ofstream(files.back()) << dl::writeJson(*list);
    }
    SceneBenchConfig config;
    config.scene = files[0];
    config.alongside = {files[1]};
    config.width = 64;
    config.height = 64;
    config.threads = 1;
    config.iterations = 3;
    auto results = runInterleavedBench(config);
    ASSERT_TRUE(results.isOk()) << results.status().toString();
    ASSERT_EQ(results->size(), 2u);
    EXPECT_EQ((*results)[0].scene, "scene1.json");
    EXPECT_EQ((*results)[1].scene, "scene40.json");
    for (const SceneBenchResult& r : *results) {
        EXPECT_EQ(r.iterations, 3u);
        EXPECT_EQ(r.width, 64u);
        EXPECT_EQ(r.backend, "cpu");
        EXPECT_GT(r.medianMs, 0.0);
        EXPECT_LE(r.minMs, r.medianMs);
    }
    config.alongside = {(dir / "absent.json").string()};
    EXPECT_FALSE(runInterleavedBench(config).isOk());
    std::filesystem::remove_all(dir);
}

TEST(BenchJson, HasEveryField) {
    SceneBenchResult r;
    r.scene = "tiger.svg";
    r.engine = "cairo";
    r.backend = "cpu";
    r.width = 1920;
    r.height = 1080;
    r.threads = 1;
    r.iterations = 20;
    r.medianMs = 17.25;
    r.cairoSkipped = 3;
    const std::string json = formatJson(r);
    for (const char* key :
         {"\"scene\":\"tiger.svg\"", "\"engine\":\"cairo\"", "\"backend\":\"cpu\"",
          "\"width\":1920", "\"height\":1080", "\"threads\":1", "\"iterations\":20",
          "\"import_ms\":", "\"median_ms\":17.250",
          "\"min_ms\":", "\"max_ms\":", "\"mad_ms\":", "\"cairo_skipped\":3"})
        EXPECT_NE(json.find(key), std::string::npos) << key << " in " << json;
    EXPECT_EQ(json.front(), '{');
    EXPECT_EQ(json.back(), '}');
}

} // namespace
} // namespace tessera::bench
