// The JSON text form: lossless round trips, compact and explicit layouts, exact floats.
#include "sample_lists.h"
#include "tessera/dl/json.h"

#include <bit>
#include <cfloat>
#include <random>

namespace tessera::dl {
namespace {

using testing::expectSameData;
using testing::mustValidate;

DisplayList mustRead(std::string_view text) {
    auto list = readJson(text);
    EXPECT_TRUE(list.isOk()) << list.status().toString() << "\n" << text;
    if (!list.isOk()) std::abort();
    return std::move(list).value();
}

/// write → read → write: the same text both times and the same data as `original`.
void expectRoundTrip(const DisplayListData& original, bool pretty) {
    const DisplayList list = mustValidate(original);
    const std::string text = writeJson(list, pretty);
    const DisplayList reread = mustRead(text);
    expectSameData(original, reread.data());
    EXPECT_EQ(writeJson(reread, pretty), text);
}

TEST(Json, EverythingRoundTripsCompactAndPretty) {
    const DisplayListData data = testing::everythingData();
    expectRoundTrip(data, false);
    expectRoundTrip(data, true);
}

TEST(Json, EverythingUsesEveryConstruct) {
    const std::string text = writeJson(mustValidate(testing::everythingData()));
    for (int i = 0; i < kCommandTagCount; ++i) {
        const std::string op =
            std::string("\"op\":\"") + commandTagName(static_cast<CommandTag>(i)) + "\"";
        EXPECT_NE(text.find(op), std::string::npos) << op;
    }
    for (int k = 1; k <= 7; ++k) {
        const std::string kind =
            std::string("\"kind\":\"") + shadingKindName(static_cast<ShadingKind>(k)) + "\"";
        EXPECT_NE(text.find(kind), std::string::npos) << kind;
    }
    for (const char* fragment : {"\"kind\":\"separation\"", "\"kind\":\"deviceN\"",
                                 "\"kind\":\"icc\"",        "\"kind\":\"solid\"",
                                 "\"kind\":\"shading\"",    "\"kind\":\"pattern\"",
                                 "\"kind\":\"luminosity\"", "\"kind\":\"alpha\"",
                                 "\"isolated\":true",       "\"knockout\":true",
                                 "\"colored\":false",       "\"isMask\":true",
                                 "\"hasAlpha\":true",       "\"interpolate\":true",
                                 "\"rule\":\"evenodd\"",    "\"base64\"",
                                 "\"iccProfiles\"",         "\"functions\"",
                                 "\"softMasks\"",           "\"subLists\"",
                                 "\"dashCount\":3"})
        EXPECT_NE(text.find(fragment), std::string::npos) << fragment;
    for (const char* fragment : {"\"bitsPerComponent\":1", "\"bitsPerComponent\":16",
                                 "\"decode\":[1,0]", "\"encoding\":\"png\"", "\"softMask\":7"})
        EXPECT_NE(text.find(fragment), std::string::npos) << fragment;
    // The builder interleaves dashes and colors, so floats are written explicitly; paths and
    // commands are in the builder's layout, so they are compact.
    EXPECT_NE(text.find("\"floats\":"), std::string::npos);
    EXPECT_EQ(text.find("\"verbs\":"), std::string::npos);
    EXPECT_EQ(text.find("\"main\":"), std::string::npos);
}

constexpr std::string_view kHandWritten = R"({
  "tessera": 1,
  "page": [0, 0, 100, 50],
  "transforms": [[2, 0, 0, 2, 10, 5]],
  "colorSpaces": [{"kind": "separation", "colorants": ["Gold"], "alternate": 2, "tintTransform": 0}],
  "functions": [{"inputs": 1, "outputs": 4, "size": [2], "samples": [0, 0, 0, 0, 0, 0.2, 0.8, 0.1]}],
  "paths": ["M 0 0 L 10 0 L 10 10 Z", "M 1,1 Q 2,2 3,1 C 4 0 5 0 6 1"],
  "paints": [{"kind": "solid", "color": [1, 0, 0]},
             {"space": 3, "color": [0.5], "alpha": 0.5, "blend": "multiply"}],
  "strokes": [{"width": 2, "join": "round", "dashes": [4, 2]}],
  "groups": [{"isolated": true, "opacity": 0.5}],
  "images": [{"width": 2, "height": 1, "space": 0, "pixels": [0, 255]}],
  "commands": [
    {"op": "fillPath", "path": 0, "paint": 0},
    {"op": "beginGroup", "group": 0},
    {"op": "strokePath", "path": 1, "transform": 1, "stroke": 0, "paint": 1},
    {"op": "drawImage", "image": 0, "transform": 1},
    {"op": "endGroup"}
  ]
})";

TEST(Json, HandWrittenCompactForm) {
    const DisplayList list = mustRead(kHandWritten);
    const DisplayListData& d = list.data();
    EXPECT_EQ(d.page, (Rect{0, 0, 100, 50}));
    ASSERT_EQ(d.transforms.size(), 2u);
    EXPECT_EQ(d.transforms[1], (Affine{2, 0, 0, 2, 10, 5}));
    ASSERT_EQ(d.colorSpaces.size(), 4u);
    EXPECT_EQ(d.colorSpaces[3].components, 1u); // derived from the kind
    EXPECT_EQ(d.functions[0].domain, (std::vector<float>{0, 1}));
    ASSERT_EQ(d.paths.size(), 2u);
    EXPECT_EQ(d.paths[1].verbCount, 3u);
    EXPECT_EQ(d.paths[1].pointCount, 6u);
    EXPECT_EQ(d.verbs[d.paths[1].firstVerb + 2], Verb::kCubicTo);
    EXPECT_EQ(list.points(d.paths[1])[5], (Point{6, 1}));
    EXPECT_EQ(d.floats, (std::vector<float>{1, 0, 0, 0.5f, 4, 2}));
    EXPECT_EQ(d.paints[1].firstComponent, 3u);
    EXPECT_EQ(d.paints[1].blend, BlendMode::kMultiply);
    EXPECT_EQ(d.strokes[0].firstDash, 4u);
    EXPECT_EQ(d.strokes[0].join, LineJoin::kRound);
    EXPECT_EQ(d.images[0].pixels, (std::vector<uint8_t>{0, 255}));
    EXPECT_EQ(list.mainCommands()[2].transform, 1u);
    EXPECT_EQ(list.mainCommands()[3].paint, kNone);
    EXPECT_EQ(list.maxNesting(), 1u);
    // Its layout is the canonical one, so it writes back compactly and reads back the same.
    const std::string text = writeJson(list);
    EXPECT_EQ(text.find("\"floats\""), std::string::npos);
    EXPECT_NE(text.find("\"M 1 1 Q 2 2 3 1 C 4 0 5 0 6 1\""), std::string::npos);
    expectSameData(d, mustRead(text).data());
}

TEST(Json, SharedPathsAndReorderedListsUseExplicitLayout) {
    DisplayListData d = testing::simpleData();
    d.paths.push_back(d.paths[0]);                        // shares the first path's range
    d.verbs.push_back(Verb::kClose);                      // an unreferenced verb
    d.commands.insert(d.commands.begin(), d.commands[0]); // sub-list first, then main
    d.subLists.push_back({0, 1});
    d.main = {1, 1};
    d.commands[1].path = 1;
    const std::string text = writeJson(mustValidate(d));
    EXPECT_NE(text.find("\"verbs\":\"MLLLZZ\""), std::string::npos) << text;
    EXPECT_NE(text.find("\"main\":{\"first\":1,\"count\":1}"), std::string::npos) << text;
    EXPECT_NE(text.find("\"paths\":[[0,5,0,4],[0,5,0,4]]"), std::string::npos) << text;
    expectRoundTrip(d, false);
    expectRoundTrip(d, true);
}

TEST(Json, FloatsRoundTripBitExactly) {
    DisplayListData d = testing::simpleData();
    std::mt19937 rng(12345);
    std::vector<float> values = {-0.0f, 0.0f,     FLT_MIN,     -FLT_MAX,     FLT_MAX,      1e-45f,
                                 0.1f,  1.0f / 3, 16777217.0f, 123456789.0f, 3.4028233e38f};
    while (values.size() < 4000) {
        const float f = std::bit_cast<float>(static_cast<uint32_t>(rng()));
        if (std::isfinite(f)) values.push_back(f);
    }
    d.floats.insert(d.floats.end(), values.begin(), values.end()); // explicit floats: JSON numbers
    const uint32_t firstPoint = static_cast<uint32_t>(d.points.size());
    d.verbs.push_back(Verb::kMoveTo);
    for (size_t i = 0; i + 1 < values.size(); i += 2) {
        d.points.push_back({values[i], values[i + 1]});
        if (i > 0) d.verbs.push_back(Verb::kLineTo);
    }
    d.paths.push_back({5, static_cast<uint32_t>(d.verbs.size() - 5), firstPoint,
                       static_cast<uint32_t>(d.points.size() - firstPoint)}); // path text
    const DisplayList reread = mustRead(writeJson(mustValidate(d)));
    ASSERT_EQ(reread.data().floats.size(), d.floats.size());
    for (size_t i = 0; i < d.floats.size(); ++i)
        ASSERT_EQ(std::bit_cast<uint32_t>(reread.data().floats[i]),
                  std::bit_cast<uint32_t>(d.floats[i]))
            << "float " << i << " = " << d.floats[i];
    ASSERT_EQ(reread.data().points.size(), d.points.size());
    for (size_t i = 0; i < d.points.size(); ++i) {
        ASSERT_EQ(std::bit_cast<uint32_t>(reread.data().points[i].x),
                  std::bit_cast<uint32_t>(d.points[i].x))
            << i;
        ASSERT_EQ(std::bit_cast<uint32_t>(reread.data().points[i].y),
                  std::bit_cast<uint32_t>(d.points[i].y))
            << i;
    }
}

TEST(Json, NegativeZeroSurvives) {
    DisplayListData d = testing::simpleData();
    d.transforms.push_back({-0.0f, 1, 1, 0, -0.0f, 0});
    d.commands[0].transform = 1;
    const DisplayList reread = mustRead(writeJson(mustValidate(d)));
    EXPECT_TRUE(std::signbit(reread.data().transforms[1].a));
    EXPECT_TRUE(std::signbit(reread.data().transforms[1].e));
    EXPECT_FALSE(std::signbit(reread.data().transforms[1].f));
}

TEST(Json, PrettyOutputIsIndentedWithNumberArraysOnOneLine) {
    const std::string text = writeJson(mustValidate(testing::simpleData()), true);
    EXPECT_NE(text.find("\n  \"page\": [0, 0, 100, 100]"), std::string::npos) << text;
    EXPECT_NE(text.find("\n    {\"op\": \"fillPath\", \"path\": 0, \"paint\": 0}"),
              std::string::npos)
        << text;
    EXPECT_EQ(text.back(), '\n');
}

TEST(Json, ImageFieldsReadWithDefaultsOmitted) {
    // An image written before bitsPerComponent, decode, encoding and softMask existed reads
    // with their defaults, and writes back without them.
    const DisplayList old = mustRead(kHandWritten);
    const Image& im = old.data().images[0];
    EXPECT_EQ(im.bitsPerComponent, 8u);
    EXPECT_TRUE(im.decode.empty());
    EXPECT_EQ(im.encoding, ImageEncoding::kRaw);
    EXPECT_EQ(im.softMask, kNone);
    const std::string text = writeJson(old);
    for (const char* key : {"bitsPerComponent", "decode", "encoding", "softMask"})
        EXPECT_EQ(text.find(key), std::string::npos) << key;

    const DisplayList list = mustRead(R"({"tessera": 1, "page": [0, 0, 10, 10],
      "images": [{"width": 3, "height": 1, "isMask": true, "bitsPerComponent": 1,
                  "decode": [1, 0], "pixels": [160]},
                 {"width": 1, "height": 1, "space": 0, "bitsPerComponent": 16,
                  "pixels": [255, 0]},
                 {"width": 1, "height": 1, "space": 1, "softMask": 1, "pixels": [1, 2, 3]}]})");
    const DisplayListData& d = list.data();
    EXPECT_EQ(d.images[0].bitsPerComponent, 1u);
    EXPECT_EQ(d.images[0].decode, (std::vector<float>{1, 0}));
    EXPECT_EQ(d.images[1].bitsPerComponent, 16u);
    EXPECT_EQ(d.images[2].softMask, 1u);
    expectSameData(d, mustRead(writeJson(list)).data());

    const auto gif = readJson(R"({"tessera": 1, "images": [{"width": 1, "height": 1,
        "encoding": "gif", "pixels": [0]}]})");
    EXPECT_FALSE(gif.isOk());
}

TEST(Json, CompactOutputOfTheSimpleList) {
    EXPECT_EQ(writeJson(mustValidate(testing::simpleData())),
              R"({"tessera":1,"page":[0,0,100,100],"paths":["M 10 10 L 20 10 L 20 20 L 10 20 Z"],)"
              R"("paints":[{"kind":"solid","color":[1,0,0]}],)"
              R"("commands":[{"op":"fillPath","path":0,"paint":0}]})");
}

} // namespace
} // namespace tessera::dl
