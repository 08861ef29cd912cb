#pragma once
/// \file
/// Color conversion of display-list colors into an output space.

#include "tessera/dl/display_list.h"

#include <span>

namespace tessera::render {

/// Evaluates a sampled function (PDF §7.10.2, type 0) with multilinear interpolation. Inputs
/// are clamped to the domain; `out` receives function.outputs values (extra entries untouched).
void evaluateFunction(const dl::SampledFunction& function, std::span<const float> in,
                      std::span<float> out);

/// Converts `components` of color space `space` to device RGB in [0, 1].
/// Device spaces follow PDF 32000-1 §10.3 (Gray: g g g; CMYK: 1 − min(1, c + k), ...).
/// Separation and DeviceN go through their tint transform into the alternate space (§8.6.6.4,
/// §8.6.6.5); an ICC space uses its alternate device space (§8.6.5.5 permits it when the
/// profile is not processed). TODO(#4): ICC through lcms2 once color management lands.
void toDeviceRgb(const dl::DisplayList& list, uint32_t space, std::span<const float> components,
                 float rgb[3]);

} // namespace tessera::render
