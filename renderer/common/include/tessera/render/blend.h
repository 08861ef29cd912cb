#pragma once
/// \file
/// The PDF blend functions B(cb, cs), one definition for every backend: the CPU compositor
/// calls them, and the GPU backend's shaders are checked against them (issue 6, paper §6).
///
/// PDF 32000-1:2008 §11.3.5: colors are additive components in [0, 1], straight (not
/// premultiplied); cb is the backdrop, cs the source. Subtractive spaces (DeviceCMYK,
/// Separation, DeviceN) blend their complements, 1 − c (§11.3.4): the NChannel working form
/// stores inks complemented, so these functions apply to it unchanged. Only separable,
/// white-preserving modes blend spot colorants; for the others a spot uses Normal (§11.7.3,
/// appliesToSpots()). Non-separable modes are defined on RGB triples (§11.3.5.3).
///
/// Pure functions, no state; inputs outside [0, 1] are the caller's error (results are then
/// whatever the formulas give).

#include "tessera/dl/types.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace tessera::render::blend {

// ---- Separable modes (§11.3.5.2, Table 136) --------------------------------------------------

inline float normal(float, float cs) { return cs; }
inline float multiply(float cb, float cs) { return cb * cs; }
inline float screen(float cb, float cs) { return cb + cs - cb * cs; }
inline float darken(float cb, float cs) { return std::min(cb, cs); }
inline float lighten(float cb, float cs) { return std::max(cb, cs); }

/// Brightens the backdrop toward the source; 0 stays 0 (PDF 2.0's reading of cb = 0).
inline float colorDodge(float cb, float cs) {
    if (cb <= 0.0f) return 0.0f;
    if (cs >= 1.0f) return 1.0f;
    return std::min(1.0f, cb / (1.0f - cs));
}

/// Darkens the backdrop toward the source; 1 stays 1.
inline float colorBurn(float cb, float cs) {
    if (cb >= 1.0f) return 1.0f;
    if (cs <= 0.0f) return 0.0f;
    return 1.0f - std::min(1.0f, (1.0f - cb) / cs);
}

inline float hardLight(float cb, float cs) {
    return cs <= 0.5f ? multiply(cb, 2.0f * cs) : screen(cb, 2.0f * cs - 1.0f);
}

/// HardLight with the operands swapped (Table 136).
inline float overlay(float cb, float cs) { return hardLight(cs, cb); }

inline float softLight(float cb, float cs) {
    if (cs <= 0.5f) return cb - (1.0f - 2.0f * cs) * cb * (1.0f - cb);
    const float d = cb <= 0.25f ? ((16.0f * cb - 12.0f) * cb + 4.0f) * cb : std::sqrt(cb);
    return cb + (2.0f * cs - 1.0f) * (d - cb);
}

inline float difference(float cb, float cs) { return std::fabs(cb - cs); }
inline float exclusion(float cb, float cs) { return cb + cs - 2.0f * cb * cs; }

/// Normal … Exclusion: the modes that apply to each component alone.
constexpr bool isSeparable(dl::BlendMode mode) {
    return static_cast<int>(mode) <= static_cast<int>(dl::BlendMode::kExclusion);
}

/// Separable and white-preserving, B(1, 1) = 1: may blend spot colorants (§11.7.3; all
/// separable modes but Difference and Exclusion).
constexpr bool appliesToSpots(dl::BlendMode mode) {
    return isSeparable(mode) && mode != dl::BlendMode::kDifference &&
           mode != dl::BlendMode::kExclusion;
}

/// B(cb, cs) of a separable mode. Precondition: isSeparable(mode).
inline float separable(dl::BlendMode mode, float cb, float cs) {
    switch (mode) {
    case dl::BlendMode::kNormal: return normal(cb, cs);
    case dl::BlendMode::kMultiply: return multiply(cb, cs);
    case dl::BlendMode::kScreen: return screen(cb, cs);
    case dl::BlendMode::kOverlay: return overlay(cb, cs);
    case dl::BlendMode::kDarken: return darken(cb, cs);
    case dl::BlendMode::kLighten: return lighten(cb, cs);
    case dl::BlendMode::kColorDodge: return colorDodge(cb, cs);
    case dl::BlendMode::kColorBurn: return colorBurn(cb, cs);
    case dl::BlendMode::kHardLight: return hardLight(cb, cs);
    case dl::BlendMode::kSoftLight: return softLight(cb, cs);
    case dl::BlendMode::kDifference: return difference(cb, cs);
    case dl::BlendMode::kExclusion: return exclusion(cb, cs);
    default: return cs;
    }
}

// ---- Non-separable modes (§11.3.5.3, Table 137) ----------------------------------------------

struct Rgb {
    float r = 0, g = 0, b = 0;
    bool operator==(const Rgb&) const = default;
};

inline float lum(Rgb c) { return 0.3f * c.r + 0.59f * c.g + 0.11f * c.b; }

/// Brings a color with components outside [0, 1] back inside, keeping its luminosity.
inline Rgb clipColor(Rgb c) {
    const float l = lum(c);
    const float n = std::min({c.r, c.g, c.b}), x = std::max({c.r, c.g, c.b});
    auto scale = [&](float k) {
        return Rgb{l + (c.r - l) * k, l + (c.g - l) * k, l + (c.b - l) * k};
    };
    if (n < 0.0f) c = scale(l / (l - n));
    if (x > 1.0f) c = scale((1.0f - l) / (x - l));
    return c;
}

inline Rgb setLum(Rgb c, float l) {
    const float d = l - lum(c);
    return clipColor({c.r + d, c.g + d, c.b + d});
}

inline float sat(Rgb c) { return std::max({c.r, c.g, c.b}) - std::min({c.r, c.g, c.b}); }

/// The color with the hue of `c` and saturation `s`: the largest component becomes s, the
/// smallest 0, the middle one keeps its place between them.
inline Rgb setSat(Rgb c, float s) {
    float* v[3] = {&c.r, &c.g, &c.b};
    std::sort(v, v + 3, [](const float* a, const float* b) { return *a < *b; });
    float& cmin = *v[0];
    float& cmid = *v[1];
    float& cmax = *v[2];
    if (cmax > cmin) {
        // A middle component equal to the largest stays equal to it, whatever the rounding.
        cmid = cmid == cmax ? s : (cmid - cmin) * s / (cmax - cmin);
        cmax = s;
    } else {
        cmid = cmax = 0.0f;
    }
    cmin = 0.0f;
    return c;
}

inline Rgb hue(Rgb cb, Rgb cs) { return setLum(setSat(cs, sat(cb)), lum(cb)); }
inline Rgb saturation(Rgb cb, Rgb cs) { return setLum(setSat(cb, sat(cs)), lum(cb)); }
inline Rgb color(Rgb cb, Rgb cs) { return setLum(cs, lum(cb)); }
inline Rgb luminosity(Rgb cb, Rgb cs) { return setLum(cb, lum(cs)); }

/// B(Cb, Cs) of any mode on RGB triples (a separable mode component by component).
inline Rgb blendRgb(dl::BlendMode mode, Rgb cb, Rgb cs) {
    switch (mode) {
    case dl::BlendMode::kHue: return hue(cb, cs);
    case dl::BlendMode::kSaturation: return saturation(cb, cs);
    case dl::BlendMode::kColor: return color(cb, cs);
    case dl::BlendMode::kLuminosity: return luminosity(cb, cs);
    default:
        return {separable(mode, cb.r, cs.r), separable(mode, cb.g, cs.g),
                separable(mode, cb.b, cs.b)};
    }
}

// ---- The basic compositing formula with a blend function (§11.3.6) ---------------------------

/// One component of the result of painting `cs` with alpha `as` over the backdrop `cb` with
/// alpha `ab`, given `blended` = B(cb, cs), all straight; returns the premultiplied result
/// αr·cr = (1 − αs)·αb·cb + (1 − αb)·αs·cs + αb·αs·B(cb, cs) (§11.3.6, with the union
/// αr = αb + αs − αb·αs). With B = cs this is source-over.
inline float compositePremultiplied(float cb, float ab, float cs, float as, float blended) {
    return (1.0f - as) * ab * cb + (1.0f - ab) * as * cs + ab * as * blended;
}

/// Which channels of a pixel are what, for blending: the first `process` color channels are the
/// process components — 3 (R, G, B) or 4 (C, M, Y, K, as complements) — and the rest up to
/// `colors` are spot colorants (complements). Alpha follows the colors.
struct ChannelLayout {
    uint32_t process = 3;
    uint32_t colors = 3;
};

/// B(Cb, Cs) for every color channel of one pixel, straight components in [0, 1], into
/// `blended` (colors values). Non-separable modes act on the process components: for CMYK the
/// complemented C, M, Y are the R, G, B the formulas take, and K is the backdrop's under Hue,
/// Saturation and Color and the source's under Luminosity (§11.3.5.3). Spots blend with the
/// mode when it is separable and white-preserving, else with Normal (§11.7.3, appliesToSpots).
inline void blendPixel(dl::BlendMode mode, ChannelLayout layout, const float* cb, const float* cs,
                       float* blended) {
    const bool spotsBlend = appliesToSpots(mode);
    if (isSeparable(mode)) {
        for (uint32_t c = 0; c < layout.process; ++c)
            blended[c] = separable(mode, cb[c], cs[c]);
    } else {
        const Rgb r = blendRgb(mode, {cb[0], cb[1], cb[2]}, {cs[0], cs[1], cs[2]});
        blended[0] = r.r;
        blended[1] = r.g;
        blended[2] = r.b;
        if (layout.process == 4) blended[3] = mode == dl::BlendMode::kLuminosity ? cs[3] : cb[3];
    }
    for (uint32_t c = layout.process; c < layout.colors; ++c)
        blended[c] = spotsBlend ? separable(mode, cb[c], cs[c]) : cs[c];
}

/// The basic compositing formula (§11.3.6) on premultiplied pixels: `src` (colors, then alpha)
/// over `dst` (the same), result into `dst`. With cb = Pb/αb and cs = Ps/αs,
///     Pr = (1 − αs)·Pb + (1 − αb)·Ps + αb·αs·B(cb, cs),   αr = αb + αs − αb·αs.
/// Where αb or αs is 0 the blend term vanishes and B is not evaluated. At most 64 channels.
inline void compositePixel(dl::BlendMode mode, ChannelLayout layout, float* dst, const float* src) {
    const uint32_t n = layout.colors;
    const float ab = dst[n], as = src[n];
    if (as <= 0.0f) return;
    if (ab <= 0.0f || mode == dl::BlendMode::kNormal) {
        for (uint32_t c = 0; c <= n; ++c)
            dst[c] = src[c] + (1.0f - as) * dst[c];
        return;
    }
    float cb[64], cs[64], blended[64];
    for (uint32_t c = 0; c < n; ++c) {
        cb[c] = std::clamp(dst[c] / ab, 0.0f, 1.0f);
        cs[c] = std::clamp(src[c] / as, 0.0f, 1.0f);
    }
    blendPixel(mode, layout, cb, cs, blended);
    for (uint32_t c = 0; c < n; ++c)
        dst[c] = (1.0f - as) * dst[c] + (1.0f - ab) * src[c] + ab * as * blended[c];
    dst[n] = ab + as - ab * as;
}

} // namespace tessera::render::blend
