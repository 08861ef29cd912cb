#pragma once
/// \file
/// Render targets: caller-owned pixel buffers a renderer writes into.

#include "tessera/dl/status.h"
#include "tessera/render/pixel_buffer.h"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace tessera::render {

enum class PixelFormat : uint8_t {
    /// 4 bytes per pixel R, G, B, A; color premultiplied by alpha (DESIGN: pixel conventions).
    kRgba8Premultiplied = 0,
    /// C, M, Y, K, then one byte per spot colorant, then alpha; 8 bits each, premultiplied, NOT
    /// complemented (the complement of DESIGN's framebuffers is undone at readback): a channel
    /// holds alpha × ink, i.e. the ink over white paper, 0 = no ink.
    kNChannel8 = 1,
    /// As kNChannel8 with 16 bits per channel (native-endian uint16_t, 65535 = 1).
    kNChannel16 = 2,
};

inline bool isNChannel(PixelFormat f) {
    return f == PixelFormat::kNChannel8 || f == PixelFormat::kNChannel16;
}
/// Bytes of one channel of one pixel.
inline uint32_t bytesPerChannel(PixelFormat f) { return f == PixelFormat::kNChannel16 ? 2u : 1u; }

/// The most spot channels a target has (dl::Limits' default maxColorants).
inline constexpr size_t kMaxTargetSpots = 32;

/// Names of the process inks, in channel order: "Cyan", "Magenta", "Yellow", "Black".
inline constexpr const char* kProcessInkNames[4] = {"Cyan", "Magenta", "Yellow", "Black"};

/// A view of caller-owned pixels. The renderer never frees or resizes it.
struct RenderTarget {
    PixelFormat format = PixelFormat::kRgba8Premultiplied;
    uint32_t width = 0, height = 0;
    size_t strideBytes = 0; ///< bytes from one row to the next; >= width × bytesPerPixel()
    uint8_t* pixels = nullptr;
    /// NChannel only: the spot colorants after CMYK, in channel order.
    std::vector<std::string> spots;

    uint32_t channels() const {
        return format == PixelFormat::kRgba8Premultiplied
                   ? 4u
                   : 5u + static_cast<uint32_t>(spots.size());
    }
    size_t bytesPerPixel() const { return size_t(channels()) * bytesPerChannel(format); }
    uint8_t* row(uint32_t y) const { return pixels + y * strideBytes; }
};

/// An owning RGBA8 premultiplied image, for tests, the CLI and tile assembly.
class RgbaImage {
  public:
    RgbaImage() = default;
    RgbaImage(uint32_t width, uint32_t height)
        : mWidth(width), mHeight(height), mPixels(size_t(width) * height * 4) {}

    uint32_t width() const { return mWidth; }
    uint32_t height() const { return mHeight; }
    uint8_t* data() { return mPixels.data(); }
    const uint8_t* data() const { return mPixels.data(); }
    const uint8_t* pixel(uint32_t x, uint32_t y) const {
        return &mPixels[(size_t(y) * mWidth + x) * 4];
    }
    size_t sizeBytes() const { return mPixels.size(); }
    RenderTarget target() {
        return {PixelFormat::kRgba8Premultiplied,
                mWidth,
                mHeight,
                size_t(mWidth) * 4,
                mPixels.data(),
                {}};
    }

  private:
    uint32_t mWidth = 0, mHeight = 0;
    PixelBuffer mPixels; ///< zero (transparent) until rendered
};

/// An owning NChannel image (PixelFormat::kNChannel8 or kNChannel16 layout): per pixel C, M, Y,
/// K, the spots in order, then alpha; premultiplied ink, not complemented. For the CLI's tile
/// assembly, the writers in client/imageio and tests.
class NChannelImage {
  public:
    NChannelImage() = default;
    /// `depth` is 8 or 16 (anything else is taken as 8).
    NChannelImage(uint32_t width, uint32_t height, std::vector<std::string> spots, uint32_t depth)
        : mWidth(width), mHeight(height), mDepth(depth == 16 ? 16 : 8), mSpots(std::move(spots)),
          mPixels(size_t(width) * height * channels() * bytesPerSample()) {}

    uint32_t width() const { return mWidth; }
    uint32_t height() const { return mHeight; }
    uint32_t depth() const { return mDepth; }
    const std::vector<std::string>& spots() const { return mSpots; }
    uint32_t inks() const { return 4u + uint32_t(mSpots.size()); }
    uint32_t channels() const { return inks() + 1; } ///< the inks, then alpha
    uint32_t bytesPerSample() const { return mDepth / 8; }
    size_t strideBytes() const { return size_t(mWidth) * channels() * bytesPerSample(); }
    PixelFormat format() const {
        return mDepth == 16 ? PixelFormat::kNChannel16 : PixelFormat::kNChannel8;
    }
    /// "Cyan" … "Black", the spot names, "Alpha".
    std::string channelName(uint32_t c) const {
        return c < 4 ? kProcessInkNames[c] : c < inks() ? mSpots[c - 4] : "Alpha";
    }
    uint8_t* data() { return mPixels.data(); }
    const uint8_t* data() const { return mPixels.data(); }
    size_t sizeBytes() const { return mPixels.size(); }
    /// Channel `c` of pixel (x, y) in [0, 1].
    float sample(uint32_t x, uint32_t y, uint32_t c) const {
        const size_t i = (size_t(y) * mWidth + x) * channels() + c;
        if (mDepth == 16) {
            uint16_t v;
            std::memcpy(&v, mPixels.data() + i * 2, 2);
            return float(v) / 65535.0f;
        }
        return float(mPixels[i]) / 255.0f;
    }
    RenderTarget target() {
        return {format(), mWidth, mHeight, strideBytes(), mPixels.data(), mSpots};
    }
    /// Pixels per inch the page was rendered at, for the files written from it; 0 = unknown
    /// (writers then say 72, as Ghostscript does).
    float resolution() const { return mResolution; }
    void setResolution(float dpi) { mResolution = dpi; }

  private:
    uint32_t mWidth = 0, mHeight = 0, mDepth = 8;
    float mResolution = 0;
    std::vector<std::string> mSpots;
    PixelBuffer mPixels; ///< zero (transparent) until rendered
};

} // namespace tessera::render
