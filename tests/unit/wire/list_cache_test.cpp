// wire::DisplayListCache and the two forms of SubmitJob: version 1 carries the list as a table
// of the job's buffer, version 2 as a buffer of its own (display_list_bytes), which decoders
// keep decoded by its bytes and resource references. Also wire::fastHash.
#include "messages_generated.h"
#include "tessera/wire/list_cache.h"
#include "wire_test_util.h"

#include <atomic>
#include <set>
#include <thread>

namespace tessera::wire {
namespace {

using dl::testing::mustValidate;
using testing::expectError;
using testing::mustOk;

/// simpleData() with its red replaced by `red`: lists of the same shape and encoded size.
dl::DisplayList coloredList(float red) {
    dl::DisplayListData d = dl::testing::simpleData();
    d.floats.at(d.paints.at(0).firstComponent) = red;
    return mustValidate(std::move(d));
}

/// A list with one 8×8 RGB image whose pixels are patternBytes(192, salt).
dl::DisplayList imageList(uint8_t salt) {
    dl::DisplayListBuilder b({0, 0, 100, 100});
    dl::Image image{
        8, 8, dl::kDeviceRGB, false, false, false, testing::patternBytes(8 * 8 * 3, salt)};
    b.drawImage(b.addImage(std::move(image)), b.addTransform(dl::Affine::scale(50, 50)));
    return mustOk(b.build());
}

std::vector<uint8_t> payloadOf(const dl::DisplayList& list, uint16_t version = 2,
                               const JobParams& params = {},
                               const std::vector<ResourceRef>& refs = {}) {
    return mustOk(encode(SubmitJob{params, list, refs}, version));
}

/// The display_list_bytes of a SubmitJob payload (empty when it has none).
std::vector<uint8_t> listBytesOf(const std::vector<uint8_t>& payload) {
    const auto* root = flatbuffers::GetRoot<fb::SubmitJob>(payload.data());
    if (root->display_list_bytes() == nullptr) return {};
    return {root->display_list_bytes()->begin(), root->display_list_bytes()->end()};
}

/// A SubmitJob payload with default params and `listBytes` as display_list_bytes; with
/// `alsoTable`, an (empty) display_list table as well.
std::vector<uint8_t> jobWithListBytes(std::span<const uint8_t> listBytes, bool alsoTable = false) {
    flatbuffers::FlatBufferBuilder b;
    b.ForceVectorAlignment(listBytes.size(), 1, 8);
    const auto bytes = b.CreateVector(listBytes.data(), listBytes.size());
    const auto table = alsoTable ? fb::DisplayListBuilder(b).Finish() : 0;
    const auto params = fb::CreateJobParams(b);
    b.Finish(fb::CreateSubmitJob(b, params, table, 0, bytes));
    return {b.GetBufferPointer(), b.GetBufferPointer() + b.GetSize()};
}

void expectStats(const DisplayListCache& cache, uint64_t hits, uint64_t misses, uint32_t entries,
                 uint64_t evictions = 0) {
    const DisplayListCache::Stats s = cache.stats();
    EXPECT_EQ(s.hits, hits);
    EXPECT_EQ(s.misses, misses);
    EXPECT_EQ(s.entries, entries);
    EXPECT_EQ(s.evictions, evictions);
}

/// What one decoded `list` costs in a cache (its bytes, its memory, no references).
uint64_t costOf(const dl::DisplayList& list) {
    DisplayListCache cache({});
    (void)mustOk(decodeSubmitJob(payloadOf(list), {}, nullptr, &cache));
    EXPECT_EQ(cache.stats().entries, 1u);
    return cache.stats().bytes;
}

TEST(ListCache, VersionOneAndTwoPayloadsDecodeToTheSameList) {
    const dl::DisplayList list = testing::randomDrawableList(7);
    JobParams params = testing::unusualParams();
    const auto v1 = payloadOf(list, 1, params);
    const auto v2 = payloadOf(list, 2, params);
    EXPECT_NE(v1, v2);

    const auto* r1 = flatbuffers::GetRoot<fb::SubmitJob>(v1.data());
    EXPECT_NE(r1->display_list(), nullptr);
    EXPECT_EQ(r1->display_list_bytes(), nullptr);
    const auto* r2 = flatbuffers::GetRoot<fb::SubmitJob>(v2.data());
    EXPECT_EQ(r2->display_list(), nullptr);
    ASSERT_NE(r2->display_list_bytes(), nullptr);
    // 8-byte aligned in the job's buffer, so the list's buffer can be read in place.
    EXPECT_EQ((r2->display_list_bytes()->data() - v2.data()) % 8, 0);
    // The bytes are a DisplayList buffer of their own.
    const std::vector<uint8_t> listBytes = listBytesOf(v2);
    testing::expectSameList(mustOk(decodeDisplayList(listBytes)), list);
    EXPECT_EQ(listBytes, mustOk(encodeDisplayList(list)));

    const SubmitJob a = mustOk(decodeSubmitJob(v1));
    const SubmitJob b = mustOk(decodeSubmitJob(v2));
    testing::expectSameList(a.displayList, list);
    testing::expectSameList(b.displayList, list);
    testing::expectSameList(a.displayList, b.displayList);
    testing::expectSameParams(a.params, params);
    testing::expectSameParams(b.params, params);
    // The default version is the newest, the bytes form.
    EXPECT_EQ(payloadOf(list, kMaxProtocolVersion, params), v2);
    EXPECT_EQ(mustOk(encode(SubmitJob{params, list, {}})), v2);
}

TEST(ListCache, TheSameBytesDecodeToTheSameObject) {
    DisplayListCache cache({});
    const dl::DisplayList list = coloredList(1);
    const auto payload = payloadOf(list);
    const SubmitJob a = mustOk(decodeSubmitJob(payload, {}, nullptr, &cache));
    expectStats(cache, 0, 1, 1);
    const SubmitJob b = mustOk(decodeSubmitJob(payload, {}, nullptr, &cache));
    expectStats(cache, 1, 1, 1);
    EXPECT_EQ(&a.displayList.data(), &b.displayList.data());
    EXPECT_NE(&a.displayList.data(), &list.data()); // decoded, not the encoder's
    testing::expectSameList(b.displayList, list);
    EXPECT_EQ(cache.stats().bytes, listBytesOf(payload).size() + a.displayList.memoryBytes());
    EXPECT_TRUE(cache.find(listBytesOf(payload), {}).has_value());
    expectStats(cache, 2, 1, 1);
}

TEST(ListCache, ADecodedJobSaysWhetherTheCacheKeepsItsList) {
    const dl::DisplayList list = coloredList(0.25f);
    DisplayListCache cache({});
    EXPECT_TRUE(mustOk(decodeSubmitJob(payloadOf(list), {}, nullptr, &cache)).listKept);
    EXPECT_TRUE(mustOk(decodeSubmitJob(payloadOf(list), {}, nullptr, &cache)).listKept); // a hit
    EXPECT_FALSE(mustOk(decodeSubmitJob(payloadOf(list, 1), {}, nullptr, &cache)).listKept);
    EXPECT_FALSE(mustOk(decodeSubmitJob(payloadOf(list))).listKept); // no cache
    DisplayListCache tiny({costOf(list) - 1});
    EXPECT_FALSE(mustOk(decodeSubmitJob(payloadOf(list), {}, nullptr, &tiny)).listKept);
    EXPECT_EQ(tiny.stats().entries, 0u);
}

TEST(ListCache, OtherJobParametersWithTheSameListHit) {
    DisplayListCache cache({});
    const dl::DisplayList list = coloredList(1);
    const SubmitJob a = mustOk(decodeSubmitJob(payloadOf(list), {}, nullptr, &cache));
    JobParams p;
    p.width = 50;
    p.height = 50;
    p.region = {10, 10, 20, 20};
    p.idempotencyKey = "another";
    const SubmitJob b = mustOk(decodeSubmitJob(payloadOf(list, 2, p), {}, nullptr, &cache));
    expectStats(cache, 1, 1, 1);
    EXPECT_EQ(&a.displayList.data(), &b.displayList.data());
    testing::expectSameParams(b.params, p); // the job's own parameters, not the first's
    EXPECT_EQ(b.params.idempotencyKey, "another");
}

TEST(ListCache, AnotherListMisses) {
    DisplayListCache cache({});
    const SubmitJob a = mustOk(decodeSubmitJob(payloadOf(coloredList(1)), {}, nullptr, &cache));
    const SubmitJob b = mustOk(decodeSubmitJob(payloadOf(coloredList(0.5f)), {}, nullptr, &cache));
    expectStats(cache, 0, 2, 2);
    EXPECT_NE(&a.displayList.data(), &b.displayList.data());
    testing::expectSameList(b.displayList, coloredList(0.5f));
}

TEST(ListCache, TheSameBytesWithOtherReferencesMiss) {
    // Two lists that differ only in their image's pixels: sent by reference, their list bytes
    // are the same and only the references tell them apart.
    const dl::DisplayList one = imageList(1), two = imageList(2);
    LruResourceStore store(1u << 20);
    const Sha256Digest h1 = mustOk(store.insert(ResourceKind::kImage, one.data().images[0].pixels));
    const Sha256Digest h2 = mustOk(store.insert(ResourceKind::kImage, two.data().images[0].pixels));
    ASSERT_NE(h1, h2);
    const std::vector<ResourceRef> refs1 = {{ResourceKind::kImage, 0, h1}},
                                   refs2 = {{ResourceKind::kImage, 0, h2}};
    const auto p1 = payloadOf(one, 2, {}, refs1), p2 = payloadOf(two, 2, {}, refs2);
    ASSERT_FALSE(listBytesOf(p1).empty());
    ASSERT_EQ(listBytesOf(p1), listBytesOf(p2));

    DisplayListCache cache({});
    const SubmitJob a = mustOk(decodeSubmitJob(p1, {}, &store, &cache));
    const SubmitJob b = mustOk(decodeSubmitJob(p2, {}, &store, &cache));
    expectStats(cache, 0, 2, 2);
    EXPECT_NE(&a.displayList.data(), &b.displayList.data());
    EXPECT_EQ(a.displayList.data().images[0].pixels, one.data().images[0].pixels);
    EXPECT_EQ(b.displayList.data().images[0].pixels, two.data().images[0].pixels);
    EXPECT_EQ(b.resources, refs2);
    // Each hits its own entry.
    const SubmitJob a2 = mustOk(decodeSubmitJob(p1, {}, &store, &cache));
    const SubmitJob b2 = mustOk(decodeSubmitJob(p2, {}, &store, &cache));
    expectStats(cache, 2, 2, 2);
    EXPECT_EQ(&a2.displayList.data(), &a.displayList.data());
    EXPECT_EQ(&b2.displayList.data(), &b.displayList.data());
    EXPECT_EQ(b2.displayList.data().images[0].pixels, two.data().images[0].pixels);
    // The references are part of the cost.
    const uint64_t listBytes = listBytesOf(p1).size();
    EXPECT_EQ(cache.stats().bytes, 2 * listBytes + a.displayList.memoryBytes() +
                                       b.displayList.memoryBytes() + 2 * sizeof(ResourceRef));
    // The same bytes without any reference: the inline pixels are missing, refused, not kept.
    expectError(decodeSubmitJob(jobWithListBytes(listBytesOf(p1)), {}, &store, &cache),
                ErrorCode::kInvalidArgument, "image 0");
    expectStats(cache, 2, 3, 2);
}

TEST(ListCache, VersionOnePayloadsDoNotTouchTheCache) {
    DisplayListCache cache({});
    const auto v1 = payloadOf(coloredList(1), 1);
    const SubmitJob a = mustOk(decodeSubmitJob(v1, {}, nullptr, &cache));
    const SubmitJob b = mustOk(decodeSubmitJob(v1, {}, nullptr, &cache));
    expectStats(cache, 0, 0, 0);
    EXPECT_EQ(cache.stats().bytes, 0u);
    EXPECT_NE(&a.displayList.data(), &b.displayList.data());
    // A v2 payload of the same list after them misses: v1 kept nothing.
    (void)mustOk(decodeSubmitJob(payloadOf(coloredList(1), 2), {}, nullptr, &cache));
    expectStats(cache, 0, 1, 1);
}

TEST(ListCache, BothFormsOrNeitherIsAProtocolError) {
    DisplayListCache cache({});
    const std::vector<uint8_t> listBytes = listBytesOf(payloadOf(coloredList(1)));
    expectError(
        decodeSubmitJob(jobWithListBytes(listBytes, /*alsoTable=*/true), {}, nullptr, &cache),
        ErrorCode::kProtocol, "SubmitJob with both display_list and display_list_bytes");

    flatbuffers::FlatBufferBuilder b;
    const auto params = fb::CreateJobParams(b);
    b.Finish(fb::CreateSubmitJob(b, params));
    const std::vector<uint8_t> neither(b.GetBufferPointer(), b.GetBufferPointer() + b.GetSize());
    expectError(decodeSubmitJob(neither, {}, nullptr, &cache), ErrorCode::kProtocol,
                "SubmitJob without a display list");
    // Neither was looked up.
    expectStats(cache, 0, 0, 0);
    // An empty bytes vector is a form (and not a DisplayList buffer).
    const auto empty = decodeSubmitJob(jobWithListBytes({}), {}, nullptr, &cache);
    ASSERT_FALSE(empty.isOk());
    EXPECT_EQ(empty.status().code(), ErrorCode::kProtocol) << empty.status().toString();
    EXPECT_EQ(cache.stats().entries, 0u);
}

TEST(ListCache, GarbageListBytesAreRefusedAndNotKept) {
    DisplayListCache cache({});
    std::vector<uint8_t> garbage = testing::patternBytes(200, 9);
    const auto refused = decodeSubmitJob(jobWithListBytes(garbage), {}, nullptr, &cache);
    ASSERT_FALSE(refused.isOk());
    EXPECT_EQ(refused.status().code(), ErrorCode::kProtocol) << refused.status().toString();
    EXPECT_NE(refused.status().message().find("display_list_bytes"), std::string::npos)
        << refused.status().toString();
    expectStats(cache, 0, 1, 0);
    // Refused again: it was looked up, not kept.
    EXPECT_FALSE(decodeSubmitJob(jobWithListBytes(garbage), {}, nullptr, &cache).isOk());
    expectStats(cache, 0, 2, 0);

    // A truncated list buffer.
    const std::vector<uint8_t> listBytes = listBytesOf(payloadOf(coloredList(1)));
    const std::span<const uint8_t> half(listBytes.data(), listBytes.size() / 2);
    const auto truncated = decodeSubmitJob(jobWithListBytes(half), {}, nullptr, &cache);
    ASSERT_FALSE(truncated.isOk());
    EXPECT_EQ(cache.stats().entries, 0u);

    // Every byte flipped in turn: an error or a valid list, and only valid lists are kept
    // (each flip gives other bytes, so each valid one is an entry of its own).
    uint32_t ok = 0;
    for (size_t i = 0; i < listBytes.size(); ++i) {
        std::vector<uint8_t> flipped = listBytes;
        flipped[i] ^= 0xA5;
        const auto decoded = decodeSubmitJob(jobWithListBytes(flipped), {}, nullptr, &cache);
        if (decoded.isOk()) ++ok;
    }
    EXPECT_LT(ok, listBytes.size()); // most flips break the buffer
    EXPECT_EQ(cache.stats().entries, ok);
    EXPECT_EQ(cache.stats().misses, 3 + listBytes.size());
    EXPECT_EQ(cache.stats().hits, 0u);
}

TEST(ListCache, ListsThatFailValidationAreNotKept) {
    DisplayListCache cache({});
    dl::DisplayListData d = dl::testing::simpleData();
    d.commands.at(0).path = 5;
    const std::vector<uint8_t> invalid = mustOk(encodeDisplayList(d));
    for (int i = 0; i < 2; ++i) {
        const auto decoded = decodeSubmitJob(jobWithListBytes(invalid), {}, nullptr, &cache);
        ASSERT_FALSE(decoded.isOk());
        EXPECT_EQ(decoded.status().code(), ErrorCode::kInvalidArgument)
            << decoded.status().toString();
        EXPECT_NE(decoded.status().message().find("command 0"), std::string::npos)
            << decoded.status().toString();
    }
    expectStats(cache, 0, 2, 0);
    EXPECT_EQ(cache.stats().bytes, 0u);
    // A list refused by a decode limit is not kept either.
    DecodeLimits limits;
    limits.displayList.maxCommands = 0;
    const auto payload = payloadOf(coloredList(1));
    expectError(decodeSubmitJob(payload, limits, nullptr, &cache), ErrorCode::kLimitExceeded,
                "maxCommands (0)");
    expectStats(cache, 0, 3, 0);
}

TEST(ListCache, ZeroBudgetKeepsNothing) {
    for (const DisplayListCacheConfig config :
         {DisplayListCacheConfig{0, 1024}, DisplayListCacheConfig{1ull << 20, 0}}) {
        DisplayListCache cache(config);
        const auto payload = payloadOf(coloredList(1));
        const SubmitJob a = mustOk(decodeSubmitJob(payload, {}, nullptr, &cache));
        const SubmitJob b = mustOk(decodeSubmitJob(payload, {}, nullptr, &cache));
        EXPECT_NE(&a.displayList.data(), &b.displayList.data());
        testing::expectSameList(b.displayList, coloredList(1));
        EXPECT_EQ(cache.stats().entries, 0u);
        EXPECT_EQ(cache.stats().hits, 0u);
        EXPECT_EQ(cache.stats().bytes, 0u);
    }
}

TEST(ListCache, AListOverTheBudgetIsNotKept) {
    const dl::DisplayList list = coloredList(1);
    const uint64_t cost = costOf(list);
    EXPECT_EQ(cost, listBytesOf(payloadOf(list)).size() +
                        mustOk(decodeSubmitJob(payloadOf(list))).displayList.memoryBytes());
    const auto payload = payloadOf(list);
    {
        DisplayListCache cache({cost - 1, 1024});
        const SubmitJob a = mustOk(decodeSubmitJob(payload, {}, nullptr, &cache));
        const SubmitJob b = mustOk(decodeSubmitJob(payload, {}, nullptr, &cache));
        EXPECT_NE(&a.displayList.data(), &b.displayList.data());
        expectStats(cache, 0, 2, 0);
        EXPECT_EQ(cache.stats().bytes, 0u);
    }
    {
        DisplayListCache cache({cost, 1024}); // exactly at the budget: kept
        const SubmitJob a = mustOk(decodeSubmitJob(payload, {}, nullptr, &cache));
        const SubmitJob b = mustOk(decodeSubmitJob(payload, {}, nullptr, &cache));
        EXPECT_EQ(&a.displayList.data(), &b.displayList.data());
        expectStats(cache, 1, 1, 1);
        EXPECT_EQ(cache.stats().bytes, cost);
    }
}

/// Decodes `payload` through `cache`; true when it was a hit (the hit count went up).
bool decodeHits(DisplayListCache& cache, const std::vector<uint8_t>& payload) {
    const uint64_t before = cache.stats().hits;
    (void)mustOk(decodeSubmitJob(payload, {}, nullptr, &cache));
    return cache.stats().hits == before + 1;
}

TEST(ListCache, MaxEntriesEvictsTheLeastRecentlyUsed) {
    DisplayListCache cache({1ull << 20, 2});
    const auto p1 = payloadOf(coloredList(0.1f)), p2 = payloadOf(coloredList(0.2f)),
               p3 = payloadOf(coloredList(0.3f));
    EXPECT_FALSE(decodeHits(cache, p1));
    EXPECT_FALSE(decodeHits(cache, p2));
    EXPECT_TRUE(decodeHits(cache, p1));  // 1 is now the most recently used
    EXPECT_FALSE(decodeHits(cache, p3)); // evicts 2
    expectStats(cache, 1, 3, 2, 1);
    EXPECT_TRUE(decodeHits(cache, p1));
    EXPECT_TRUE(decodeHits(cache, p3));
    expectStats(cache, 3, 3, 2, 1);
    EXPECT_FALSE(decodeHits(cache, p2)); // back, evicting 1 (3 was used after it)
    expectStats(cache, 3, 4, 2, 2);
    EXPECT_TRUE(decodeHits(cache, p3));
    EXPECT_FALSE(decodeHits(cache, p1));
    expectStats(cache, 4, 5, 2, 3);
}

TEST(ListCache, TheByteBudgetEvictsTheLeastRecentlyUsed) {
    const uint64_t cost = costOf(coloredList(0.1f));
    ASSERT_EQ(costOf(coloredList(0.2f)), cost);
    ASSERT_EQ(costOf(coloredList(0.3f)), cost);
    DisplayListCache cache({2 * cost + cost / 2, 1024}); // room for two
    const auto p1 = payloadOf(coloredList(0.1f)), p2 = payloadOf(coloredList(0.2f)),
               p3 = payloadOf(coloredList(0.3f));
    EXPECT_FALSE(decodeHits(cache, p1));
    EXPECT_FALSE(decodeHits(cache, p2));
    EXPECT_EQ(cache.stats().bytes, 2 * cost);
    EXPECT_TRUE(decodeHits(cache, p1));
    EXPECT_FALSE(decodeHits(cache, p3)); // evicts 2
    expectStats(cache, 1, 3, 2, 1);
    EXPECT_EQ(cache.stats().bytes, 2 * cost);
    EXPECT_TRUE(decodeHits(cache, p1));
    EXPECT_TRUE(decodeHits(cache, p3));
    EXPECT_FALSE(decodeHits(cache, p2));
    expectStats(cache, 3, 4, 2, 2);
}

TEST(ListCache, FindAndInsertCompareBytesAndReferences) {
    DisplayListCache cache({});
    const dl::DisplayList list = coloredList(1);
    const std::vector<uint8_t> bytes = mustOk(encodeDisplayList(list));
    const std::vector<ResourceRef> refs = {{ResourceKind::kIccProfile, 3, Sha256Digest{}}};
    cache.insert(bytes, refs, list);
    EXPECT_EQ(cache.stats().bytes, bytes.size() + list.memoryBytes() + sizeof(ResourceRef));
    const auto found = cache.find(bytes, refs);
    ASSERT_TRUE(found.has_value());
    EXPECT_EQ(&found->data(), &list.data());
    EXPECT_FALSE(cache.find(bytes, {}).has_value());
    std::vector<ResourceRef> other = refs;
    other[0].index = 4;
    EXPECT_FALSE(cache.find(bytes, other).has_value());
    other = refs;
    other[0].hash[31] = 1;
    EXPECT_FALSE(cache.find(bytes, other).has_value());
    other = refs;
    other[0].kind = ResourceKind::kImage;
    EXPECT_FALSE(cache.find(bytes, other).has_value());
    std::vector<uint8_t> longer = bytes;
    longer.push_back(0);
    EXPECT_FALSE(cache.find(longer, refs).has_value());
    std::vector<uint8_t> changed = bytes;
    changed.back() ^= 1;
    EXPECT_FALSE(cache.find(changed, refs).has_value());
    const std::span<const uint8_t> shorter(bytes.data(), bytes.size() - 1);
    EXPECT_FALSE(cache.find(shorter, refs).has_value());
    expectStats(cache, 1, 7, 1);
    // Inserting the same again keeps one entry (the first).
    const dl::DisplayList again = coloredList(1);
    cache.insert(bytes, refs, again);
    EXPECT_EQ(cache.stats().entries, 1u);
    EXPECT_EQ(&cache.find(bytes, refs)->data(), &list.data());
}

TEST(FastHash, EverySingleByteChangeChangesTheHash) {
    std::set<uint64_t> seen;
    size_t hashes = 0;
    for (size_t n = 0; n <= 100; ++n) {
        const std::vector<uint8_t> bytes = testing::patternBytes(n, uint8_t(n));
        const uint64_t h = fastHash(bytes);
        EXPECT_EQ(fastHash(bytes), h) << n; // deterministic
        seen.insert(h);
        ++hashes;
        for (size_t i = 0; i < n; ++i) {
            for (const uint8_t delta : {uint8_t(0x01), uint8_t(0x80), uint8_t(0xFF)}) {
                std::vector<uint8_t> changed = bytes;
                changed[i] ^= delta;
                const uint64_t c = fastHash(changed);
                EXPECT_NE(c, h) << "length " << n << ", byte " << i << " ^ " << int(delta);
                seen.insert(c);
                ++hashes;
            }
        }
    }
    // Not just different from the original: all different from each other.
    EXPECT_EQ(seen.size(), hashes);
}

TEST(FastHash, LengthAndSeedChangeTheHash) {
    // Zeros of every length up to 100: the tail is zero-padded, so only the length tells them
    // apart.
    std::set<uint64_t> seen;
    for (size_t n = 0; n <= 100; ++n)
        seen.insert(fastHash(std::vector<uint8_t>(n, 0)));
    EXPECT_EQ(seen.size(), 101u);
    for (const size_t n : {size_t(0), size_t(1), size_t(31), size_t(32), size_t(33), size_t(100)}) {
        const std::vector<uint8_t> bytes = testing::patternBytes(n, 3);
        const uint64_t h0 = fastHash(bytes);
        EXPECT_EQ(fastHash(bytes, 0), h0) << n;
        EXPECT_NE(fastHash(bytes, 1), h0) << n;
        EXPECT_NE(fastHash(bytes, 1ull << 63), h0) << n;
        EXPECT_NE(fastHash(bytes, 1), fastHash(bytes, 2)) << n;
        EXPECT_EQ(fastHash(bytes, 12345), fastHash(bytes, 12345)) << n;
    }
}

TEST(ListCache, ConcurrentDecodesAreCorrect) {
    DisplayListCache cache({});
    constexpr int kLists = 3, kThreads = 4, kRounds = 30;
    std::vector<dl::DisplayList> lists;
    std::vector<std::vector<uint8_t>> payloads;
    std::vector<std::string> json;
    for (int i = 0; i < kLists; ++i) {
        lists.push_back(testing::randomDrawableList(100 + i));
        JobParams p;
        p.idempotencyKey = "list " + std::to_string(i);
        payloads.push_back(payloadOf(lists.back(), 2, p));
        json.push_back(dl::writeJson(lists.back()));
    }
    std::atomic<int> wrong = 0, failed = 0;
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t) {
        threads.emplace_back([&, t] {
            for (int r = 0; r < kRounds; ++r) {
                const int i = (t + r) % kLists;
                auto job = decodeSubmitJob(payloads[i], {}, nullptr, &cache);
                if (!job.isOk()) {
                    ++failed;
                    continue;
                }
                if (dl::writeJson(job->displayList) != json[i] ||
                    job->params.idempotencyKey != "list " + std::to_string(i))
                    ++wrong;
            }
        });
    }
    for (std::thread& t : threads)
        t.join();
    EXPECT_EQ(failed.load(), 0);
    EXPECT_EQ(wrong.load(), 0);
    const DisplayListCache::Stats s = cache.stats();
    EXPECT_EQ(s.hits + s.misses, uint64_t(kThreads * kRounds));
    EXPECT_GE(s.misses, uint64_t(kLists));
    EXPECT_EQ(s.entries, uint32_t(kLists));
    EXPECT_EQ(s.evictions, 0u);
    // Each kept list as decoded (memoryBytes() counts capacity: the builder's differs).
    uint64_t bytes = 0;
    for (int i = 0; i < kLists; ++i)
        bytes += listBytesOf(payloads[i]).size() +
                 mustOk(decodeSubmitJob(payloads[i])).displayList.memoryBytes();
    EXPECT_EQ(s.bytes, bytes);
}

TEST(ListCache, ConcurrentDecodesUnderEvictionAreCorrect) {
    // Room for one list of three: every thread keeps evicting the others' lists.
    DisplayListCache cache({1ull << 20, 1});
    constexpr int kLists = 3, kThreads = 4, kRounds = 30;
    std::vector<std::vector<uint8_t>> payloads;
    std::vector<std::string> json;
    for (int i = 0; i < kLists; ++i) {
        const dl::DisplayList list = coloredList(0.25f * float(i + 1));
        payloads.push_back(payloadOf(list));
        json.push_back(dl::writeJson(list));
    }
    std::atomic<int> wrong = 0;
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t) {
        threads.emplace_back([&, t] {
            for (int r = 0; r < kRounds; ++r) {
                const int i = (t * 7 + r) % kLists;
                auto job = decodeSubmitJob(payloads[i], {}, nullptr, &cache);
                if (!job.isOk() || dl::writeJson(job->displayList) != json[i]) ++wrong;
            }
        });
    }
    for (std::thread& t : threads)
        t.join();
    EXPECT_EQ(wrong.load(), 0);
    const DisplayListCache::Stats s = cache.stats();
    EXPECT_EQ(s.hits + s.misses, uint64_t(kThreads * kRounds));
    EXPECT_EQ(s.entries, 1u);
    EXPECT_GE(s.evictions, 1u);
}

} // namespace
} // namespace tessera::wire
