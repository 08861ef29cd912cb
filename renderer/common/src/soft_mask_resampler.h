#pragma once
/// \file
/// Private to render_common: a soft-mask image (PDF §11.6.5.3) resampled onto the pixel grid of
/// the image it masks. Both cover the same unit square, so image pixel (x, y) takes the mask's
/// value over the same part of the square: per axis, a box filter over the mask pixels the image
/// pixel covers where the mask has more pixels, bilinear interpolation at the image pixel's
/// centre where it has as many or fewer (equal sizes pass the mask's values through exactly).

#include "tessera/render/image_decode.h"

#include <cstdint>
#include <vector>

namespace tessera::render::detail {

/// Which input samples, with which weights (summing to 1), make each output sample of one axis.
/// Output i reads taps [start[i], start[i + 1]).
struct AxisTaps {
    std::vector<uint32_t> start; ///< outSize + 1 entries
    std::vector<uint32_t> index; ///< input sample of each tap
    std::vector<float> weight;
};

/// The taps that resample `inSize` samples to `outSize` over the same extent (see the file
/// comment). Precondition: both >= 1.
AxisTaps axisTaps(uint32_t outSize, uint32_t inSize);

/// Rows of soft-mask values on a width × height grid. Reads the mask's rows in order when its
/// rows are asked for in order, keeping two of them (resampled to `width`).
class SoftMaskResampler {
  public:
    SoftMaskResampler(DecodedImage mask, uint32_t width, uint32_t height);

    /// The mask over grid row `y`: `width` values clamped to [0, 1].
    [[nodiscard]] Status row(uint32_t y, float* out);

  private:
    /// Mask row `maskRow` resampled horizontally, from the two-row cache or decoded.
    Result<const float*> resampledRow(uint32_t maskRow);

    DecodedImage mMask;
    uint32_t mWidth;
    AxisTaps mColumns, mRows;
    std::vector<float> mMaskRow;  ///< one row of the mask, as decoded
    std::vector<float> mCache[2]; ///< resampled rows
    uint32_t mCached[2] = {UINT32_MAX, UINT32_MAX};
    uint32_t mNextSlot = 0;
};

} // namespace tessera::render::detail
