#pragma once
/// \file
/// Robust summaries of repeated timings: median, extremes and the median absolute deviation
/// (noisy shared machines make means and standard deviations misleading).

#include <span>

namespace tessera::bench {

/// Summary of a set of timings, milliseconds.
struct TimingStats {
    double median = 0, min = 0, max = 0;
    double mad = 0; ///< median of |t − median|
};

/// Summarises `milliseconds`; all zero when empty. The median of an even count is the mean of
/// the two middle values.
TimingStats summarize(std::span<const double> milliseconds);

} // namespace tessera::bench
