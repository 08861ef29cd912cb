#include "tessera/bench/timing_stats.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace tessera::bench {
namespace {

double medianOf(std::vector<double> values) {
    std::sort(values.begin(), values.end());
    const size_t n = values.size();
    return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

} // namespace

TimingStats summarize(std::span<const double> milliseconds) {
    TimingStats stats;
    if (milliseconds.empty()) return stats;
    std::vector<double> values(milliseconds.begin(), milliseconds.end());
    stats.median = medianOf(values);
    const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
    stats.min = *lo;
    stats.max = *hi;
    for (double& v : values)
        v = std::abs(v - stats.median);
    stats.mad = medianOf(std::move(values));
    return stats;
}

} // namespace tessera::bench
