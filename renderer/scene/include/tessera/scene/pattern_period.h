#pragma once
/// \file
/// One period of a tiling pattern (PDF 32000-1:2008 §8.7.3) as working pixels, and how device
/// pixels sample it: what a PatternPainter makes and both backends draw — the CPU row by row
/// (shadeRow), the GPU as a texture it wraps in its cover shader (paper §7.1: the cell drawn
/// once, then repeated).
///
/// Each device pixel centre maps through deviceToPeriod() into the period, modulo its size: it
/// takes that texel where it lands on a texel centre (an axis-aligned pattern at the raster's
/// own scale), else the bilinear mix of the four texels around it, wrapping at the edges, each
/// sample rounded half up.

#include "tessera/dl/types.h"
#include "tessera/scene/row_source.h"

#include <cstdint>
#include <vector>

namespace tessera::scene {

class PatternPeriod final : public RowSource {
  public:
    /// `period`: width × height working pixels of `pixelBytes` (source form), 16-bit samples
    /// when `wide`.
    PatternPeriod(std::vector<uint8_t> period, uint32_t width, uint32_t height, uint32_t pixelBytes,
                  bool wide, const dl::Affine& deviceToPeriod)
        : mPeriod(std::move(period)), mWidth(width), mHeight(height), mPixelBytes(pixelBytes),
          mWide(wide), mDeviceToPeriod(deviceToPeriod) {}

    void shadeRow(float x, float y, uint32_t count, uint8_t* out) const override;
    uint64_t bytes() const override { return sizeof(*this) + mPeriod.capacity(); }

    const std::vector<uint8_t>& texels() const { return mPeriod; }
    uint32_t width() const { return mWidth; }
    uint32_t height() const { return mHeight; }
    uint32_t pixelBytes() const { return mPixelBytes; }
    const dl::Affine& deviceToPeriod() const { return mDeviceToPeriod; }

    /// A point closer than this to a texel centre (in texels, on both axes) takes that texel.
    static constexpr float kOnCentre = 1.0f / 512.0f;

  private:
    void sample(float px, float py, uint8_t* out) const;
    template <typename T>
    void blend(const uint8_t* a, const uint8_t* b, const uint8_t* c, const uint8_t* d, float wx,
               float wy, uint8_t* out) const;
    const uint8_t* at(uint32_t x, uint32_t y) const {
        return mPeriod.data() + (size_t(y) * mWidth + x) * mPixelBytes;
    }

    std::vector<uint8_t> mPeriod;
    uint32_t mWidth, mHeight, mPixelBytes;
    bool mWide;
    dl::Affine mDeviceToPeriod;
};

} // namespace tessera::scene
