#pragma once
/// \file
/// Working pixels of the CPU backend: what a solid or shaded color looks like in the tile
/// buffer. Premultiplied; NChannel inks stored complemented, 1 − ink (paper §5.1), alpha last.

#include "tessera/render/composite_n.h"
#include "tessera/render/render_target.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace tessera::scene {

/// `values` (the output's inks() values in [0, 1]: r, g, b, or uncomplemented C, M, Y, K,
/// spots) at `alpha`, as working samples scaled to T's range: premultiplied, complemented when
/// `complement`, alpha last.
template <typename T>
void toWorkingSamples(const float* values, uint32_t inks, float alpha, bool complement, T* out) {
    const float max = float(render::SampleTraits<T>::kMax);
    for (uint32_t i = 0; i < inks; ++i) {
        const float v = complement ? 1.0f - values[i] : values[i];
        out[i] = T(std::lround(std::clamp(v, 0.0f, 1.0f) * alpha * max));
    }
    out[inks] = T(std::lround(alpha * max));
}

/// As toWorkingSamples, into the bytes of one pixel of `format` (native-endian 16-bit samples).
inline void toWorkingPixel(const float* values, uint32_t inks, float alpha,
                           render::PixelFormat format, uint8_t* out) {
    const bool complement = render::isNChannel(format);
    if (format == render::PixelFormat::kNChannel16) {
        uint16_t pixel[64];
        toWorkingSamples(values, inks, alpha, complement, pixel);
        std::memcpy(out, pixel, (inks + 1) * sizeof(uint16_t));
    } else {
        toWorkingSamples(values, inks, alpha, complement, out);
    }
}

/// A working pixel of `format` in source form (toWorkingPixel's) turned into surface form in
/// place: NChannel stores each ink Y = S + (1 − α), the complement of the premultiplied ink
/// (paper §5.1); premultiplied RGBA is the same in both.
inline void sourceToSurface(uint8_t* pixel, uint32_t inks, render::PixelFormat format) {
    if (format == render::PixelFormat::kNChannel16) {
        uint16_t samples[64];
        std::memcpy(samples, pixel, (inks + 1) * sizeof(uint16_t));
        for (uint32_t c = 0; c < inks; ++c)
            samples[c] = uint16_t(samples[c] + (65535 - samples[inks]));
        std::memcpy(pixel, samples, (inks + 1) * sizeof(uint16_t));
    } else if (render::isNChannel(format)) {
        for (uint32_t c = 0; c < inks; ++c)
            pixel[c] = uint8_t(pixel[c] + (255 - pixel[inks]));
    }
}

} // namespace tessera::scene
