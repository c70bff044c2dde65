#pragma once
/// \file sample_stats.hpp
/// \brief Order statistics of timing samples (median, 90th percentile, minimum), as the CLI and the benchmarks
/// report them.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace legqp::tools {

/// \brief Median, 90th percentile (nearest rank) and minimum of samples.
struct SampleStats {
  double median = 0.0, p90 = 0.0, min = 0.0;
};
/// The statistics of `v`; 0 for none. Sorts its argument.
inline SampleStats sample_stats(std::vector<double>& v) {
  SampleStats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  s.median = n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  s.p90 = v[std::min(n - 1, static_cast<std::size_t>(std::ceil(0.9 * static_cast<double>(n))) - 1)];
  s.min = v.front();
  return s;
}

}  // namespace legqp::tools
