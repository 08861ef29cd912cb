// Validator rules for the page, the flat arrays, paths, strokes and single commands.
#include "sample_lists.h"

#include <limits>

namespace tessera::dl {
namespace {

using testing::expectInvalid;
using testing::simpleData;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

TEST(Validate, SimpleListIsValid) {
    auto list = validate(simpleData());
    ASSERT_TRUE(list.isOk()) << list.status().toString();
    EXPECT_EQ(list->mainCommands().size(), 1u);
    EXPECT_EQ(list->maxNesting(), 0u);
}

TEST(Validate, PageMustBeFiniteAndNonEmpty) {
    auto d = simpleData();
    d.page = {0, 0, 0, 10};
    expectInvalid(d, ErrorCode::kInvalidArgument, "page");
    d.page = {0, 0, kInf, 10};
    expectInvalid(d, ErrorCode::kInvalidArgument, "page");
}

TEST(Validate, PointsFloatsAndTransformsMustBeFinite) {
    auto d = simpleData();
    d.points[2].y = kNaN;
    expectInvalid(d, ErrorCode::kInvalidArgument, "point 2 is not finite");
    d = simpleData();
    d.floats[1] = kInf;
    expectInvalid(d, ErrorCode::kInvalidArgument, "float 1");
    d = simpleData();
    d.transforms.push_back({1, 0, 0, kNaN, 0, 0});
    expectInvalid(d, ErrorCode::kInvalidArgument, "transform 1 is not finite");
}

TEST(Validate, TransformZeroIsTheIdentity) {
    auto d = simpleData();
    d.transforms[0] = Affine::scale(2, 2);
    expectInvalid(d, ErrorCode::kInvalidArgument, "transform 0 must be the identity");
    d.transforms.clear();
    expectInvalid(d, ErrorCode::kInvalidArgument, "transform 0");
}

TEST(Validate, VerbsMustBeInRange) {
    auto d = simpleData();
    d.verbs[1] = static_cast<Verb>(9);
    expectInvalid(d, ErrorCode::kInvalidArgument, "verb 1 out of range");
}

TEST(Validate, PathMustStartWithMoveTo) {
    auto d = simpleData();
    d.verbs[0] = Verb::kLineTo;
    expectInvalid(d, ErrorCode::kInvalidArgument, "path 0: first verb must be moveTo");
}

TEST(Validate, PathPointCountMustMatchItsVerbs) {
    auto d = simpleData();
    d.points.push_back({1, 1});
    d.paths[0].pointCount += 1; // one point more than the verbs consume
    expectInvalid(d, ErrorCode::kInvalidArgument, "verbs consume 4 points but the path has 5");
    d = simpleData();
    d.verbs[1] = Verb::kCubicTo; // consumes 3 where the line consumed 1
    expectInvalid(d, ErrorCode::kInvalidArgument, "verbs consume 6 points");
}

TEST(Validate, PathRangesMustBeInBounds) {
    auto d = simpleData();
    d.paths[0].verbCount = 6;
    expectInvalid(d, ErrorCode::kInvalidArgument, "path 0: verb range");
    d = simpleData();
    d.paths[0].firstPoint = 0xFFFFFFF0u; // would overflow 32 bits
    expectInvalid(d, ErrorCode::kInvalidArgument, "path 0: point range");
}

TEST(Validate, EmptyPathIsAllowedButNotWithPoints) {
    auto d = simpleData();
    d.paths.push_back({0, 0, 0, 0});
    EXPECT_TRUE(validate(d).isOk());
    d.paths.back().pointCount = 1;
    expectInvalid(d, ErrorCode::kInvalidArgument, "path 1: empty path has points");
}

TEST(Validate, PathsMaySharePointRanges) {
    auto d = simpleData();
    d.paths.push_back(d.paths[0]);
    d.commands.push_back(d.commands[0]);
    d.commands.back().path = 1;
    d.main.commandCount = 2;
    EXPECT_TRUE(validate(d).isOk());
}

StrokeStyle& addStroke(DisplayListData& d, std::vector<float> dashes = {}) {
    StrokeStyle s;
    s.firstDash = static_cast<uint32_t>(d.floats.size());
    s.dashCount = static_cast<uint32_t>(dashes.size());
    d.floats.insert(d.floats.end(), dashes.begin(), dashes.end());
    d.strokes.push_back(s);
    return d.strokes.back();
}

TEST(Validate, StrokeParameters) {
    auto d = simpleData();
    addStroke(d).width = -1;
    expectInvalid(d, ErrorCode::kInvalidArgument, "stroke 0: width");
    d = simpleData();
    addStroke(d).width = kInf;
    expectInvalid(d, ErrorCode::kInvalidArgument, "width");
    d = simpleData();
    addStroke(d).miterLimit = 0.5f;
    expectInvalid(d, ErrorCode::kInvalidArgument, "miterLimit");
    d = simpleData();
    addStroke(d).dashPhase = kNaN;
    expectInvalid(d, ErrorCode::kInvalidArgument, "dashPhase");
    d = simpleData();
    addStroke(d).join = static_cast<LineJoin>(3);
    expectInvalid(d, ErrorCode::kInvalidArgument, "line join");
    d = simpleData();
    addStroke(d).cap = static_cast<LineCap>(7);
    expectInvalid(d, ErrorCode::kInvalidArgument, "line cap");
    d = simpleData();
    addStroke(d).width = 0; // hairline
    EXPECT_TRUE(validate(d).isOk());
}

TEST(Validate, DashArrays) {
    auto d = simpleData();
    addStroke(d, {3, -1});
    expectInvalid(d, ErrorCode::kInvalidArgument, "dash 1 is negative");
    d = simpleData();
    addStroke(d, {0, 0});
    expectInvalid(d, ErrorCode::kInvalidArgument, "sum to zero");
    d = simpleData();
    addStroke(d, {0, 2, 0});
    EXPECT_TRUE(validate(d).isOk());
    d = simpleData();
    addStroke(d, {1, 2}).dashCount = 5;
    expectInvalid(d, ErrorCode::kInvalidArgument, "dash range out of bounds");
}

// --- single commands -------------------------------------------------------------------------

DisplayListData withCommand(const Command& c) {
    auto d = simpleData();
    d.commands.push_back(c);
    d.main.commandCount = static_cast<uint32_t>(d.commands.size());
    return d;
}

TEST(ValidateCommand, ErrorNamesTheCommandIndexAndTag) {
    Command c{CommandTag::kFillPath, FillRule::kNonZero, 7, 0, 0, kNone, kNone};
    expectInvalid(withCommand(c), ErrorCode::kInvalidArgument, "command 1 (fillPath): path out of range");
}

TEST(ValidateCommand, EnumsOutOfRange) {
    Command c{static_cast<CommandTag>(42)};
    expectInvalid(withCommand(c), ErrorCode::kInvalidArgument, "command 1 (unknown): tag out of range: 42");
    Command f{CommandTag::kFillPath, static_cast<FillRule>(2), 0, 0, 0, kNone, kNone};
    expectInvalid(withCommand(f), ErrorCode::kInvalidArgument, "fill rule out of range");
}

TEST(ValidateCommand, RequiredIndices) {
    expectInvalid(withCommand({CommandTag::kFillPath, FillRule::kNonZero, 0, 0, kNone, kNone, kNone}),
                  ErrorCode::kInvalidArgument, "paint out of range");
    expectInvalid(withCommand({CommandTag::kFillPath, FillRule::kNonZero, 0, 3, 0, kNone, kNone}),
                  ErrorCode::kInvalidArgument, "transform out of range");
    expectInvalid(withCommand({CommandTag::kStrokePath, FillRule::kNonZero, 0, 0, 0, kNone, kNone}),
                  ErrorCode::kInvalidArgument, "(strokePath): stroke out of range");
    expectInvalid(withCommand({CommandTag::kPushClipPath, FillRule::kNonZero, kNone, 0, kNone, kNone, kNone}),
                  ErrorCode::kInvalidArgument, "(pushClipPath): path out of range");
    expectInvalid(withCommand({CommandTag::kBeginGroup, FillRule::kNonZero, kNone, 0, kNone, kNone, 0}),
                  ErrorCode::kInvalidArgument, "(beginGroup): group out of range");
    expectInvalid(withCommand({CommandTag::kDrawImage, FillRule::kNonZero, kNone, 0, kNone, kNone, 0}),
                  ErrorCode::kInvalidArgument, "(drawImage): image out of range");
}

TEST(ValidateCommand, UnusedFieldsMustBeNone) {
    expectInvalid(withCommand({CommandTag::kFillPath, FillRule::kNonZero, 0, 0, 0, 0, kNone}),
                  ErrorCode::kInvalidArgument, "stroke must be none");
    expectInvalid(withCommand({CommandTag::kPushClipPath, FillRule::kNonZero, 0, 0, 0, kNone, kNone}),
                  ErrorCode::kInvalidArgument, "paint must be none");
    expectInvalid(withCommand({CommandTag::kFillShading, FillRule::kNonZero, kNone, 1, 0, kNone, kNone}),
                  ErrorCode::kInvalidArgument, "transform must be 0");
    expectInvalid(withCommand({CommandTag::kFillPath, FillRule::kNonZero, 0, 0, 0, kNone, 0}),
                  ErrorCode::kInvalidArgument, "resource must be none");
}

TEST(ValidateCommand, FillShadingNeedsAShadingPaint) {
    expectInvalid(withCommand({CommandTag::kFillShading, FillRule::kNonZero, kNone, 0, 0, kNone, kNone}),
                  ErrorCode::kInvalidArgument, "(fillShading): paint must be a shading paint");
}

DisplayListData withImages() {
    auto d = simpleData();
    d.images.push_back({1, 1, kDeviceGray, false, false, false, {7}});
    d.images.push_back({1, 1, kDeviceRGB, false, true, false, {255}});
    return d;
}

TEST(ValidateCommand, ImagesAndMasks) {
    auto d = withImages();
    d.commands.push_back({CommandTag::kDrawImage, FillRule::kNonZero, kNone, 0, kNone, kNone, 0});
    d.commands.push_back({CommandTag::kDrawImage, FillRule::kNonZero, kNone, 0, 0, kNone, 0});
    d.commands.push_back({CommandTag::kDrawImageMask, FillRule::kNonZero, kNone, 0, 0, kNone, 1});
    d.main.commandCount = 4;
    EXPECT_TRUE(validate(d).isOk());
    d.commands[3].paint = kNone;
    expectInvalid(d, ErrorCode::kInvalidArgument, "command 3 (drawImageMask): paint out of range");
    d.commands[3].paint = 0;
    d.commands[3].resource = 0;
    expectInvalid(d, ErrorCode::kInvalidArgument, "image is not a stencil mask");
    d.commands[3].resource = 1;
    d.commands[1].resource = 1;
    expectInvalid(d, ErrorCode::kInvalidArgument, "command 1 (drawImage): image is a stencil mask");
}

TEST(ValidateCommand, CommandsOutsideAnyListAreStillChecked) {
    auto d = simpleData();
    d.commands.push_back({CommandTag::kFillPath, FillRule::kNonZero, 9, 0, 0, kNone, kNone});
    expectInvalid(d, ErrorCode::kInvalidArgument, "command 1 (fillPath): path out of range");
}

} // namespace
} // namespace tessera::dl
