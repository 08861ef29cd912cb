// PixelBuffer: whole-image bytes that read as zero until written, small (calloc) and large
// (fresh pages) alike, and that copy, grow and free like a vector.
#include "tessera/render/pixel_buffer.h"
#include "tessera/render/render_target.h"

#include <gtest/gtest.h>

namespace tessera::render {
namespace {

bool allZero(const PixelBuffer& b) {
    for (uint8_t v : b)
        if (v != 0) return false;
    return true;
}

TEST(PixelBuffer, SmallAndLargeBuffersStartZero) {
    for (size_t size : {size_t(2), size_t(4096), ZeroedPageAllocator<uint8_t>::kMapBytes - 1,
                        ZeroedPageAllocator<uint8_t>::kMapBytes,
                        ZeroedPageAllocator<uint8_t>::kMapBytes * 3 + 12345}) {
        PixelBuffer b(size);
        ASSERT_EQ(b.size(), size);
        EXPECT_TRUE(allZero(b)) << size;
        b.front() = 7;
        b.back() = 9;
        const PixelBuffer copy = b;
        EXPECT_EQ(copy.front(), 7);
        EXPECT_EQ(copy.back(), 9);
        b.resize(size + 100); // grows into a new allocation, the new bytes zero
        EXPECT_EQ(b[size - 1], 9);
        EXPECT_EQ(b[size + 99], 0);
    }
}

TEST(PixelBuffer, ImagesStartTransparent) {
    // Every byte zero: RGBA transparent black, NChannel no ink and alpha 0 (premultiplied ink).
    const RgbaImage rgba(3000, 1000);
    const NChannelImage cmyk(2000, 1000, {"Spot"}, 16);
    size_t nonzero = 0;
    for (size_t i = 0; i < rgba.sizeBytes(); ++i)
        nonzero += rgba.data()[i] != 0;
    for (size_t i = 0; i < cmyk.sizeBytes(); ++i)
        nonzero += cmyk.data()[i] != 0;
    EXPECT_EQ(nonzero, 0u);
}

} // namespace
} // namespace tessera::render
