#include "wire_test_util.h"

namespace tessera::wire {
namespace {

using dl::testing::mustValidate;
using testing::expectError;
using testing::mustOk;

/// A list with one RGB image of `w`×`h` and one ICC profile of `profileBytes` bytes.
dl::DisplayList listWithResources(uint32_t w = 16, uint32_t h = 16, size_t profileBytes = 300) {
    dl::DisplayListBuilder b({0, 0, 100, 100});
    dl::Image image{
        w, h, dl::kDeviceRGB, false, false, false, testing::patternBytes(size_t(w) * h * 3, 1)};
    b.drawImage(b.addImage(std::move(image)), b.addTransform(dl::Affine::scale(50, 50)));
    const uint32_t profile = b.addIccProfile({3, testing::patternBytes(profileBytes, 2)});
    const uint32_t space =
        b.addColorSpace({dl::ColorSpaceKind::kICC, 3, {}, dl::kDeviceRGB, dl::kNone, profile});
    const float color[] = {0.5f, 0.5f, 0.5f};
    b.fillPath(b.addPath(dl::PathBuilder().rect(0, 0, 10, 10)), 0, dl::FillRule::kNonZero,
               b.addSolidPaint(space, color));
    return mustOk(b.build());
}

struct Uploaded {
    LruResourceStore store{1u << 20};
    std::vector<ResourceRef> refs;
};

/// Uploads the list's image pixels and profile bytes through UploadResource payloads, as a
/// server would receive them, and returns the references a client would then send.
void upload(const dl::DisplayList& list, Uploaded& u) {
    const std::vector<uint8_t>& pixels = list.data().images[0].pixels;
    const std::vector<uint8_t>& profile = list.data().iccProfiles[0].bytes;
    for (const auto& [kind, bytes] :
         {std::pair{ResourceKind::kImage, pixels}, std::pair{ResourceKind::kIccProfile, profile}}) {
        const auto payload = mustOk(encode(UploadResource{kind, bytes}));
        UploadResource received = mustOk(decodeUploadResource(payload));
        const Sha256Digest hash = mustOk(u.store.insert(received.kind, std::move(received.bytes)));
        EXPECT_EQ(hash, sha256(bytes)); // the client can compute the same name itself
        u.refs.push_back({kind, 0, hash});
    }
}

TEST(SubmitJob, ResourcesReferencedByHashAreResolvedFromTheStore) {
    const dl::DisplayList list = listWithResources(64, 64, 5000);
    Uploaded u;
    upload(list, u);
    const SubmitJob job{{}, list, u.refs};
    const auto payload = mustOk(encode(job));
    const auto inlinePayload = mustOk(encode(SubmitJob{{}, list, {}}));
    EXPECT_LT(payload.size() + size_t{64 * 64 * 3 + 5000 - 200},
              inlinePayload.size()); // bytes left out
    const SubmitJob decoded = mustOk(decodeSubmitJob(payload, {}, &u.store));
    testing::expectSameList(decoded.displayList, list);
    EXPECT_EQ(decoded.resources, u.refs);
}

TEST(SubmitJob, UnresolvableReferencesFail) {
    const dl::DisplayList list = listWithResources();
    Uploaded u;
    upload(list, u);
    const auto payload = mustOk(encode(SubmitJob{{}, list, u.refs}));
    expectError(decodeSubmitJob(payload), ErrorCode::kNotFound,
                "resources[0] (image 0): no resource store");
    LruResourceStore empty(1000);
    expectError(decodeSubmitJob(payload, {}, &empty), ErrorCode::kNotFound,
                "resources[0] (image 0): resource " + toHex(u.refs[0].hash) + " is not stored");
    // Referencing the profile's hash as the image's pixels: wrong kind.
    std::vector<ResourceRef> swapped = u.refs;
    swapped[0].hash = u.refs[1].hash;
    expectError(decodeSubmitJob(mustOk(encode(SubmitJob{{}, list, swapped})), {}, &u.store),
                ErrorCode::kInvalidArgument, "the hash names a stored ICC profile");
}

TEST(SubmitJob, ResolvedBytesMustFitTheImage) {
    const dl::DisplayList list = listWithResources();
    Uploaded u;
    const Sha256Digest other =
        mustOk(u.store.insert(ResourceKind::kImage, testing::patternBytes(10)));
    const auto payload = mustOk(encode(SubmitJob{{}, list, {{ResourceKind::kImage, 0, other}}}));
    expectError(decodeSubmitJob(payload, {}, &u.store), ErrorCode::kInvalidArgument, "image 0");
}

TEST(SubmitJob, EncoderChecksReferences) {
    const dl::DisplayList list = listWithResources();
    const Sha256Digest h{};
    expectError(encode(SubmitJob{{}, list, {{ResourceKind::kImage, 1, h}}}),
                ErrorCode::kInvalidArgument, "resources[0]: image 1 out of range");
    expectError(
        encode(SubmitJob{
            {}, list, {{ResourceKind::kIccProfile, 0, h}, {ResourceKind::kIccProfile, 0, h}}}),
        ErrorCode::kInvalidArgument, "resources[1]: ICC profile 0 is referenced twice");
    expectError(encode(SubmitJob{{}, list, {{static_cast<ResourceKind>(5), 0, h}}}),
                ErrorCode::kInvalidArgument, "unknown resource kind");
}

TEST(SubmitJob, ResolutionLimitsAtLimitPlusOne) {
    const dl::DisplayList list = listWithResources(16, 16, 300);
    Uploaded u;
    upload(list, u);
    const auto payload = mustOk(encode(SubmitJob{{}, list, u.refs}));
    DecodeLimits limits;
    limits.maxResolvedBytes = 16 * 16 * 3 + 300;
    EXPECT_TRUE(decodeSubmitJob(payload, limits, &u.store).isOk());
    limits.maxResolvedBytes -= 1;
    expectError(decodeSubmitJob(payload, limits, &u.store), ErrorCode::kLimitExceeded,
                "maxResolvedBytes (1067) exceeded: 1068 bytes resolved by hash");
    limits = {};
    limits.maxIccProfileBytes = 299;
    expectError(decodeSubmitJob(payload, limits, &u.store), ErrorCode::kLimitExceeded,
                "maxIccProfileBytes (299) exceeded: 300 profile bytes");
    limits = {};
    limits.displayList.maxImageBytes = 16 * 16 * 3 - 1;
    expectError(decodeSubmitJob(payload, limits, &u.store), ErrorCode::kLimitExceeded,
                "maxImageBytes (767) exceeded: 768 image bytes in total");
}

TEST(SubmitJob, JobParametersAreValidatedAtDecode) {
    JobParams p;
    p.tileSize = 5;
    const auto payload = mustOk(encode(SubmitJob{p, mustValidate(dl::testing::simpleData()), {}}));
    expectError(decodeSubmitJob(payload), ErrorCode::kInvalidArgument,
                "job parameters: tile size 5");
    p = {};
    p.colorMode = ColorMode::kNChannel;
    p.spots = {"a", std::string(kMaxNameBytes + 1, 's')};
    expectError(
        decodeSubmitJob(mustOk(encode(SubmitJob{p, mustValidate(dl::testing::simpleData()), {}}))),
        ErrorCode::kLimitExceeded, "job parameters: spots[1]: kMaxNameBytes (256) exceeded");
    DecodeLimits limits;
    limits.job.maxSpots = 1;
    p.spots = {"a", "b"};
    expectError(
        decodeSubmitJob(mustOk(encode(SubmitJob{p, mustValidate(dl::testing::simpleData()), {}})),
                        limits),
        ErrorCode::kLimitExceeded, "maxSpots (1) exceeded: 2 spots");
}

} // namespace
} // namespace tessera::wire
