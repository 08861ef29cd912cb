// Hostile input: random bytes, bit flips and truncations of valid payloads reach every decoder
// and the frame reader. Each must return a value or an error, and never crash (the asan preset
// and the fuzzer in tests/fuzz make "never" stronger).
#include "tessera/wire/tile.h"
#include "wire_test_util.h"

#include <random>

namespace tessera::wire {
namespace {

/// Runs every decoder over `bytes`. A decoded SubmitJob or DisplayList is valid by type.
void decodeEverything(std::span<const uint8_t> bytes, LruResourceStore& store) {
    (void)decodeHello(bytes);
    (void)decodeWelcome(bytes);
    (void)decodeProgress(bytes);
    (void)decodeJobDone(bytes);
    (void)decodeError(bytes);
    (void)decodeBusy(bytes);
    (void)decodeCancel(bytes);
    (void)decodeUploadResource(bytes);
    (void)decodeUploadAck(bytes);
    (void)decodePing(bytes);
    (void)decodePong(bytes);
    (void)decodeDrain(bytes);
    (void)decodeTile(bytes);
    auto job = decodeSubmitJob(bytes, {}, &store);
    if (job.isOk()) {
        EXPECT_LE(job->displayList.commands().size(), dl::Limits{}.maxCommands);
    }
    auto list = decodeDisplayList(bytes);
    if (!list.isOk()) {
        EXPECT_NE(list.status().code(), ErrorCode::kOk);
    }
}

TEST(Garbage, RandomBytesAreErrorsNotCrashes) {
    std::mt19937 rng(1234);
    LruResourceStore store(1 << 16);
    for (int i = 0; i < 3000; ++i) {
        std::vector<uint8_t> bytes(std::uniform_int_distribution<size_t>(0, 600)(rng));
        for (uint8_t& b : bytes)
            b = static_cast<uint8_t>(rng());
        decodeEverything(bytes, store);
        FrameReader reader;
        reader.append(bytes);
        for (int k = 0; k < 4; ++k) {
            auto next = reader.next();
            if (!next.isOk() || !next->has_value()) break;
        }
    }
}

TEST(Garbage, RandomBytesBehindAValidHeaderAreErrors) {
    std::mt19937 rng(99);
    LruResourceStore store(1 << 16);
    for (uint16_t type = kFirstMessageType; type <= kLastMessageType; ++type) {
        for (int i = 0; i < 100; ++i) {
            std::vector<uint8_t> payload(std::uniform_int_distribution<size_t>(0, 300)(rng));
            for (uint8_t& b : payload)
                b = static_cast<uint8_t>(rng());
            const auto frame =
                testing::mustOk(encodeFrame(static_cast<MessageType>(type), 1, payload));
            FrameReader reader;
            reader.append(frame);
            auto next = reader.next();
            ASSERT_TRUE(next.isOk() && next->has_value());
            decodeEverything((*next)->payload, store);
        }
    }
}

TEST(Garbage, EveryTruncationAndByteFlipOfAValidJobIsHandled) {
    const dl::DisplayList list = dl::testing::mustValidate(dl::testing::everythingData());
    const auto payload = testing::mustOk(encode(SubmitJob{testing::unusualParams(), list, {}}));
    LruResourceStore store(1 << 16);
    size_t decodedOk = 0;
    for (size_t n = 0; n < payload.size(); ++n) {
        const auto truncated = decodeSubmitJob(std::span(payload).first(n), {}, &store);
        // Only the buffer's trailing alignment padding can go without breaking it.
        if (truncated.isOk()) {
            EXPECT_GT(n + 8, payload.size()) << n;
        }
    }
    std::mt19937 rng(5);
    for (size_t i = 0; i < payload.size(); ++i) {
        auto copy = payload;
        copy[i] ^= static_cast<uint8_t>(1u << (rng() % 8));
        auto job = decodeSubmitJob(copy, {}, &store);
        decodedOk += job.isOk();
        auto unaligned = std::vector<uint8_t>(copy.size() + 1);
        std::copy(copy.begin(), copy.end(), unaligned.begin() + 1);
        auto again = decodeSubmitJob(std::span(unaligned).subspan(1), {}, &store);
        EXPECT_EQ(job.isOk(), again.isOk()) << "alignment changed the answer at byte " << i;
    }
    // Most flips land in floats and indices, which still decode (validly) or fail validation.
    EXPECT_GT(decodedOk, 0u);
}

} // namespace
} // namespace tessera::wire
