// What the two benchmarks (benchmark.cpp, physical_bench.cpp) share, and the median tune-schedule
// takes too (the studies library's own, not installed).
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <string>
#include <vector>

#include "tandemtune/core/text.hpp"
#include "tandemtune/optimize/grid.hpp"
#include "tandemtune/optimize/sweep.hpp"

namespace tandemtune {

/// The median of `v`; NaN when it is empty.
inline double Median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// Invalid (field repeats) when `repeats` is not from 1 to 1000.
inline Status CheckRepeats(int repeats) {
  if (repeats < 1 || repeats > 1000) {
    return Status::InvalidField("repeats", fmt::format("must be from 1 to 1000 (got {})", repeats));
  }
  return {};
}

/// Wall time of one sweep of `grid` on `threads` [s]; its results into *out when given.
inline double TimeSweep(const Scenario& base, const SweepGrid& grid, int threads,
                        std::vector<PointResult>* out, bool batch = true) {
  std::vector<PointResult> results(grid.size());
  SweepOptions options;
  options.threads = threads;
  options.batch = batch;
  const auto start = std::chrono::steady_clock::now();
  RunSweep(base, grid, results, options);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (out != nullptr) *out = std::move(results);
  return wall;
}

}  // namespace tandemtune
