// Validator rules for command lists: balance, nesting, sub-list ranges and references.
#include "sample_lists.h"

namespace tessera::dl {
namespace {

using testing::expectInvalid;

/// A builder with a path (0), a solid paint (0) and a group (0) ready for commands.
struct Scene {
    DisplayListBuilder b{{0, 0, 10, 10}};
    uint32_t path, paint, group;
    Scene() {
        path = b.addPath(PathBuilder().rect(0, 0, 1, 1));
        const float gray[] = {0.5f};
        paint = b.addSolidPaint(kDeviceGray, gray);
        group = b.addGroup({});
    }
    void fill() { b.fillPath(path, 0, FillRule::kNonZero, paint); }
    void clip() { b.pushClipPath(path, 0, FillRule::kNonZero); }
    Result<DisplayList> build(const Limits& limits = {}) { return b.build(limits); }
};

void expectBuildError(Scene& s, ErrorCode code, const std::string& fragment) {
    auto list = s.build();
    ASSERT_FALSE(list.isOk());
    EXPECT_EQ(list.status().code(), code) << list.status().toString();
    EXPECT_NE(list.status().message().find(fragment), std::string::npos) << list.status().message();
}

TEST(ValidateLists, NestedClipsAndGroupsBalance) {
    Scene s;
    s.clip();
    s.b.beginGroup(s.group);
    s.clip();
    s.fill();
    s.b.popClip();
    s.b.endGroup();
    s.b.popClip();
    s.b.beginGroup(s.group);
    s.b.endGroup();
    auto list = s.build();
    ASSERT_TRUE(list.isOk()) << list.status().toString();
    EXPECT_EQ(list->maxNesting(), 3u);
}

TEST(ValidateLists, PopWithoutPushIsUnbalanced) {
    Scene s;
    s.fill();
    s.b.popClip();
    expectBuildError(s, ErrorCode::kUnbalanced, "command 1 (popClip): no open clip to close");
}

TEST(ValidateLists, EndGroupCannotCloseAClip) {
    Scene s;
    s.clip();
    s.b.endGroup();
    expectBuildError(s, ErrorCode::kUnbalanced,
                     "command 1 (endGroup): no open group to close (innermost open is command 0)");
}

TEST(ValidateLists, PopClipCannotCloseAGroup) {
    Scene s;
    s.b.beginGroup(s.group);
    s.b.popClip();
    expectBuildError(s, ErrorCode::kUnbalanced, "command 1 (popClip): no open clip");
}

TEST(ValidateLists, UnclosedGroupIsUnbalanced) {
    Scene s;
    s.b.beginGroup(s.group);
    s.clip();
    s.b.popClip();
    expectBuildError(s, ErrorCode::kUnbalanced,
                     "main list: 1 clips/groups left open; command 0 (beginGroup): never closed");
}

TEST(ValidateLists, EachSubListBalancesOnItsOwn) {
    Scene s;
    s.clip(); // main opens a clip ...
    s.b.beginSubList();
    s.b.popClip(); // ... that a sub-list must not close
    s.b.endSubList();
    s.b.popClip();
    expectBuildError(s, ErrorCode::kUnbalanced, "(popClip): no open clip");
}

TEST(ValidateLists, UnclosedClipInSubList) {
    Scene s;
    s.fill();
    s.b.beginSubList();
    s.clip();
    s.b.endSubList();
    expectBuildError(s, ErrorCode::kUnbalanced, "sub-list 0: 1 clips/groups left open");
}

DisplayListData twoSubLists() {
    auto d = testing::simpleData();
    d.commands.push_back(d.commands[0]);
    d.commands.push_back(d.commands[0]);
    d.subLists = {{1, 1}, {2, 1}};
    return d;
}

TEST(ValidateLists, SubListRanges) {
    auto d = twoSubLists();
    EXPECT_TRUE(validate(d).isOk());
    d.subLists[1] = {1, 2};
    expectInvalid(d, ErrorCode::kInvalidArgument, "sub-list 0 overlaps sub-list 1");
    d = twoSubLists();
    d.subLists[0] = {0, 2};
    expectInvalid(d, ErrorCode::kInvalidArgument, "overlaps");
    d = twoSubLists();
    d.subLists[1] = {2, 2};
    expectInvalid(d, ErrorCode::kInvalidArgument, "sub-list 1: command range out of bounds");
    d = twoSubLists();
    d.main = {0, 4};
    expectInvalid(d, ErrorCode::kInvalidArgument, "main list: command range out of bounds");
    d = twoSubLists();
    d.subLists[0] = {1, 0}; // empty lists never overlap
    d.subLists.push_back({0, 0});
    EXPECT_TRUE(validate(d).isOk());
}

/// Sub-list i fills with a pattern whose cell is sub-list next[i] (kNone: a plain fill).
DisplayListData patternChain(const std::vector<uint32_t>& next) {
    DisplayListData d = testing::simpleData();
    for (size_t i = 0; i < next.size(); ++i) {
        Command c = d.commands[0];
        if (next[i] != kNone) {
            TilingPattern p;
            p.cell = next[i];
            p.xStep = p.yStep = 1;
            d.patterns.push_back(p);
            Paint paint;
            paint.kind = PaintKind::kPattern;
            paint.pattern = static_cast<uint32_t>(d.patterns.size() - 1);
            d.paints.push_back(paint);
            c.paint = static_cast<uint32_t>(d.paints.size() - 1);
        }
        d.subLists.push_back({static_cast<uint32_t>(d.commands.size()), 1});
        d.commands.push_back(c);
    }
    return d;
}

TEST(ValidateLists, PatternCycleIsRejected) {
    expectInvalid(patternChain({1, 0}), ErrorCode::kInvalidArgument,
                  "refers to itself through its patterns or soft masks");
    expectInvalid(patternChain({0}), ErrorCode::kInvalidArgument, "sub-list 0 refers to itself");
    EXPECT_TRUE(validate(patternChain({1, 2, kNone})).isOk());
}

TEST(ValidateLists, SoftMaskCycleIsRejected) {
    auto d = testing::simpleData();
    d.groups.push_back({});
    d.groups[0].softMask = 0;
    d.softMasks.push_back({SoftMaskKind::kAlpha, 0, kDeviceGray, {}, kNone});
    // Sub-list 0 is the mask content and begins the masked group itself.
    d.subLists.push_back({1, 2});
    d.commands.push_back({CommandTag::kBeginGroup, FillRule::kNonZero, kNone, 0, kNone, kNone, 0});
    d.commands.push_back({CommandTag::kEndGroup});
    expectInvalid(d, ErrorCode::kInvalidArgument, "sub-list 0 refers to itself");
    d.subLists[0] = {1, 0};
    d.commands.resize(1);
    d.commands.push_back({CommandTag::kBeginGroup, FillRule::kNonZero, kNone, 0, kNone, kNone, 0});
    d.commands.push_back({CommandTag::kEndGroup});
    d.main.commandCount = 3; // now main uses the mask: fine
    EXPECT_TRUE(validate(d).isOk());
}

} // namespace
} // namespace tessera::dl
