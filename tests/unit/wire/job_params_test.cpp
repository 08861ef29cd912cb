#include "wire_test_util.h"

namespace tessera::wire {
namespace {

using testing::expectError;

JobParams sized(uint32_t width, uint32_t height) {
    JobParams p;
    p.width = width;
    p.height = height;
    return p;
}

TEST(JobParams, DefaultsAndUnusualValuesAreValid) {
    EXPECT_TRUE(validateJobParams({}).isOk());
    EXPECT_TRUE(validateJobParams(testing::unusualParams()).isOk());
}

TEST(JobParams, OutputSizeLimits) {
    const JobLimits l;
    EXPECT_TRUE(validateJobParams(sized(l.maxOutputDimension, 1)).isOk());
    expectError(validateJobParams(sized(l.maxOutputDimension + 1, 1)), ErrorCode::kLimitExceeded,
                "maxOutputDimension (65536) exceeded: 65537");
    JobLimits small;
    small.maxOutputPixels = 100;
    EXPECT_TRUE(validateJobParams(sized(10, 10), small).isOk());
    expectError(validateJobParams(sized(101, 1), small), ErrorCode::kLimitExceeded,
                "maxOutputPixels (100) exceeded: 101 output pixels");
    expectError(validateJobParams(sized(10, 0)), ErrorCode::kInvalidArgument,
                "width and height must both be set");
}

TEST(JobParams, TileSizeRange) {
    const JobLimits l;
    JobParams p;
    p.tileSize = l.minTileSize;
    EXPECT_TRUE(validateJobParams(p).isOk());
    p.tileSize = l.maxTileSize;
    EXPECT_TRUE(validateJobParams(p).isOk());
    p.tileSize = l.minTileSize - 1;
    expectError(validateJobParams(p), ErrorCode::kInvalidArgument,
                "tile size 15 is outside 16..4096");
    p.tileSize = l.maxTileSize + 1;
    expectError(validateJobParams(p), ErrorCode::kInvalidArgument, "tile size 4097");
}

TEST(JobParams, SpotsKeyAndDeadlineLimits) {
    const JobLimits l;
    JobParams p;
    p.colorMode = ColorMode::kNChannel;
    for (uint32_t i = 0; i < l.maxSpots; ++i)
        p.spots.push_back("spot " + std::to_string(i));
    EXPECT_TRUE(validateJobParams(p).isOk());
    p.spots.push_back("one more");
    expectError(validateJobParams(p), ErrorCode::kLimitExceeded,
                "maxSpots (27) exceeded: 28 spots");
    p = {};
    p.idempotencyKey.assign(l.maxIdempotencyKeyBytes, 'k');
    EXPECT_TRUE(validateJobParams(p).isOk());
    p.idempotencyKey += 'k';
    expectError(validateJobParams(p), ErrorCode::kLimitExceeded,
                "maxIdempotencyKeyBytes (128) exceeded: 129");
    p = {};
    p.deadlineMs = l.maxDeadlineMs;
    EXPECT_TRUE(validateJobParams(p).isOk());
    p.deadlineMs = l.maxDeadlineMs + 1;
    expectError(validateJobParams(p), ErrorCode::kLimitExceeded, "maxDeadlineMs");
}

TEST(JobParams, ContentRules) {
    JobParams p;
    p.spots = {"Gold"};
    expectError(validateJobParams(p), ErrorCode::kInvalidArgument, "spots are only for NChannel");
    p.colorMode = ColorMode::kNChannel;
    p.spots = {"Gold", "Gold"};
    expectError(validateJobParams(p), ErrorCode::kInvalidArgument, "'Gold' is listed twice");
    p.spots = {""};
    expectError(validateJobParams(p), ErrorCode::kInvalidArgument, "empty name");
    p = {};
    p.dpi = 0;
    expectError(validateJobParams(p), ErrorCode::kInvalidArgument, "dpi must be finite and > 0");
    p = {};
    p.pageBox.x1 = std::numeric_limits<float>::infinity();
    expectError(validateJobParams(p), ErrorCode::kInvalidArgument, "page box is not finite");
    p = sized(100, 100);
    p.region = {50, 50, 51, 10};
    expectError(validateJobParams(p), ErrorCode::kInvalidArgument, "region is outside the output");
    p.region = {-1, 0, 5, 5};
    expectError(validateJobParams(p), ErrorCode::kInvalidArgument, "negative");
    p = {};
    p.colorMode = static_cast<ColorMode>(3);
    expectError(validateJobParams(p), ErrorCode::kInvalidArgument, "color mode out of range: 3");
    p = {};
    p.allSpots = true;
    expectError(validateJobParams(p), ErrorCode::kInvalidArgument, "spots are only for NChannel");
    p.colorMode = ColorMode::kNChannel16;
    EXPECT_TRUE(validateJobParams(p).isOk());
    p.spots = {"Gold"};
    expectError(validateJobParams(p), ErrorCode::kInvalidArgument, "exclusive");
    p = {};
    p.outputProfile = 0;
    expectError(validateJobParams(p), ErrorCode::kInvalidArgument, "only for NChannel");
    p = {};
    p.displaySpace = "Display P3";
    EXPECT_TRUE(validateJobParams(p).isOk());
    p.colorMode = ColorMode::kNChannel;
    expectError(validateJobParams(p), ErrorCode::kInvalidArgument, "display space is only for RGB");
    p = {};
    p.backend = static_cast<render::BackendKind>(4);
    expectError(validateJobParams(p), ErrorCode::kInvalidArgument, "backend out of range: 4");
    p = {};
    p.priority = static_cast<PriorityClass>(2);
    expectError(validateJobParams(p), ErrorCode::kInvalidArgument, "priority out of range: 2");
}

} // namespace
} // namespace tessera::wire
