// PreparedCache: preparations shared across jobs of one list object and one backend, transform,
// tolerance, layout, output profile and display space; LRU within a byte budget and an entry
// count; one preparation for concurrent gets of a key; failures not kept. With a fake
// PreparedList whose size a test sets, and a prepare function that counts its calls.

#include "tessera/dl/json.h"
#include "tessera/server/prepared_cache.h"
#include "test_renderers.h"

#include <atomic>
#include <future>
#include <gtest/gtest.h>
#include <thread>

namespace tessera::server {
namespace {

using testing::kHangGuard;
using testing::sampleList;

class FakePrepared final : public render::PreparedList {
  public:
    FakePrepared(uint64_t bytes, render::BackendKind kind) : mBytes(bytes), mKind(kind) {}
    render::BackendKind kind() const override { return mKind; }
    uint64_t bytes() const override { return mBytes; }

  private:
    uint64_t mBytes;
    render::BackendKind mKind;
};

using PreparedPtr = std::shared_ptr<const render::PreparedList>;

/// A prepare function that counts its calls and makes FakePrepared lists of `bytes` bytes.
struct CountingPrepare {
    std::shared_ptr<std::atomic<int>> calls = std::make_shared<std::atomic<int>>(0);
    uint64_t bytes = 100;
    render::BackendKind kind = render::BackendKind::kCpu;

    PreparedCache::PrepareFn fn() const {
        return [calls = calls, bytes = bytes, kind = kind]() -> Result<PreparedPtr> {
            ++*calls;
            return PreparedPtr(std::make_shared<FakePrepared>(bytes, kind));
        };
    }
    int count() const { return calls->load(); }
};

render::RenderOptions baseOptions() {
    render::RenderOptions o;
    o.width = 100;
    o.height = 80;
    o.pageToDevice = dl::Affine::scale(1, 1);
    return o;
}

const render::PixelLayout kRgba{};

PreparedPtr mustGet(PreparedCache& cache, const dl::DisplayList& list,
                    const render::RenderOptions& options, const PreparedCache::PrepareFn& prepare,
                    const render::PixelLayout& layout = kRgba,
                    render::BackendKind backend = render::BackendKind::kCpu) {
    Result<PreparedPtr> got = cache.get(list, backend, options, layout, prepare);
    EXPECT_TRUE(got.isOk()) << got.status().toString();
    return got.isOk() ? *got : nullptr;
}

void expectStats(const PreparedCache& cache, uint64_t hits, uint64_t misses, uint32_t entries,
                 uint64_t evictions = 0) {
    const PreparedCache::Stats s = cache.stats();
    EXPECT_EQ(s.hits, hits);
    EXPECT_EQ(s.misses, misses);
    EXPECT_EQ(s.entries, entries);
    EXPECT_EQ(s.evictions, evictions);
}

TEST(PreparedCache, TheSameListAndOptionsHit) {
    PreparedCache cache({});
    const dl::DisplayList list = sampleList();
    CountingPrepare prepare;
    prepare.bytes = 1234;
    const PreparedPtr a = mustGet(cache, list, baseOptions(), prepare.fn());
    ASSERT_NE(a, nullptr);
    EXPECT_EQ(a->bytes(), 1234u);
    expectStats(cache, 0, 1, 1);
    EXPECT_EQ(cache.stats().bytes, 1234 + list.memoryBytes());
    // Options the preparation does not depend on may differ: size, region, threads, tiles.
    render::RenderOptions other = baseOptions();
    other.width = 7;
    other.region = {1, 2, 3, 4};
    other.threads = 3;
    other.tileSize = 64;
    other.antialias = false;
    const PreparedPtr b = mustGet(cache, list, other, prepare.fn());
    EXPECT_EQ(b, a);
    // Another handle of the same list object.
    const dl::DisplayList copy = list;
    const PreparedPtr c = mustGet(cache, copy, baseOptions(), prepare.fn());
    EXPECT_EQ(c, a);
    EXPECT_EQ(prepare.count(), 1);
    expectStats(cache, 2, 1, 1);
    EXPECT_EQ(cache.stats().bytes, 1234 + list.memoryBytes());
}

TEST(PreparedCache, EachPartOfTheKeyMisses) {
    PreparedCache cache({});
    const dl::DisplayList list = sampleList();
    CountingPrepare prepare;
    const PreparedPtr base = mustGet(cache, list, baseOptions(), prepare.fn());

    struct Variant {
        const char* name;
        const dl::DisplayList* list;
        render::RenderOptions options;
        render::PixelLayout layout;
        render::BackendKind backend;
    };
    Result<dl::DisplayList> validated = dl::validate(list.data()); // equal, not the same
    ASSERT_TRUE(validated.isOk()) << validated.status().toString();
    const dl::DisplayList equal = *validated;
    ASSERT_EQ(dl::writeJson(equal), dl::writeJson(list));
    render::PixelLayout nchannelA{render::PixelFormat::kNChannel8, {"A"}};
    render::PixelLayout nchannelB{render::PixelFormat::kNChannel8, {"B"}};
    render::PixelLayout nchannel16A{render::PixelFormat::kNChannel16, {"A"}};
    std::vector<Variant> variants;
    const auto add = [&](const char* name, auto change,
                         const render::PixelLayout& layout = render::PixelLayout{},
                         render::BackendKind backend = render::BackendKind::kCpu,
                         const dl::DisplayList* l = nullptr) {
        render::RenderOptions o = baseOptions();
        change(o);
        variants.push_back({name, l != nullptr ? l : &list, o, layout, backend});
    };
    const auto same = [](render::RenderOptions&) {};
    add("transform", [](render::RenderOptions& o) { o.pageToDevice = dl::Affine::scale(2, 2); });
    add("translation",
        [](render::RenderOptions& o) { o.pageToDevice = dl::Affine::translate(0, 0.5f); });
    add("tolerance", [](render::RenderOptions& o) { o.flatteningTolerance = 0.2f; });
    add("display space", [](render::RenderOptions& o) { o.displaySpace = "Display P3"; });
    add("profile", [](render::RenderOptions& o) {
        o.outputProfile = std::make_shared<std::vector<uint8_t>>(std::vector<uint8_t>{1, 2});
    });
    add("nchannel spots A", same, nchannelA);
    add("nchannel spots B", same, nchannelB);
    add("nchannel16 spots A", same, nchannel16A);
    add("gpu backend", same, {}, render::BackendKind::kGpu);
    add("null backend", same, {}, render::BackendKind::kNull);
    add("an equal list", same, {}, render::BackendKind::kCpu, &equal);

    std::vector<PreparedPtr> made = {base};
    for (const Variant& v : variants) {
        SCOPED_TRACE(v.name);
        const int before = prepare.count();
        const PreparedPtr p = mustGet(cache, *v.list, v.options, prepare.fn(), v.layout, v.backend);
        EXPECT_EQ(prepare.count(), before + 1);
        for (const PreparedPtr& m : made)
            EXPECT_NE(p, m);
        made.push_back(p);
        // ... and hits itself the next time.
        EXPECT_EQ(mustGet(cache, *v.list, v.options, prepare.fn(), v.layout, v.backend), p);
        EXPECT_EQ(prepare.count(), before + 1);
    }
    const uint32_t n = uint32_t(variants.size());
    expectStats(cache, n, n + 1, n + 1);
    // The first is still there.
    EXPECT_EQ(mustGet(cache, list, baseOptions(), prepare.fn()), base);
    EXPECT_EQ(prepare.count(), int(n + 1));
}

TEST(PreparedCache, OutputProfilesCompareByTheirBytes) {
    PreparedCache cache({});
    const dl::DisplayList list = sampleList();
    CountingPrepare prepare;
    render::RenderOptions o = baseOptions();
    o.outputProfile = std::make_shared<std::vector<uint8_t>>(std::vector<uint8_t>{1, 2, 3, 4});
    const PreparedPtr a = mustGet(cache, list, o, prepare.fn());
    // Another object, the same bytes: each job plans its own copy.
    render::RenderOptions copy = baseOptions();
    copy.outputProfile = std::make_shared<std::vector<uint8_t>>(std::vector<uint8_t>{1, 2, 3, 4});
    ASSERT_NE(copy.outputProfile, o.outputProfile);
    EXPECT_EQ(mustGet(cache, list, copy, prepare.fn()), a);
    EXPECT_EQ(prepare.count(), 1);
    // Other bytes, a prefix, or none: others.
    render::RenderOptions other = baseOptions();
    other.outputProfile = std::make_shared<std::vector<uint8_t>>(std::vector<uint8_t>{1, 2, 3, 5});
    const PreparedPtr b = mustGet(cache, list, other, prepare.fn());
    EXPECT_NE(b, a);
    other.outputProfile = std::make_shared<std::vector<uint8_t>>(std::vector<uint8_t>{1, 2, 3});
    const PreparedPtr c = mustGet(cache, list, other, prepare.fn());
    EXPECT_NE(c, a);
    EXPECT_NE(c, b);
    const PreparedPtr none = mustGet(cache, list, baseOptions(), prepare.fn());
    EXPECT_NE(none, a);
    EXPECT_EQ(prepare.count(), 4);
    // An empty profile is a profile, not none.
    other.outputProfile = std::make_shared<std::vector<uint8_t>>();
    const PreparedPtr empty = mustGet(cache, list, other, prepare.fn());
    EXPECT_NE(empty, none);
    EXPECT_EQ(prepare.count(), 5);
    EXPECT_EQ(mustGet(cache, list, baseOptions(), prepare.fn()), none);
    expectStats(cache, 2, 5, 5);
}

TEST(PreparedCache, ZeroBudgetPreparesEveryTime) {
    for (const PreparedCacheConfig config :
         {PreparedCacheConfig{0, 256}, PreparedCacheConfig{1ull << 30, 0}}) {
        PreparedCache cache(config);
        const dl::DisplayList list = sampleList();
        CountingPrepare prepare;
        const PreparedPtr a = mustGet(cache, list, baseOptions(), prepare.fn());
        const PreparedPtr b = mustGet(cache, list, baseOptions(), prepare.fn());
        ASSERT_NE(a, nullptr);
        ASSERT_NE(b, nullptr);
        EXPECT_NE(a, b);
        EXPECT_EQ(prepare.count(), 2);
        expectStats(cache, 0, 2, 0);
        EXPECT_EQ(cache.stats().bytes, 0u);
    }
}

TEST(PreparedCache, APreparationOverTheBudgetIsUsedButNotKept) {
    const dl::DisplayList list = sampleList();
    const uint64_t budget = 10'000 + list.memoryBytes();
    PreparedCache cache({budget, 256});
    CountingPrepare big;
    big.bytes = 10'001; // with the list, one byte over
    const PreparedPtr a = mustGet(cache, list, baseOptions(), big.fn());
    ASSERT_NE(a, nullptr);
    EXPECT_EQ(a->bytes(), 10'001u);
    expectStats(cache, 0, 1, 0);
    EXPECT_EQ(cache.stats().bytes, 0u);
    const PreparedPtr b = mustGet(cache, list, baseOptions(), big.fn());
    EXPECT_NE(b, a);
    EXPECT_EQ(big.count(), 2);
    expectStats(cache, 0, 2, 0);
    // Exactly at the budget: kept.
    CountingPrepare fits;
    fits.bytes = 10'000;
    const PreparedPtr c = mustGet(cache, list, baseOptions(), fits.fn());
    EXPECT_EQ(mustGet(cache, list, baseOptions(), fits.fn()), c);
    EXPECT_EQ(fits.count(), 1);
    expectStats(cache, 1, 3, 1);
    EXPECT_EQ(cache.stats().bytes, budget);
}

render::RenderOptions scaled(float s) {
    render::RenderOptions o = baseOptions();
    o.pageToDevice = dl::Affine::scale(s, s);
    return o;
}

TEST(PreparedCache, MaxEntriesEvictsTheLeastRecentlyUsed) {
    PreparedCache cache({1ull << 30, 2});
    const dl::DisplayList list = sampleList();
    CountingPrepare prepare;
    const PreparedPtr one = mustGet(cache, list, scaled(1), prepare.fn());
    const PreparedPtr two = mustGet(cache, list, scaled(2), prepare.fn());
    EXPECT_EQ(mustGet(cache, list, scaled(1), prepare.fn()), one);           // 1 most recently used
    const PreparedPtr three = mustGet(cache, list, scaled(3), prepare.fn()); // evicts 2
    expectStats(cache, 1, 3, 2, 1);
    EXPECT_EQ(cache.stats().bytes, 2 * (100 + list.memoryBytes()));
    EXPECT_EQ(prepare.count(), 3);
    EXPECT_EQ(mustGet(cache, list, scaled(1), prepare.fn()), one);
    EXPECT_EQ(mustGet(cache, list, scaled(3), prepare.fn()), three);
    EXPECT_EQ(prepare.count(), 3);
    const PreparedPtr twoAgain = mustGet(cache, list, scaled(2), prepare.fn()); // evicts 1
    EXPECT_NE(twoAgain, two);
    EXPECT_EQ(prepare.count(), 4);
    expectStats(cache, 3, 4, 2, 2);
    EXPECT_EQ(mustGet(cache, list, scaled(3), prepare.fn()), three);
    EXPECT_NE(mustGet(cache, list, scaled(1), prepare.fn()), one);
    EXPECT_EQ(prepare.count(), 5);
    expectStats(cache, 4, 5, 2, 3);
}

TEST(PreparedCache, TheByteBudgetEvictsTheLeastRecentlyUsedAndCountsTheLists) {
    const dl::DisplayList small = sampleList(100, 80);
    const dl::DisplayList other = sampleList(50, 50); // another list object: its own memory
    const uint64_t unit = 1000 + small.memoryBytes();
    ASSERT_EQ(other.memoryBytes(), small.memoryBytes()); // same arrays, other numbers
    PreparedCache cache({3 * unit, 256});
    CountingPrepare prepare;
    prepare.bytes = 1000;
    const PreparedPtr a = mustGet(cache, small, scaled(1), prepare.fn());
    const PreparedPtr b = mustGet(cache, other, scaled(1), prepare.fn());
    const PreparedPtr c = mustGet(cache, small, scaled(2), prepare.fn());
    expectStats(cache, 0, 3, 3);
    EXPECT_EQ(cache.stats().bytes, 3 * unit);
    EXPECT_EQ(mustGet(cache, small, scaled(1), prepare.fn()), a); // a used after b and c
    // One of twice the size needs two out: b, then c.
    CountingPrepare big;
    big.bytes = 2000 + small.memoryBytes();
    const PreparedPtr d = mustGet(cache, small, scaled(4), big.fn());
    expectStats(cache, 1, 4, 2, 2);
    EXPECT_EQ(cache.stats().bytes, unit + big.bytes + small.memoryBytes());
    EXPECT_EQ(mustGet(cache, small, scaled(1), prepare.fn()), a);
    EXPECT_EQ(mustGet(cache, small, scaled(4), big.fn()), d);
    EXPECT_EQ(prepare.count(), 3);
    EXPECT_EQ(big.count(), 1);
    EXPECT_NE(mustGet(cache, other, scaled(1), prepare.fn()), b); // evicted: prepared again
    EXPECT_EQ(prepare.count(), 4);
    // That one pushed out the least recently used (a, used before d).
    expectStats(cache, 3, 5, 2, 3);
    EXPECT_EQ(cache.stats().bytes, unit + big.bytes + small.memoryBytes());
    EXPECT_EQ(mustGet(cache, small, scaled(4), big.fn()), d);
    EXPECT_EQ(big.count(), 1);
    (void)c;
}

TEST(PreparedCache, APreparationThatThrowsLeavesNothingBehind) {
    PreparedCache cache({});
    const dl::DisplayList list = sampleList();
    const PreparedCache::PrepareFn throwing = []() -> Result<PreparedPtr> {
        throw std::bad_alloc();
    };
    EXPECT_THROW((void)cache.get(list, render::BackendKind::kCpu, baseOptions(), kRgba, throwing),
                 std::bad_alloc);
    expectStats(cache, 0, 1, 0);
    CountingPrepare prepare;
    const PreparedPtr a = mustGet(cache, list, baseOptions(), prepare.fn());
    EXPECT_EQ(mustGet(cache, list, baseOptions(), prepare.fn()), a);
    EXPECT_EQ(prepare.count(), 1);
    expectStats(cache, 1, 2, 1);
}

TEST(PreparedCache, AFailedPreparationIsNotKept) {
    PreparedCache cache({});
    const dl::DisplayList list = sampleList();
    int calls = 0;
    const PreparedCache::PrepareFn failing = [&]() -> Result<PreparedPtr> {
        ++calls;
        return Status(ErrorCode::kUnsupported, "cannot prepare this");
    };
    Result<PreparedPtr> got =
        cache.get(list, render::BackendKind::kCpu, baseOptions(), kRgba, failing);
    ASSERT_FALSE(got.isOk());
    EXPECT_EQ(got.status().code(), ErrorCode::kUnsupported);
    EXPECT_EQ(got.status().message(), "cannot prepare this");
    expectStats(cache, 0, 1, 0);
    EXPECT_EQ(cache.stats().bytes, 0u);
    got = cache.get(list, render::BackendKind::kCpu, baseOptions(), kRgba, failing);
    ASSERT_FALSE(got.isOk());
    EXPECT_EQ(calls, 2);
    expectStats(cache, 0, 2, 0);
    // Then one that works is kept.
    CountingPrepare prepare;
    const PreparedPtr a = mustGet(cache, list, baseOptions(), prepare.fn());
    EXPECT_EQ(mustGet(cache, list, baseOptions(), prepare.fn()), a);
    EXPECT_EQ(prepare.count(), 1);
    expectStats(cache, 1, 3, 1);
    EXPECT_EQ(cache.stats().bytes, 100 + list.memoryBytes());
}

TEST(PreparedCache, ANullPreparationIsKeptAsNull) {
    PreparedCache cache({});
    const dl::DisplayList list = sampleList();
    int calls = 0;
    const PreparedCache::PrepareFn nothing = [&]() -> Result<PreparedPtr> {
        ++calls;
        return PreparedPtr();
    };
    for (int i = 0; i < 3; ++i) {
        Result<PreparedPtr> got =
            cache.get(list, render::BackendKind::kNull, baseOptions(), kRgba, nothing);
        ASSERT_TRUE(got.isOk()) << got.status().toString();
        EXPECT_EQ(*got, nullptr);
    }
    EXPECT_EQ(calls, 1);
    expectStats(cache, 2, 1, 1);
    EXPECT_EQ(cache.stats().bytes, list.memoryBytes()); // the list it keeps alive
}

TEST(PreparedCache, ConcurrentGetsOfOneKeyPrepareOnce) {
    PreparedCache cache({});
    const dl::DisplayList list = sampleList();
    std::atomic<int> calls = 0;
    std::promise<void> entered, release;
    std::shared_future<void> released = release.get_future().share();
    const PreparedCache::PrepareFn blocking = [&]() -> Result<PreparedPtr> {
        if (++calls == 1) {
            entered.set_value();
            released.wait();
        }
        return PreparedPtr(std::make_shared<FakePrepared>(500, render::BackendKind::kCpu));
    };
    Result<PreparedPtr> first = Status(ErrorCode::kInternal, "not run"), second = first;
    std::thread a([&] {
        first = cache.get(list, render::BackendKind::kCpu, baseOptions(), kRgba, blocking);
    });
    ASSERT_EQ(entered.get_future().wait_for(kHangGuard), std::future_status::ready);
    std::thread b([&] {
        second = cache.get(list, render::BackendKind::kCpu, baseOptions(), kRgba, blocking);
    });
    // Time for the second get to find the slot being made and wait on it. Were it slower, it
    // would find the preparation made: either way prepare runs once.
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    release.set_value();
    a.join();
    b.join();
    ASSERT_TRUE(first.isOk()) << first.status().toString();
    ASSERT_TRUE(second.isOk()) << second.status().toString();
    EXPECT_EQ(calls.load(), 1);
    ASSERT_NE(*first, nullptr);
    EXPECT_EQ(*first, *second);
    expectStats(cache, 1, 1, 1);
    EXPECT_EQ(cache.stats().bytes, 500 + list.memoryBytes());
}

TEST(PreparedCache, AWaiterPreparesItselfWhenTheFirstFails) {
    PreparedCache cache({});
    const dl::DisplayList list = sampleList();
    std::atomic<int> calls = 0;
    std::promise<void> entered, release;
    std::shared_future<void> released = release.get_future().share();
    const PreparedCache::PrepareFn firstFails = [&]() -> Result<PreparedPtr> {
        if (++calls == 1) {
            entered.set_value();
            released.wait();
            return Status(ErrorCode::kOutOfMemory, "first failed");
        }
        return PreparedPtr(std::make_shared<FakePrepared>(500, render::BackendKind::kCpu));
    };
    Result<PreparedPtr> first = Status(ErrorCode::kInternal, "not run"), second = first;
    std::thread a([&] {
        first = cache.get(list, render::BackendKind::kCpu, baseOptions(), kRgba, firstFails);
    });
    ASSERT_EQ(entered.get_future().wait_for(kHangGuard), std::future_status::ready);
    std::thread b([&] {
        second = cache.get(list, render::BackendKind::kCpu, baseOptions(), kRgba, firstFails);
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(50)); // b waits on the slot
    release.set_value();
    a.join();
    b.join();
    ASSERT_FALSE(first.isOk());
    EXPECT_EQ(first.status().code(), ErrorCode::kOutOfMemory);
    ASSERT_TRUE(second.isOk()) << second.status().toString();
    ASSERT_NE(*second, nullptr);
    EXPECT_EQ((*second)->bytes(), 500u);
    EXPECT_EQ(calls.load(), 2);
    // What the waiter made is kept, and nothing half-made is left behind.
    const PreparedCache::Stats s = cache.stats();
    EXPECT_EQ(s.entries, 1u);
    EXPECT_EQ(s.misses, 2u);
    EXPECT_EQ(s.bytes, 500 + list.memoryBytes());
    auto third = cache.get(list, render::BackendKind::kCpu, baseOptions(), kRgba, firstFails);
    ASSERT_TRUE(third.isOk());
    EXPECT_EQ(*third, *second);
    EXPECT_EQ(calls.load(), 2);
    EXPECT_EQ(cache.stats().hits, 1u);
}

TEST(PreparedCache, ConcurrentGetsOfManyKeysAreConsistent) {
    PreparedCache cache({1ull << 30, 3});
    const dl::DisplayList list = sampleList();
    std::atomic<int> calls = 0, wrong = 0;
    constexpr int kThreads = 4, kRounds = 200, kKeys = 5;
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t) {
        threads.emplace_back([&, t] {
            for (int r = 0; r < kRounds; ++r) {
                const int key = (t * 3 + r) % kKeys;
                const uint64_t size = 100 + uint64_t(key);
                const PreparedCache::PrepareFn fn = [&, size]() -> Result<PreparedPtr> {
                    ++calls;
                    return PreparedPtr(
                        std::make_shared<FakePrepared>(size, render::BackendKind::kCpu));
                };
                Result<PreparedPtr> got =
                    cache.get(list, render::BackendKind::kCpu, scaled(float(key + 1)), kRgba, fn);
                if (!got.isOk() || *got == nullptr || (*got)->bytes() != size) ++wrong;
            }
        });
    }
    for (std::thread& t : threads)
        t.join();
    EXPECT_EQ(wrong.load(), 0);
    const PreparedCache::Stats s = cache.stats();
    EXPECT_EQ(s.hits + s.misses, uint64_t(kThreads * kRounds));
    EXPECT_EQ(s.misses, uint64_t(calls.load()));
    EXPECT_LE(s.entries, 3u);
    EXPECT_GE(s.entries, 1u);
    EXPECT_EQ(s.misses - s.evictions, s.entries);
    // The bytes are those of the kept entries: each 100 + key and the list.
    EXPECT_GE(s.bytes, s.entries * (100 + list.memoryBytes()));
    EXPECT_LE(s.bytes, s.entries * (100 + kKeys + list.memoryBytes()));
}

} // namespace
} // namespace tessera::server
