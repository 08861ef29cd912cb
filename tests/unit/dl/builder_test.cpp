#include "sample_lists.h"

namespace tessera::dl {
namespace {

TEST(Builder, PathIdsAndRangesAreSequential) {
    DisplayListBuilder b;
    const uint32_t a = b.addPath(PathBuilder().rect(0, 0, 1, 1));
    const uint32_t c = b.addPath(PathBuilder().moveTo(0, 0).cubicTo(1, 1, 2, 2, 3, 3));
    EXPECT_EQ(a, 0u);
    EXPECT_EQ(c, 1u);
    const DisplayListData& d = b.data();
    EXPECT_EQ(d.paths[0].verbCount, 5u);
    EXPECT_EQ(d.paths[0].pointCount, 4u);
    EXPECT_EQ(d.paths[1].firstVerb, 5u);
    EXPECT_EQ(d.paths[1].firstPoint, 4u);
    EXPECT_EQ(d.paths[1].pointCount, 4u);
    EXPECT_EQ(d.verbs.back(), Verb::kCubicTo);
}

TEST(Builder, IdentityTransformIsZeroAndRepeatsDedup) {
    DisplayListBuilder b;
    EXPECT_EQ(b.addTransform(Affine::identity()), 0u);
    const uint32_t t = b.addTransform(Affine::scale(2, 2));
    EXPECT_EQ(t, 1u);
    EXPECT_EQ(b.addTransform(Affine::scale(2, 2)), t);
    EXPECT_EQ(b.addTransform(Affine::translate(1, 0)), 2u);
    EXPECT_EQ(b.addTransform(Affine::identity()), 0u);
    EXPECT_EQ(b.data().transforms.size(), 3u);
}

TEST(Builder, StrokeDashesAndPaintComponentsGoToFloats) {
    DisplayListBuilder b;
    const float rgb[] = {0.1f, 0.2f, 0.3f}, dashes[] = {5, 6};
    const uint32_t p = b.addSolidPaint(kDeviceRGB, rgb, 0.5f, BlendMode::kScreen);
    const uint32_t s = b.addStroke({}, dashes);
    const DisplayListData& d = b.data();
    EXPECT_EQ(d.paints[p].firstComponent, 0u);
    EXPECT_EQ(d.paints[p].alpha, 0.5f);
    EXPECT_EQ(d.paints[p].blend, BlendMode::kScreen);
    EXPECT_EQ(d.strokes[s].firstDash, 3u);
    EXPECT_EQ(d.strokes[s].dashCount, 2u);
    EXPECT_EQ(d.floats, (std::vector<float>{0.1f, 0.2f, 0.3f, 5, 6}));
}

TEST(Builder, SubListsAreLaidOutAfterMain) {
    DisplayListBuilder b;
    const uint32_t path = b.addPath(PathBuilder().rect(0, 0, 1, 1));
    const float gray[] = {0.5f};
    const uint32_t paint = b.addSolidPaint(kDeviceGray, gray);
    b.fillPath(path, 0, FillRule::kNonZero, paint);
    const uint32_t cell = b.beginSubList();
    b.fillPath(path, 0, FillRule::kEvenOdd, paint);
    const uint32_t inner = b.beginSubList(); // opened while the first is open
    b.pushClipPath(path, 0, FillRule::kNonZero);
    b.popClip();
    b.endSubList();
    b.endSubList();
    b.fillPath(path, 0, FillRule::kNonZero, paint);
    auto list = b.build();
    ASSERT_TRUE(list.isOk()) << list.status().toString();
    const DisplayListData& d = list->data();
    EXPECT_EQ(cell, 0u);
    EXPECT_EQ(inner, 1u);
    EXPECT_EQ(d.main.firstCommand, 0u);
    EXPECT_EQ(d.main.commandCount, 2u);
    ASSERT_EQ(d.subLists.size(), 2u);
    EXPECT_EQ(d.subLists[0].firstCommand, 2u);
    EXPECT_EQ(d.subLists[0].commandCount, 1u);
    EXPECT_EQ(d.subLists[1].firstCommand, 3u);
    EXPECT_EQ(d.subLists[1].commandCount, 2u);
    EXPECT_EQ(d.commands[2].fillRule, FillRule::kEvenOdd);
    EXPECT_EQ(list->commands(d.subLists[1])[0].tag, CommandTag::kPushClipPath);
}

TEST(Builder, UnendedSubListIsUnbalanced) {
    DisplayListBuilder b;
    b.beginSubList();
    auto list = b.build();
    ASSERT_FALSE(list.isOk());
    EXPECT_EQ(list.status().code(), ErrorCode::kUnbalanced);
}

TEST(Builder, BuildLeavesTheBuilderEmpty) {
    DisplayListBuilder b({0, 0, 10, 10});
    b.addPath(PathBuilder().rect(0, 0, 1, 1));
    ASSERT_TRUE(b.build().isOk());
    EXPECT_TRUE(b.data().paths.empty());
    EXPECT_EQ(b.data().transforms.size(), 1u);
    EXPECT_EQ(b.data().colorSpaces.size(), 3u);
}

TEST(Builder, EverythingListValidatesWithItsNesting) {
    const DisplayList list = testing::mustValidate(testing::everythingData());
    EXPECT_EQ(list.maxNesting(), 2u);
    EXPECT_EQ(list.data().subLists.size(), 3u);
    EXPECT_EQ(list.colorSpace(list.paint(0).space).kind, ColorSpaceKind::kGray);
}

TEST(Names, EveryEnumHasItsStableName) {
    EXPECT_STREQ(commandTagName(CommandTag::kFillPath), "fillPath");
    EXPECT_STREQ(commandTagName(CommandTag::kPushClipStroke), "pushClipStroke");
    EXPECT_STREQ(commandTagName(CommandTag::kDrawImageMask), "drawImageMask");
    EXPECT_STREQ(commandTagName(CommandTag::kFillShading), "fillShading");
    EXPECT_STREQ(commandTagName(static_cast<CommandTag>(200)), "unknown");
    EXPECT_STREQ(blendModeName(BlendMode::kNormal), "normal");
    EXPECT_STREQ(blendModeName(BlendMode::kColorDodge), "colorDodge");
    EXPECT_STREQ(blendModeName(BlendMode::kLuminosity), "luminosity");
    EXPECT_STREQ(blendModeName(static_cast<BlendMode>(16)), "unknown");
    EXPECT_STREQ(colorSpaceKindName(ColorSpaceKind::kDeviceN), "deviceN");
    EXPECT_STREQ(colorSpaceKindName(ColorSpaceKind::kICC), "icc");
    EXPECT_STREQ(shadingKindName(ShadingKind::kFreeFormTriangles), "freeFormTriangles");
    EXPECT_STREQ(shadingKindName(ShadingKind::kTensorPatch), "tensorPatch");
    EXPECT_STREQ(shadingKindName(static_cast<ShadingKind>(0)), "unknown");
    EXPECT_STREQ(imageEncodingName(ImageEncoding::kRaw), "raw");
    EXPECT_STREQ(imageEncodingName(ImageEncoding::kTiff), "tiff");
    EXPECT_STREQ(imageEncodingName(static_cast<ImageEncoding>(kImageEncodingCount)), "unknown");
    for (int i = 0; i < kCommandTagCount; ++i)
        EXPECT_STRNE(commandTagName(static_cast<CommandTag>(i)), "unknown") << i;
    for (int i = 0; i < kBlendModeCount; ++i)
        EXPECT_STRNE(blendModeName(static_cast<BlendMode>(i)), "unknown") << i;
}

} // namespace
} // namespace tessera::dl
