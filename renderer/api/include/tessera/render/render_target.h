#pragma once
/// \file
/// Render targets: caller-owned pixel buffers a renderer writes into.

#include "tessera/dl/status.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace tessera::render {

enum class PixelFormat : uint8_t {
    /// 4 bytes per pixel R, G, B, A; color premultiplied by alpha (DESIGN: pixel conventions).
    kRgba8Premultiplied = 0,
    /// C, M, Y, K, then one byte per spot colorant, then alpha; 8 bits each, premultiplied, NOT
    /// complemented (the complement of DESIGN's framebuffers is undone at readback).
    kNChannel8 = 1,
};

/// A view of caller-owned pixels. The renderer never frees or resizes it.
struct RenderTarget {
    PixelFormat format = PixelFormat::kRgba8Premultiplied;
    uint32_t width = 0, height = 0;
    size_t strideBytes = 0; ///< bytes from one row to the next; >= width × bytesPerPixel()
    uint8_t* pixels = nullptr;
    /// kNChannel8 only: the spot colorants after CMYK, in channel order.
    std::vector<std::string> spots;

    uint32_t channels() const {
        return format == PixelFormat::kRgba8Premultiplied
                   ? 4u
                   : 5u + static_cast<uint32_t>(spots.size());
    }
    size_t bytesPerPixel() const { return channels(); }
    uint8_t* row(uint32_t y) const { return pixels + y * strideBytes; }
};

/// An owning RGBA8 premultiplied image, for tests, the CLI and tile assembly.
class RgbaImage {
public:
    RgbaImage() = default;
    RgbaImage(uint32_t width, uint32_t height)
        : mWidth(width), mHeight(height), mPixels(size_t(width) * height * 4, 0) {}

    uint32_t width() const { return mWidth; }
    uint32_t height() const { return mHeight; }
    uint8_t* data() { return mPixels.data(); }
    const uint8_t* data() const { return mPixels.data(); }
    const uint8_t* pixel(uint32_t x, uint32_t y) const { return &mPixels[(size_t(y) * mWidth + x) * 4]; }
    size_t sizeBytes() const { return mPixels.size(); }
    RenderTarget target() {
        return {PixelFormat::kRgba8Premultiplied, mWidth, mHeight, size_t(mWidth) * 4,
                mPixels.data(), {}};
    }

private:
    uint32_t mWidth = 0, mHeight = 0;
    std::vector<uint8_t> mPixels;
};

} // namespace tessera::render
