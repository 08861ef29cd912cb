#include "tessera/wire/sha256.h"
#include "wire_test_util.h"

#include <random>

namespace tessera::wire {
namespace {

std::string hashOf(std::string_view text) {
    return toHex(sha256(std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size())));
}

// FIPS 180-2, Appendix B (SHA-256 examples), plus the empty message.
TEST(Sha256, FipsTestVectors) {
    EXPECT_EQ(hashOf("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    EXPECT_EQ(hashOf("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
              "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
    EXPECT_EQ(hashOf(std::string(1'000'000, 'a')),
              "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
    EXPECT_EQ(hashOf(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    EXPECT_EQ(
        hashOf("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnopq"
               "klmnopqrlmnopqrsmnopqrstnopqrstu"),
        "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
}

// Lengths around the padding boundaries (55/56/64 bytes), checked against Python's hashlib.
TEST(Sha256, PaddingBoundaries) {
    const std::pair<size_t, const char*> cases[] = {
        {55, "63f52ae0ec1391993ee650b77287900a094013bdd9cf28120f9ff7c703791ddd"},
        {56, "3d369c762eaea64e0dfb8cf4dde147ff4138fe1fee32fa93cb318302264c1f32"},
        {57, "d95a81a25a8f82dafe90b49f45a0c67bf8c7870e04b625e8ae3a4a591dd4e84a"},
        {63, "b73e65e88fbed8af578fad59b7f5ed237d73b5f5f0ebd608ef9d041073262928"},
        {64, "4806b7815935102d84ecbaa7958da9b6b1911f10fb4ce1a5670480d125a5f9bd"},
        {65, "fc9d4e5c2fdb736db73b59b1833f11606ff98a324a5fe08bab69fcf77ff7d7ca"},
        {119, "251242f0ca79a6c005977aa95bef1cd9a6ed288ec874f8fc861ed3c60116e379"},
        {120, "0556360a4457b879efbd578bc223bb7ac04f2a834f62bff292c7fb9bcbfc7765"},
        {128, "01868e5ca495c97ee8e69c286ee53826f6bc4ed2ad867bd5bd830360e1f285e2"},
        {1000, "c46e2db4aa4eee0eb2e2aad03336c1526c3cd182aef4d996c6db9cf8f047bce7"},
    };
    for (const auto& [n, expected] : cases) {
        std::vector<uint8_t> data(n);
        for (size_t i = 0; i < n; ++i)
            data[i] = static_cast<uint8_t>(i * 37 + 5);
        EXPECT_EQ(toHex(sha256(data)), expected) << n << " bytes";
    }
}

TEST(Sha256, IncrementalUpdatesEqualOneShot) {
    const std::vector<uint8_t> data = testing::patternBytes(5000, 3);
    const Sha256Digest expected = sha256(data);
    std::mt19937 rng(11);
    for (int trial = 0; trial < 20; ++trial) {
        Sha256 hash;
        size_t at = 0;
        while (at < data.size()) {
            const size_t n = std::min<size_t>(std::uniform_int_distribution<size_t>(0, 130)(rng),
                                              data.size() - at);
            hash.update(std::span(data).subspan(at, n));
            at += n;
        }
        EXPECT_EQ(hash.finish(), expected) << "trial " << trial;
    }
}

} // namespace
} // namespace tessera::wire
