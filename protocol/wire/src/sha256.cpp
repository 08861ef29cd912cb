// SHA-256 as specified in FIPS 180-4 §6.2 (the names below follow its notation).
#include "tessera/wire/sha256.h"

#include <algorithm>
#include <cstring>

namespace tessera::wire {
namespace {

// FIPS 180-4 §4.2.2: the first 32 bits of the fractional parts of the cube roots of the first
// 64 primes.
constexpr std::array<uint32_t, 64> kRoundConstants = {
    0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
    0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
    0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
    0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
    0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
    0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
    0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
    0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2,
};

// §5.3.3: the first 32 bits of the fractional parts of the square roots of the first 8 primes.
constexpr std::array<uint32_t, 8> kInitialState = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                                                   0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};

constexpr uint32_t rotr(uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }
constexpr uint32_t ch(uint32_t x, uint32_t y, uint32_t z) { return (x & y) ^ (~x & z); }
constexpr uint32_t maj(uint32_t x, uint32_t y, uint32_t z) { return (x & y) ^ (x & z) ^ (y & z); }
constexpr uint32_t bigSigma0(uint32_t x) { return rotr(x, 2) ^ rotr(x, 13) ^ rotr(x, 22); }
constexpr uint32_t bigSigma1(uint32_t x) { return rotr(x, 6) ^ rotr(x, 11) ^ rotr(x, 25); }
constexpr uint32_t smallSigma0(uint32_t x) { return rotr(x, 7) ^ rotr(x, 18) ^ (x >> 3); }
constexpr uint32_t smallSigma1(uint32_t x) { return rotr(x, 17) ^ rotr(x, 19) ^ (x >> 10); }

uint32_t loadBigEndian(const uint8_t* p) {
    return uint32_t{p[0]} << 24 | uint32_t{p[1]} << 16 | uint32_t{p[2]} << 8 | uint32_t{p[3]};
}

} // namespace

Sha256::Sha256() : mState(kInitialState) {}

void Sha256::compress(const uint8_t* block) {
    // §6.2.2 steps 1-4: message schedule, then 64 rounds over the working variables a..h.
    std::array<uint32_t, 64> w;
    for (size_t t = 0; t < 16; ++t)
        w[t] = loadBigEndian(block + 4 * t);
    for (int t = 16; t < 64; ++t)
        w[t] = smallSigma1(w[t - 2]) + w[t - 7] + smallSigma0(w[t - 15]) + w[t - 16];
    uint32_t a = mState[0], b = mState[1], c = mState[2], d = mState[3];
    uint32_t e = mState[4], f = mState[5], g = mState[6], h = mState[7];
    for (int t = 0; t < 64; ++t) {
        const uint32_t t1 = h + bigSigma1(e) + ch(e, f, g) + kRoundConstants[t] + w[t];
        const uint32_t t2 = bigSigma0(a) + maj(a, b, c);
        h = g;
        g = f;
        f = e;
        e = d + t1;
        d = c;
        c = b;
        b = a;
        a = t1 + t2;
    }
    const uint32_t working[8] = {a, b, c, d, e, f, g, h};
    for (int i = 0; i < 8; ++i)
        mState[i] += working[i];
}

void Sha256::update(std::span<const uint8_t> bytes) {
    if (bytes.empty()) return; // data() may be null: keep it away from memcpy
    mTotalBytes += bytes.size();
    size_t offset = 0;
    if (mBlockBytes > 0) {
        const size_t take = std::min(bytes.size(), mBlock.size() - mBlockBytes);
        std::memcpy(mBlock.data() + mBlockBytes, bytes.data(), take);
        mBlockBytes += take;
        offset = take;
        if (mBlockBytes < mBlock.size()) return;
        compress(mBlock.data());
        mBlockBytes = 0;
    }
    for (; bytes.size() - offset >= 64; offset += 64)
        compress(bytes.data() + offset);
    const size_t rest = bytes.size() - offset;
    if (rest > 0) std::memcpy(mBlock.data(), bytes.data() + offset, rest);
    mBlockBytes = rest;
}

Sha256Digest Sha256::finish() {
    // §5.1.1 padding: a 1 bit, zeros to 56 mod 64 bytes, then the message length in bits as a
    // big-endian u64.
    const uint64_t bits = mTotalBytes * 8;
    mBlock[mBlockBytes++] = 0x80;
    if (mBlockBytes > 56) {
        std::memset(mBlock.data() + mBlockBytes, 0, 64 - mBlockBytes);
        compress(mBlock.data());
        mBlockBytes = 0;
    }
    std::memset(mBlock.data() + mBlockBytes, 0, 56 - mBlockBytes);
    for (int i = 0; i < 8; ++i)
        mBlock[56 + i] = static_cast<uint8_t>(bits >> (56 - 8 * i));
    compress(mBlock.data());
    Sha256Digest digest;
    for (int i = 0; i < 8; ++i)
        for (int j = 0; j < 4; ++j)
            digest[4 * i + j] = static_cast<uint8_t>(mState[i] >> (24 - 8 * j));
    return digest;
}

Sha256Digest sha256(std::span<const uint8_t> bytes) {
    Sha256 hash;
    hash.update(bytes);
    return hash.finish();
}

std::string toHex(const Sha256Digest& digest) {
    static constexpr char kDigits[] = "0123456789abcdef";
    std::string out;
    out.reserve(2 * digest.size());
    for (uint8_t byte : digest) {
        out += kDigits[byte >> 4];
        out += kDigits[byte & 0xF];
    }
    return out;
}

} // namespace tessera::wire
