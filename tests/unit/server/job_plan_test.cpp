#include "tessera/server/job_plan.h"
#include "test_renderers.h"

#include <gtest/gtest.h>

namespace tessera::server {
namespace {

using testing::sampleList;
using testing::sizedParams;

Result<JobPlan> plan(const wire::JobParams& params, const wire::JobLimits& limits = {}) {
    static const dl::DisplayList list = sampleList(200, 100);
    return planJob(params, list, limits);
}

/// The error, expecting one with `code` whose message names `field`.
void expectError(const wire::JobParams& params, ErrorCode code, const std::string& field,
                 const wire::JobLimits& limits = {}) {
    Result<JobPlan> planned = plan(params, limits);
    ASSERT_FALSE(planned.isOk()) << "expected an error naming " << field;
    EXPECT_EQ(planned.status().code(), code) << planned.status().toString();
    EXPECT_NE(planned.status().message().find(field), std::string::npos)
        << "'" << planned.status().message() << "' does not name " << field;
}

TEST(JobPlan, FitsAndCentresThePageInTheOutputSize) {
    // 200 × 100 page into 100 × 100: scale 0.5, centred vertically (25 px bands).
    Result<JobPlan> p = plan(sizedParams(100, 100, 64));
    ASSERT_TRUE(p.isOk()) << p.status().toString();
    EXPECT_EQ(p->width, 100u);
    EXPECT_EQ(p->height, 100u);
    EXPECT_FLOAT_EQ(p->pageToDevice.a, 0.5f);
    EXPECT_FLOAT_EQ(p->pageToDevice.d, 0.5f);
    EXPECT_FLOAT_EQ(p->pageToDevice.e, 0.0f);
    EXPECT_FLOAT_EQ(p->pageToDevice.f, 25.0f);
    EXPECT_EQ(p->pageBox, (dl::Rect{0, 0, 200, 100}));
    EXPECT_EQ(p->format, render::PixelFormat::kRgba8Premultiplied);
    EXPECT_EQ(p->bytesPerPixel(), 4u);
}

TEST(JobPlan, BothSizesZeroRendersAtDpi) {
    wire::JobParams params = sizedParams(0, 0, 256);
    params.dpi = 144; // 2 px per page unit
    Result<JobPlan> p = plan(params);
    ASSERT_TRUE(p.isOk()) << p.status().toString();
    EXPECT_EQ(p->width, 400u);
    EXPECT_EQ(p->height, 200u);
    EXPECT_FLOAT_EQ(p->pageToDevice.a, 2.0f);
    EXPECT_EQ(p->tileColumns, 2u);
    EXPECT_EQ(p->tileRows, 1u);
}

TEST(JobPlan, PageBoxSelectsPartOfThePage) {
    wire::JobParams params = sizedParams(0, 0, 64);
    params.pageBox = {50, 20, 150, 70};
    params.dpi = 72;
    Result<JobPlan> p = plan(params);
    ASSERT_TRUE(p.isOk()) << p.status().toString();
    EXPECT_EQ(p->width, 100u);
    EXPECT_EQ(p->height, 50u);
    // Page point (50, 20) is output pixel (0, 0).
    const dl::Point origin = p->pageToDevice.apply({50, 20});
    EXPECT_FLOAT_EQ(origin.x, 0.0f);
    EXPECT_FLOAT_EQ(origin.y, 0.0f);
}

TEST(JobPlan, TileGridIsRowMajorAndClippedToTheRegion) {
    wire::JobParams params = sizedParams(200, 100, 64);
    params.region = {10, 20, 150, 70}; // 3 × 2 tiles, the last column 22 px, last row 6 px
    Result<JobPlan> p = plan(params);
    ASSERT_TRUE(p.isOk()) << p.status().toString();
    EXPECT_EQ(p->tileColumns, 3u);
    EXPECT_EQ(p->tileRows, 2u);
    ASSERT_EQ(p->tileCount(), 6u);
    const render::PixelRect first = p->tileRect(0), third = p->tileRect(2), last = p->tileRect(5);
    EXPECT_EQ(first.x, 10);
    EXPECT_EQ(first.y, 20);
    EXPECT_EQ(first.width, 64u);
    EXPECT_EQ(third.x, 138);
    EXPECT_EQ(third.width, 22u);
    EXPECT_EQ(last.x, 138);
    EXPECT_EQ(last.y, 84);
    EXPECT_EQ(last.width, 22u);
    EXPECT_EQ(last.height, 6u);
    // The tiles partition the region.
    uint64_t area = 0;
    for (uint32_t i = 0; i < p->tileCount(); ++i)
        area += uint64_t(p->tileRect(i).width) * p->tileRect(i).height;
    EXPECT_EQ(area, 150u * 70u);
    const render::RenderOptions options = p->tileOptions(4);
    EXPECT_EQ(options.width, 200u);
    EXPECT_EQ(options.region.x, 74);
    EXPECT_EQ(options.region.y, 84);
    EXPECT_EQ(options.cancel, nullptr);
}

TEST(JobPlan, EmptyRegionIsTheWholeOutput) {
    Result<JobPlan> p = plan(sizedParams(100, 50, 32));
    ASSERT_TRUE(p.isOk());
    EXPECT_EQ(p->region.width, 100u);
    EXPECT_EQ(p->region.height, 50u);
    EXPECT_EQ(p->tileCount(), 4u * 2u);
}

TEST(JobPlan, RegionMustLieInsideTheOutput) {
    wire::JobParams params = sizedParams(100, 100, 32);
    params.region = {90, 0, 11, 10};
    expectError(params, ErrorCode::kInvalidArgument, "region");
    params.region = {-1, 0, 10, 10};
    expectError(params, ErrorCode::kInvalidArgument, "region");
    params.region = {5, 5, 0, 10};
    expectError(params, ErrorCode::kInvalidArgument, "region");
    params.region = {90, 90, 10, 10}; // exactly at the edge is fine
    EXPECT_TRUE(plan(params).isOk());
}

TEST(JobPlan, OutputSizeFields) {
    expectError(sizedParams(100, 0, 32), ErrorCode::kInvalidArgument, "height");
    expectError(sizedParams(0, 100, 32), ErrorCode::kInvalidArgument, "width");
    wire::JobParams dpi = sizedParams(0, 0, 32);
    dpi.dpi = 0;
    expectError(dpi, ErrorCode::kInvalidArgument, "dpi");
    dpi.dpi = std::numeric_limits<float>::quiet_NaN();
    expectError(dpi, ErrorCode::kInvalidArgument, "dpi");
}

TEST(JobPlan, OutputLimitsAtLimitAndLimitPlusOne) {
    wire::JobLimits limits;
    limits.maxOutputDimension = 1000;
    limits.maxOutputPixels = 1000 * 500;
    EXPECT_TRUE(plan(sizedParams(1000, 500, 256), limits).isOk());
    expectError(sizedParams(1001, 400, 256), ErrorCode::kLimitExceeded, "width", limits);
    expectError(sizedParams(400, 1001, 256), ErrorCode::kLimitExceeded, "height", limits);
    expectError(sizedParams(1000, 501, 256), ErrorCode::kLimitExceeded, "maxOutputPixels", limits);
    wire::JobParams dpi = sizedParams(0, 0, 256);
    dpi.dpi = 72 * 5.01f; // 200 page units → 1002 px
    expectError(dpi, ErrorCode::kLimitExceeded, "width", limits);
}

TEST(JobPlan, TileSizeRange) {
    wire::JobLimits limits; // 16..4096
    EXPECT_TRUE(plan(sizedParams(100, 100, 16), limits).isOk());
    EXPECT_TRUE(plan(sizedParams(100, 100, 4096), limits).isOk());
    expectError(sizedParams(100, 100, 15), ErrorCode::kLimitExceeded, "tileSize", limits);
    expectError(sizedParams(100, 100, 4097), ErrorCode::kLimitExceeded, "tileSize", limits);
    expectError(sizedParams(100, 100, 0), ErrorCode::kLimitExceeded, "tileSize", limits);
}

TEST(JobPlan, PageBoxMustBeFiniteAndNonEmpty) {
    wire::JobParams params = sizedParams(100, 100, 32);
    params.pageBox = {10, 10, 5, 20};
    expectError(params, ErrorCode::kInvalidArgument, "pageBox");
    params.pageBox = {0, 0, std::numeric_limits<float>::infinity(), 10};
    expectError(params, ErrorCode::kInvalidArgument, "pageBox");
}

TEST(JobPlan, NChannelFormatsSpotsAndProfile) {
    wire::JobParams params = sizedParams(100, 100, 32);
    params.colorMode = wire::ColorMode::kNChannel;
    params.spots = {"PANTONE 185 C"};
    Result<JobPlan> p = plan(params);
    ASSERT_TRUE(p.isOk()) << p.status().toString();
    EXPECT_EQ(p->format, render::PixelFormat::kNChannel8);
    EXPECT_EQ(p->spots, std::vector<std::string>{"PANTONE 185 C"});
    EXPECT_EQ(p->bytesPerPixel(), 6u);
    EXPECT_EQ(p->outputProfile, nullptr);
    params.colorMode = wire::ColorMode::kNChannel16;
    p = plan(params);
    ASSERT_TRUE(p.isOk()) << p.status().toString();
    EXPECT_EQ(p->format, render::PixelFormat::kNChannel16);
    EXPECT_EQ(p->bytesPerPixel(), 12u);
    params.spots = {"Cyan"};
    expectError(params, ErrorCode::kInvalidArgument, "process ink");
    params.spots = {};
    params.displaySpace = "Display P3";
    expectError(params, ErrorCode::kInvalidArgument, "display space");
    params.displaySpace.clear();
    params.outputProfile = 0; // the test list has no ICC profiles
    expectError(params, ErrorCode::kInvalidArgument, "not an ICC profile of the display list");
}

TEST(JobPlan, SpotFields) {
    wire::JobParams rgb = sizedParams(100, 100, 32);
    rgb.spots = {"Gold"};
    expectError(rgb, ErrorCode::kInvalidArgument, "spots");

    wire::JobLimits limits;
    limits.maxSpots = 2;
    wire::JobParams n = sizedParams(100, 100, 32);
    n.colorMode = wire::ColorMode::kNChannel;
    n.spots = {"A", "B", "C"};
    expectError(n, ErrorCode::kLimitExceeded, "spots", limits);
    n.spots = {"A", "A"};
    expectError(n, ErrorCode::kInvalidArgument, "spots", limits);
    n.spots = {""};
    expectError(n, ErrorCode::kInvalidArgument, "spots", limits);
}

TEST(JobPlan, SchedulingFields) {
    wire::JobLimits limits;
    limits.maxDeadlineMs = 1000;
    limits.maxIdempotencyKeyBytes = 4;
    wire::JobParams p = sizedParams(100, 100, 32);
    p.deadlineMs = 1000;
    p.idempotencyKey = "abcd";
    EXPECT_TRUE(plan(p, limits).isOk());
    p.deadlineMs = 1001;
    expectError(p, ErrorCode::kLimitExceeded, "deadlineMs", limits);
    p.deadlineMs = 0;
    p.idempotencyKey = "abcde";
    expectError(p, ErrorCode::kLimitExceeded, "idempotencyKey", limits);

    wire::JobParams bad = sizedParams(100, 100, 32);
    bad.priority = wire::PriorityClass(7);
    expectError(bad, ErrorCode::kInvalidArgument, "priority");
    bad = sizedParams(100, 100, 32);
    bad.backend = render::BackendKind(9);
    expectError(bad, ErrorCode::kInvalidArgument, "backend");
    bad = sizedParams(100, 100, 32);
    bad.colorMode = wire::ColorMode(5);
    expectError(bad, ErrorCode::kInvalidArgument, "colorMode");
}

} // namespace
} // namespace tessera::server
