#pragma once
/// \file
/// fz_image → dl::Image: decode, color conversion, size limits, straight alpha.

#include "color_mapper.h"
#include "mupdf.h"
#include "warnings.h"

#include "tessera/dl/limits.h"
#include "tessera/dl/types.h"

#include <optional>

namespace tessera::import {

/// Decodes images for one page under the page's image limits. Images larger than
/// kMaxImportDimension (or the limits) on a side are decoded reduced, so one page cannot ask
/// for more than the limits allow; each reduction is counted as the warning "image reduced".
class ImageConverter {
public:
    /// Largest width or height the importer keeps; larger images are reduced.
    static constexpr uint32_t kMaxImportDimension = 4096;

    ImageConverter(fz_context* ctx, ColorMapper& colors, Warnings& warnings,
                   const dl::Limits& limits);

    /// A color image: RGB, Gray, CMYK or a Separation/DeviceN space, optional straight alpha,
    /// 8 bits per component, rows top to bottom. Empty (with a warning) when it cannot be
    /// decoded or no longer fits the byte budget.
    std::optional<dl::Image> color(fz_image* image);

    /// An image mask or soft mask as one coverage channel (255 = paint). `asGray` makes a
    /// DeviceGray image (for luminosity masks) instead of a stencil (isMask).
    std::optional<dl::Image> coverage(fz_image* image, bool asGray);

private:
    int reduction(const fz_image* image) const;
    fz_pixmap* decode(fz_image* image);
    fz_pixmap* toMappedSpace(fz_pixmap* pixmap, uint32_t& space);
    std::optional<dl::Image> finish(dl::Image image, fz_image* source);

    fz_context* mCtx;
    ColorMapper& mColors;
    Warnings& mWarnings;
    dl::Limits mLimits;
    uint64_t mBytesLeft;
};

} // namespace tessera::import
