#include "tessera/wire/resource_store.h"
#include "wire_test_util.h"

#include <thread>

namespace tessera::wire {
namespace {

using testing::expectError;
using testing::mustOk;
using testing::patternBytes;

TEST(LruResourceStore, StoresUnderTheContentHash) {
    LruResourceStore store(1000);
    const auto bytes = patternBytes(100);
    const Sha256Digest hash = mustOk(store.insert(ResourceKind::kImage, bytes));
    EXPECT_EQ(hash, sha256(bytes));
    const StoredResource found = mustOk(store.lookup(hash));
    EXPECT_EQ(found.kind, ResourceKind::kImage);
    EXPECT_EQ(*found.bytes, bytes);
    EXPECT_EQ(store.bytesUsed(), 100u);
    EXPECT_EQ(store.size(), 1u);
}

TEST(LruResourceStore, UnknownHashIsNotFound) {
    LruResourceStore store(1000);
    expectError(store.lookup(sha256(patternBytes(3))), ErrorCode::kNotFound, "upload it first");
}

TEST(LruResourceStore, SameBytesAreStoredOnce) {
    LruResourceStore store(1000);
    const auto bytes = patternBytes(100);
    EXPECT_EQ(mustOk(store.insert(ResourceKind::kIccProfile, bytes)),
              mustOk(store.insert(ResourceKind::kIccProfile, bytes)));
    EXPECT_EQ(store.bytesUsed(), 100u);
    expectError(store.insert(ResourceKind::kImage, bytes), ErrorCode::kInvalidArgument,
                "already stored as ICC profile");
}

TEST(LruResourceStore, EvictsTheLeastRecentlyUsed) {
    LruResourceStore store(300);
    const Sha256Digest a = mustOk(store.insert(ResourceKind::kImage, patternBytes(100, 1)));
    const Sha256Digest b = mustOk(store.insert(ResourceKind::kImage, patternBytes(100, 2)));
    const Sha256Digest c = mustOk(store.insert(ResourceKind::kImage, patternBytes(100, 3)));
    ASSERT_TRUE(store.lookup(a).isOk()); // a is now the most recent; b the least
    const Sha256Digest d = mustOk(store.insert(ResourceKind::kImage, patternBytes(100, 4)));
    EXPECT_FALSE(store.lookup(b).isOk());
    EXPECT_TRUE(store.lookup(a).isOk());
    EXPECT_TRUE(store.lookup(c).isOk());
    EXPECT_TRUE(store.lookup(d).isOk());
    EXPECT_EQ(store.bytesUsed(), 300u);
    // One that needs all the room evicts everything else.
    const Sha256Digest big = mustOk(store.insert(ResourceKind::kImage, patternBytes(300, 5)));
    EXPECT_EQ(store.size(), 1u);
    EXPECT_TRUE(store.lookup(big).isOk());
}

TEST(LruResourceStore, BudgetPlusOneIsRefusedWithoutEvicting) {
    LruResourceStore store(300);
    const Sha256Digest a = mustOk(store.insert(ResourceKind::kImage, patternBytes(100)));
    expectError(store.insert(ResourceKind::kImage, patternBytes(301)), ErrorCode::kLimitExceeded,
                "over the resource store's budget (300 bytes)");
    EXPECT_TRUE(store.lookup(a).isOk());
}

TEST(LruResourceStore, EvictedBytesStayAliveForHolders) {
    LruResourceStore store(100);
    const Sha256Digest a = mustOk(store.insert(ResourceKind::kImage, patternBytes(100, 1)));
    const StoredResource held = mustOk(store.lookup(a));
    ASSERT_TRUE(store.insert(ResourceKind::kImage, patternBytes(100, 2)).isOk());
    EXPECT_FALSE(store.lookup(a).isOk());
    EXPECT_EQ(*held.bytes, patternBytes(100, 1));
}

TEST(LruResourceStore, ConcurrentUseKeepsTheAccountingRight) {
    LruResourceStore store(64u * 50);
    std::vector<std::thread> threads;
    threads.reserve(4);
    for (int t = 0; t < 4; ++t)
        threads.emplace_back([&store, t] {
            for (int i = 0; i < 200; ++i) {
                auto hash =
                    store.insert(ResourceKind::kImage, patternBytes(64, uint8_t(t * 50 + i % 60)));
                if (hash.isOk()) (void)store.lookup(*hash);
            }
        });
    for (std::thread& t : threads)
        t.join();
    EXPECT_LE(store.bytesUsed(), store.byteBudget());
    EXPECT_EQ(store.bytesUsed(), 64u * store.size());
}

} // namespace
} // namespace tessera::wire
