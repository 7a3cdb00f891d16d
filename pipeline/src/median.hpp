// The median the benchmarks report (pipeline-internal).
#pragma once

#include <algorithm>
#include <vector>

namespace tandemtune {

inline double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace tandemtune
