// Every limit the validator enforces, at the limit (passes) and one past it (kLimitExceeded).
// Limits::maxOutputPixels is checked by renderers, not here.
#include "sample_lists.h"

namespace tessera::dl {
namespace {

using testing::expectInvalid;
using testing::linearFunction;
using testing::simpleData;

/// `atLimit` validates under `limits`; `overLimit` fails with kLimitExceeded naming `fragment`.
void expectLimit(DisplayListData atLimit, DisplayListData overLimit, const Limits& limits,
                 const std::string& fragment) {
    auto ok = validate(std::move(atLimit), limits);
    EXPECT_TRUE(ok.isOk()) << ok.status().toString();
    expectInvalid(std::move(overLimit), ErrorCode::kLimitExceeded, fragment, limits);
}

DisplayListData withFills(size_t n) {
    auto d = simpleData();
    d.commands.assign(n, d.commands[0]);
    d.main.commandCount = static_cast<uint32_t>(n);
    return d;
}

TEST(ValidateLimits, MaxCommands) {
    Limits l;
    l.maxCommands = 10;
    expectLimit(withFills(10), withFills(11), l, "maxCommands (10) exceeded: 11 commands");
}

DisplayListData withPaths(size_t n) {
    auto d = simpleData();
    d.paths.assign(n, d.paths[0]); // shared ranges still count once per path
    return d;
}

TEST(ValidateLimits, MaxVerbs) {
    Limits l;
    l.maxVerbs = 10; // each rectangle has 5 verbs
    expectLimit(withPaths(2), withPaths(3), l, "maxVerbs (10) exceeded: 15 verbs used by paths");
    auto d = simpleData();
    d.verbs.resize(11, Verb::kClose); // unreferenced verbs count too
    expectInvalid(d, ErrorCode::kLimitExceeded, "maxVerbs (10) exceeded: 11 verbs", l);
}

TEST(ValidateLimits, MaxPoints) {
    Limits l;
    l.maxPoints = 8; // each rectangle has 4 points
    expectLimit(withPaths(2), withPaths(3), l, "maxPoints (8) exceeded: 12 points used by paths");
    auto d = simpleData();
    d.points.resize(9);
    expectInvalid(d, ErrorCode::kLimitExceeded, "maxPoints (8) exceeded: 9 points", l);
}

DisplayListData nested(size_t depth) {
    auto d = simpleData();
    const Command clip{CommandTag::kPushClipPath, FillRule::kNonZero, 0, 0, kNone, kNone, kNone};
    d.groups.push_back({});
    const Command group{CommandTag::kBeginGroup, FillRule::kNonZero, kNone, 0, kNone, kNone, 0};
    std::vector<Command> commands;
    for (size_t i = 0; i < depth; ++i) commands.push_back(i % 2 ? group : clip);
    commands.push_back(d.commands[0]);
    for (size_t i = depth; i-- > 0;)
        commands.push_back(i % 2 ? Command{CommandTag::kEndGroup} : Command{CommandTag::kPopClip});
    d.commands = commands;
    d.main.commandCount = static_cast<uint32_t>(commands.size());
    return d;
}

TEST(ValidateLimits, MaxNestingDepth) {
    Limits l;
    l.maxNestingDepth = 4;
    EXPECT_EQ(validate(nested(4), l)->maxNesting(), 4u);
    expectLimit(nested(4), nested(5), l,
                "command 4 (pushClipPath): maxNestingDepth (4) exceeded: 5 open clips and groups");
}

/// Sub-list 0 → 1 → ... → n-1 through pattern cells: a chain `n - 1` references deep, and the
/// main list fills with sub-list 0's pattern, one more.
DisplayListData patternChain(size_t n) {
    DisplayListData d = simpleData();
    for (uint32_t i = 0; i < n; ++i) {
        TilingPattern p;
        p.cell = i;
        p.xStep = p.yStep = 1;
        d.patterns.push_back(p);
        Paint paint;
        paint.kind = PaintKind::kPattern;
        paint.pattern = i;
        d.paints.push_back(paint); // paint i + 1 fills with sub-list i
    }
    for (uint32_t i = 0; i < n; ++i) {
        Command c = d.commands[0];
        if (i + 1 < n) c.paint = i + 2;
        d.subLists.push_back({static_cast<uint32_t>(d.commands.size()), 1});
        d.commands.push_back(c);
    }
    d.commands[0].paint = 1;
    return d;
}

TEST(ValidateLimits, MaxSubListDepth) {
    Limits l;
    l.maxSubListDepth = 3;
    expectLimit(patternChain(3), patternChain(4), l, "maxSubListDepth (3) exceeded: 4");
}

DisplayListData withDashes(size_t n) {
    auto d = simpleData();
    StrokeStyle s;
    s.firstDash = static_cast<uint32_t>(d.floats.size());
    s.dashCount = static_cast<uint32_t>(n);
    d.floats.resize(d.floats.size() + n, 1.0f);
    d.strokes.push_back(s);
    return d;
}

TEST(ValidateLimits, MaxDashes) {
    Limits l;
    l.maxDashes = 4;
    expectLimit(withDashes(4), withDashes(5), l, "maxDashes (4) exceeded: 5 dashes");
}

DisplayListData withImage(uint32_t w, uint32_t h, uint32_t space = kDeviceGray) {
    auto d = simpleData();
    const uint32_t components = d.colorSpaces[space].components;
    d.images.push_back({w, h, space, false, false, false, std::vector<uint8_t>(size_t{w} * h * components)});
    return d;
}

TEST(ValidateLimits, MaxImageDimension) {
    Limits l;
    l.maxImageDimension = 16;
    expectLimit(withImage(16, 2), withImage(17, 2), l, "maxImageDimension (16) exceeded: 17");
    expectLimit(withImage(2, 16), withImage(2, 17), l, "maxImageDimension (16) exceeded");
}

TEST(ValidateLimits, MaxImagePixels) {
    Limits l;
    l.maxImagePixels = 12;
    expectLimit(withImage(4, 3), withImage(13, 1), l, "maxImagePixels (12) exceeded: 13 pixels");
}

TEST(ValidateLimits, MaxImageBytes) {
    Limits l;
    l.maxImageBytes = 12 + 3; // in all images together
    auto atLimit = withImage(2, 2, kDeviceRGB);
    atLimit.images.push_back({1, 1, kDeviceRGB, false, false, false, {1, 2, 3}});
    auto over = atLimit;
    over.images.push_back({1, 1, kDeviceGray, false, false, false, {1}});
    expectLimit(atLimit, over, l, "maxImageBytes (15) exceeded: 16 image bytes in total");
}

DisplayListData withDeviceN(uint32_t n) {
    auto d = simpleData();
    d.functions.push_back(linearFunction(n, 1));
    ColorSpace cs{ColorSpaceKind::kDeviceN, n, {}, kDeviceGray, 0, kNone};
    for (uint32_t i = 0; i < n; ++i) cs.colorants.push_back("ink" + std::to_string(i));
    d.colorSpaces.push_back(cs);
    return d;
}

TEST(ValidateLimits, MaxColorants) {
    Limits l;
    l.maxColorants = 5; // not below 4: DeviceCMYK is in every list
    auto over = withDeviceN(5);
    over.colorSpaces[3].components = 6; // checked before its tint transform
    over.colorSpaces[3].colorants.push_back("ink5");
    expectLimit(withDeviceN(5), over, l, "color space 3: maxColorants (5) exceeded: 6 components");
    auto fn = simpleData();
    fn.functions.push_back(linearFunction(1, 5));
    auto fnOver = simpleData();
    fnOver.functions.push_back(linearFunction(1, 6));
    expectLimit(fn, fnOver, l, "function 0: maxColorants (5) exceeded: 6 outputs");
    auto inputs = simpleData();
    inputs.functions.push_back(linearFunction(6, 1));
    expectInvalid(inputs, ErrorCode::kLimitExceeded, "function 0: maxColorants (5) exceeded: 6 inputs", l);
}

DisplayListData withFunction(uint32_t size, uint32_t outputs) {
    auto d = simpleData();
    SampledFunction f = linearFunction(1, outputs);
    f.size = {size};
    f.samples.assign(size_t{size} * outputs, 0.5f);
    d.functions.push_back(f);
    return d;
}

TEST(ValidateLimits, MaxFunctionSamples) {
    Limits l;
    l.maxFunctionSamples = 12; // samples × outputs
    expectLimit(withFunction(4, 3), withFunction(13, 1), l,
                "maxFunctionSamples (12) exceeded: 13 samples × outputs");
    // A huge size is rejected before anything proportional to it.
    auto huge = simpleData();
    SampledFunction f = linearFunction(2, 1);
    f.size = {0xFFFFFFFFu, 0xFFFFFFFFu};
    huge.functions.push_back(f);
    expectInvalid(huge, ErrorCode::kLimitExceeded, "maxFunctionSamples", l);
}

DisplayListData withMesh(size_t triangles) {
    auto d = simpleData();
    Shading s;
    s.kind = ShadingKind::kFreeFormTriangles;
    s.meshPoints.assign(3 * triangles, Point{0, 0});
    s.meshColors.assign(9 * triangles, 0.5f);
    d.shadings.push_back(s);
    return d;
}

TEST(ValidateLimits, MaxMeshVertices) {
    Limits l;
    l.maxMeshVertices = 6;
    expectLimit(withMesh(2), withMesh(3), l, "shading 0: maxMeshVertices (6) exceeded: 9 mesh points");
}

TEST(ValidateLimits, MaxResources) {
    Limits l;
    l.maxResources = 5;
    auto paints = simpleData();
    paints.paints.assign(5, paints.paints[0]);
    auto tooMany = paints;
    tooMany.paints.push_back(paints.paints[0]);
    expectLimit(paints, tooMany, l, "maxResources (5) exceeded: 6 paints");
    auto spaces = simpleData();
    spaces.colorSpaces.assign(5, spaces.colorSpaces[0]);
    spaces.colorSpaces[1] = simpleData().colorSpaces[1];
    spaces.colorSpaces[2] = simpleData().colorSpaces[2];
    auto moreSpaces = spaces;
    moreSpaces.colorSpaces.push_back(spaces.colorSpaces[0]);
    expectLimit(spaces, moreSpaces, l, "maxResources (5) exceeded: 6 color spaces");
    auto transforms = simpleData();
    transforms.transforms.resize(6);
    expectInvalid(transforms, ErrorCode::kLimitExceeded, "6 transforms", l);
    auto subLists = simpleData();
    subLists.subLists.resize(6);
    expectInvalid(subLists, ErrorCode::kLimitExceeded, "6 sub-lists", l);
}

} // namespace
} // namespace tessera::dl
