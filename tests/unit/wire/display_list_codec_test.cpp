#include "wire_test_util.h"

namespace tessera::wire {
namespace {

using dl::testing::everythingData;
using dl::testing::mustValidate;
using dl::testing::simpleData;
using testing::expectError;
using testing::mustOk;

void expectListRoundTrip(const dl::DisplayList& list) {
    const auto payload = mustOk(encodeDisplayList(list));
    const dl::DisplayList decoded = mustOk(decodeDisplayList(payload));
    testing::expectSameList(list, decoded);
    // Deterministic: the decoded list encodes to the same bytes.
    EXPECT_EQ(mustOk(encodeDisplayList(decoded)), payload);
}

TEST(DisplayListCodec, SampleListsRoundTrip) {
    expectListRoundTrip(mustValidate(simpleData()));
    expectListRoundTrip(mustValidate(everythingData()));
    expectListRoundTrip(mustValidate(dl::DisplayListData{}));
}

TEST(DisplayListCodec, RandomListsRoundTrip) {
    for (uint32_t seed = 1; seed <= 30; ++seed) {
        SCOPED_TRACE(seed);
        expectListRoundTrip(testing::randomDrawableList(seed));
    }
}

TEST(DisplayListCodec, SampleListsRoundTripInsideASubmitJob) {
    for (const dl::DisplayListData& data : {simpleData(), everythingData()}) {
        const SubmitJob job{testing::unusualParams(), mustValidate(data), {}};
        const auto frame = mustOk(encodeMessageFrame(job, 31));
        FrameReader reader;
        reader.append(frame);
        auto next = reader.next();
        ASSERT_TRUE(next.isOk() && next->has_value());
        ASSERT_EQ((*next)->header.messageType(), MessageType::kSubmitJob);
        const SubmitJob decoded = mustOk(decodeSubmitJob((*next)->payload));
        testing::expectSameParams(decoded.params, job.params);
        testing::expectSameList(decoded.displayList, job.displayList);
        EXPECT_TRUE(decoded.resources.empty());
    }
}

TEST(DisplayListCodec, ValidatorErrorsComeBackWithTheCommandIndex) {
    dl::DisplayListData d = simpleData();
    dl::Command bad = d.commands[0];
    bad.path = 7;
    d.commands.push_back(bad);
    d.main.commandCount = 2;
    const auto payload = mustOk(encodeDisplayList(d));
    const auto decoded = decodeDisplayList(payload);
    expectError(decoded, ErrorCode::kInvalidArgument, "command 1 (fillPath): path out of range");
    EXPECT_EQ(errorFromStatus(decoded.status()).commandIndex, 1u);

    dl::DisplayListData unbalanced = simpleData();
    unbalanced.commands.push_back({dl::CommandTag::kPopClip});
    unbalanced.main.commandCount = 2;
    expectError(decodeDisplayList(mustOk(encodeDisplayList(unbalanced))), ErrorCode::kUnbalanced,
                "command 1 (popClip)");
}

TEST(DisplayListCodec, OutOfRangeEnumsAndFlagsReachTheValidator) {
    dl::DisplayListData d = simpleData();
    d.commands[0].tag = static_cast<dl::CommandTag>(42);
    expectError(decodeDisplayList(mustOk(encodeDisplayList(d))), ErrorCode::kInvalidArgument,
                "tag out of range: 42");
    d = simpleData();
    d.verbs[0] = static_cast<dl::Verb>(9);
    expectError(decodeDisplayList(mustOk(encodeDisplayList(d))), ErrorCode::kInvalidArgument,
                "verb 0 out of range: 9");
    d = simpleData();
    d.paints[0].blend = static_cast<dl::BlendMode>(200);
    expectError(decodeDisplayList(mustOk(encodeDisplayList(d))), ErrorCode::kInvalidArgument,
                "blend mode out of range");
    d = simpleData();
    d.points[0].x = std::numeric_limits<float>::quiet_NaN();
    expectError(decodeDisplayList(mustOk(encodeDisplayList(d))), ErrorCode::kInvalidArgument,
                "point 0 is not finite");
}

TEST(DisplayListCodec, MissingPartsOfAJobAreProtocolErrors) {
    // A DisplayList payload is not a SubmitJob: its root has no params.
    const auto listPayload = mustOk(encodeDisplayList(mustValidate(simpleData())));
    const auto job = decodeSubmitJob(listPayload);
    ASSERT_FALSE(job.isOk());
}

} // namespace
} // namespace tessera::wire
