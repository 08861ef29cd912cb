#pragma once
/// \file
/// Separation/DeviceN tint transforms (PDF 32000-1 §8.6.6.4, §8.6.6.5) sampled into the display
/// list's one function form, a dl::SampledFunction grid over [0, 1]^inputs.
///
/// A grid of k points per input has k^inputs points, so the grid shrinks as colorants grow.
/// With 2 points per input the grid is the corners of the unit cube, and multilinear
/// interpolation between them is exact for every transform that is affine in each colorant
/// when the others are held fixed. That covers the usual DeviceN transforms: the subtractive
/// ink model out = 1 − ∏ (1 − tᵢ·aᵢ) (what Ghostscript and Acrobat write for process + spot
/// inks) and unclamped sums out = Σ tᵢ·aᵢ. It is not exact for clamped sums min(1, Σ tᵢ·aᵢ)
/// once the sum saturates, nor for curved tints (Type 2 with N ≠ 1, Type 0 curves).

#include "tessera/dl/types.h"

#include <cstdint>
#include <functional>
#include <optional>

namespace tessera::import {

/// At most this many grid points per tint transform; only a grid of 2 points per input may go
/// past it, since nothing coarser exists, up to kMaxCornerGridPoints.
inline constexpr uint64_t kTintSampleBudget = 65536;
/// At most this many corners (2^18: DeviceN spaces of up to 18 colorants), each one evaluation
/// of the PDF function at import; larger spaces take the lossy route to their alternate.
inline constexpr uint64_t kMaxCornerGridPoints = uint64_t{1} << 18;
/// Largest points per input: 256 matches 8-bit tint values for a one-colorant Separation.
inline constexpr uint32_t kMaxTintGridSize = 256;
/// A grid with fewer points per input than this is coarse: steps wider than 1/7, where a
/// curved tint can be off by several percent between samples (counted as a warning).
inline constexpr uint32_t kCoarseTintGridSize = 8;
/// Largest difference, in output units, at which interpolated corners count as exact.
inline constexpr float kTintTolerance = 0.5f / 255.0f;

/// Evaluates a tint transform: `in` holds `inputs` tints in [0, 1], `out` receives `outputs`
/// alternate components. Must not throw.
using TintEval = std::function<void(const float* in, float* out)>;

/// Points per input for a transform of `inputs` colorants onto `outputs` components: the
/// largest k <= kMaxTintGridSize with k^inputs <= kTintSampleBudget and
/// k^inputs × outputs <= maxFunctionSamples, else 2 if 2^inputs × outputs fits
/// maxFunctionSamples, else std::nullopt (the display list cannot carry the grid).
std::optional<uint32_t> tintGridSize(uint32_t inputs, uint32_t outputs,
                                     uint32_t maxFunctionSamples);

/// `eval` sampled on `perInput` (>= 2) evenly spaced points per input over [0, 1], first input
/// varying fastest, as dl::SampledFunction stores them. The caller checks the size first.
dl::SampledFunction sampleTintGrid(uint32_t inputs, uint32_t outputs, uint32_t perInput,
                                   const TintEval& eval);

/// `f` at `in` by multilinear interpolation between the surrounding samples (dl semantics:
/// inputs clamped to the domain). `out` receives f.outputs values.
void interpolateSampled(const dl::SampledFunction& f, const float* in, float* out);

/// Whether the 2-point-per-input grid `corners` reproduces `eval` within kTintTolerance at
/// probe points inside the cube (its centre, each edge midpoint from the origin, and a fixed
/// pseudo-random set): then the transform is taken as multilinear and the corners as exact.
bool cornersReproduce(const dl::SampledFunction& corners, const TintEval& eval);

} // namespace tessera::import
