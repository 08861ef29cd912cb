#include "tessera/cli/render_request.h"

#include <gtest/gtest.h>

namespace tessera::cli {
namespace {

constexpr dl::Rect kLetter = {0, 0, 612, 792};

TEST(OutputGeometry, WidthOnlyFollowsAspectRatio) {
    auto g = computeOutputGeometry(kLetter, 306u, std::nullopt, std::nullopt);
    ASSERT_TRUE(g.isOk()) << g.status().toString();
    EXPECT_EQ(g->width, 306u);
    EXPECT_EQ(g->height, 396u);
    EXPECT_FLOAT_EQ(g->pageToDevice.a, 0.5f);
    EXPECT_FLOAT_EQ(g->pageToDevice.d, 0.5f);
    EXPECT_NEAR(g->pageToDevice.e, 0.0f, 1e-4);
    EXPECT_NEAR(g->pageToDevice.f, 0.0f, 1e-4);
}

TEST(OutputGeometry, OtherSideIsRoundedAndPageCentred) {
    // 200 × 100 page, width 301: height round(150.5) = 151; scale 1.505, 0.25 px margin.
    auto g = computeOutputGeometry({0, 0, 200, 100}, 301u, std::nullopt, std::nullopt);
    ASSERT_TRUE(g.isOk());
    EXPECT_EQ(g->height, 151u);
    EXPECT_FLOAT_EQ(g->pageToDevice.a, 1.505f);
    EXPECT_NEAR(g->pageToDevice.f, 0.25f, 1e-4);
}

TEST(OutputGeometry, HeightOnlyFollowsAspectRatio) {
    auto g = computeOutputGeometry({10, 20, 110, 70}, std::nullopt, 25u, std::nullopt);
    ASSERT_TRUE(g.isOk());
    EXPECT_EQ(g->width, 50u);
    EXPECT_EQ(g->height, 25u);
    // Page origin (10, 20) lands on pixel (0, 0).
    const dl::Point origin = g->pageToDevice.apply({10, 20});
    EXPECT_NEAR(origin.x, 0.0f, 1e-4);
    EXPECT_NEAR(origin.y, 0.0f, 1e-4);
}

TEST(OutputGeometry, BothSidesFitCentred) {
    auto g = computeOutputGeometry({0, 0, 100, 100}, 200u, 100u, std::nullopt);
    ASSERT_TRUE(g.isOk());
    EXPECT_EQ(g->width, 200u);
    EXPECT_EQ(g->height, 100u);
    EXPECT_FLOAT_EQ(g->pageToDevice.a, 1.0f);
    EXPECT_FLOAT_EQ(g->pageToDevice.e, 50.0f);
    EXPECT_FLOAT_EQ(g->pageToDevice.f, 0.0f);
}

TEST(OutputGeometry, DpiScalesLikeMutool) {
    auto g = computeOutputGeometry(kLetter, std::nullopt, std::nullopt, 144.0f);
    ASSERT_TRUE(g.isOk());
    EXPECT_EQ(g->width, 1224u);
    EXPECT_EQ(g->height, 1584u);
    EXPECT_FLOAT_EQ(g->pageToDevice.a, 2.0f);
}

TEST(OutputGeometry, DefaultIs72Dpi) {
    auto g = computeOutputGeometry(kLetter, std::nullopt, std::nullopt, std::nullopt);
    ASSERT_TRUE(g.isOk());
    EXPECT_EQ(g->width, 612u);
    EXPECT_EQ(g->height, 792u);
    EXPECT_FLOAT_EQ(g->pageToDevice.a, 1.0f);
}

TEST(OutputGeometry, ConflictingFlagsAreRejected) {
    auto g = computeOutputGeometry(kLetter, 100u, std::nullopt, 96.0f);
    ASSERT_FALSE(g.isOk());
    EXPECT_EQ(g.status().code(), ErrorCode::kInvalidArgument);
}

TEST(OutputGeometry, EmptyPageAndZeroSizeAreRejected) {
    EXPECT_EQ(computeOutputGeometry({0, 0, 0, 10}, 100u, std::nullopt, std::nullopt).status().code(),
              ErrorCode::kInvalidArgument);
    EXPECT_EQ(computeOutputGeometry(kLetter, 0u, std::nullopt, std::nullopt).status().code(),
              ErrorCode::kInvalidArgument);
}

TEST(OutputGeometry, OutputPixelLimitApplies) {
    EXPECT_TRUE(computeOutputGeometry({0, 0, 100, 100}, 100u, 100u, std::nullopt, 10000).isOk());
    auto g = computeOutputGeometry({0, 0, 100, 100}, 101u, 100u, std::nullopt, 10000);
    ASSERT_FALSE(g.isOk());
    EXPECT_EQ(g.status().code(), ErrorCode::kLimitExceeded);
}

TEST(RenderRequestCheck, DpiWithWidthIsAUsageError) {
    RenderRequest r;
    r.input = "a.json";
    r.output = "a.png";
    EXPECT_TRUE(validateRequest(r).isOk());
    r.dpi = 96.0f;
    r.width = 10;
    EXPECT_EQ(validateRequest(r).code(), ErrorCode::kInvalidArgument);
}

} // namespace
} // namespace tessera::cli
