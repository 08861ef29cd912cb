#pragma once
/// \file
/// MuPDF color spaces → display-list color spaces, cached per fz_colorspace.

#include "mupdf.h"
#include "warnings.h"

#include "tessera/dl/builder.h"

#include <array>
#include <string>
#include <unordered_map>

namespace tessera::import {

/// A color in a display-list color space.
struct DlColor {
    uint32_t space = dl::kDeviceGray;
    uint32_t components = 1;
    std::array<float, FZ_MAX_COLORS> values = {};
};

/// How the colors of one fz_colorspace become display-list colors.
struct ColorMapping {
    enum class Route : uint8_t {
        kCopy,    ///< same components (Gray, RGB, CMYK, Separation, DeviceN <= 4 colorants)
        kSwapBgr, ///< BGR → RGB
        kIndexed, ///< look the index up in the base's table (base routed by kCopy)
        kConvert, ///< fz_convert_color into `target` (lossy: Lab, unknown, DeviceN > 4)
    };
    Route route = Route::kCopy;
    uint32_t space = dl::kDeviceRGB; ///< display-list color space id
    uint32_t components = 3;         ///< of `space`
    fz_colorspace* source = nullptr;
    fz_colorspace* target = nullptr; ///< kConvert: the fz space matching `space`
    std::string warning;             ///< non-empty for lossy routes: counted per use
};

/// Maps MuPDF color spaces and colors, adding display-list color spaces (Separation/DeviceN
/// with a sampled tint transform) to the builder on first use. Keeps a reference to every
/// fz_colorspace it caches, so pointers stay unique; call release() before the context goes.
class ColorMapper {
public:
    ColorMapper(fz_context* ctx, dl::DisplayListBuilder& builder, Warnings& warnings)
        : mCtx(ctx), mBuilder(builder), mWarnings(warnings) {}
    ColorMapper(const ColorMapper&) = delete;
    ColorMapper& operator=(const ColorMapper&) = delete;

    /// The mapping of `cs` (null = DeviceGray). Never throws MuPDF errors.
    ColorMapping mapping(fz_colorspace* cs);

    /// `color` (fz_colorspace_n(cs) values) in display-list terms, clamped to [0, 1].
    /// Counts the mapping's warning, if any.
    DlColor resolve(fz_colorspace* cs, const float* color);

    /// Applies `m` to one color without counting warnings: `in` has the source's components,
    /// `out` receives m.components values.
    void apply(const ColorMapping& m, const float* in, float* out);

    /// The device space (Gray, RGB, CMYK) `cs` blends in, or dl::kNone for others.
    uint32_t blendSpace(fz_colorspace* cs);

    /// Drops the kept fz_colorspace references. Never throws.
    void release();

private:
    ColorMapping build(fz_colorspace* cs);
    ColorMapping buildSpecial(fz_colorspace* cs);
    ColorMapping buildIndexed(fz_colorspace* cs);
    ColorMapping converted(fz_colorspace* cs, const std::string& warning);
    uint32_t sampleTint(fz_colorspace* cs, int inputs, fz_colorspace* target, int outputs);

    fz_context* mCtx;
    dl::DisplayListBuilder& mBuilder;
    Warnings& mWarnings;
    std::unordered_map<fz_colorspace*, ColorMapping> mCache;
};

} // namespace tessera::import
