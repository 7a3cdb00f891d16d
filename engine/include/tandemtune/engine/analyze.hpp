// `tandemtune analyze` (docs/physical.md): the closed loop linearised at hover, x' = A δx with A
// the exact Jacobian of the right-hand side at the initial state (model.hpp's EvaluateJacobian),
// and the summary of its eigenvalues at every point of a grid. Works for every coupling and law, so
// the paper coupling's spectrum can be set beside the physical one.
#pragma once

#include <cmath>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/spectrum.hpp"
#include "tandemtune/core/stop.hpp"
#include "tandemtune/engine/csv_tables.hpp"
#include "tandemtune/optimize/grid.hpp"

namespace tandemtune {

/// Every point of the grid, in parallel (OpenMP, `threads`); `on_point` after each (any thread,
/// serialised). Once `stop` asks, no further point starts and the result is empty.
std::vector<ModeSummary> AnalyzeGrid(const Scenario& base, const SweepGrid& grid, double tolerance,
                                     int threads,
                                     const std::function<void(std::size_t)>& on_point = {},
                                     StopToken stop = {});

/// Over a grid's spectra: how many points are stable, how many cannot be judged, and the
/// right-most real part of the trusted ones [1/s] (−∞ for no point).
struct GridStability {
  std::size_t stable = 0;
  std::size_t untrusted = 0;
  double worst_real = -HUGE_VAL;
};
GridStability Summarize(const std::vector<ModeSummary>& modes);

/// The CSV of `tandemtune analyze`: the grid's columns, then stable (yes, no, or untrusted),
/// rightmost_real_per_s, rightmost_hz, rightmost_damping, fastest_per_s, neutral_modes, states
/// (the right-most columns empty where untrusted).
std::string AnalyzeCsv(const SweepGrid& grid, const std::vector<ModeSummary>& modes);
/// The same as columns: AnalyzeCsv is its Text().
CsvTable AnalyzeTable(const SweepGrid& grid, const std::vector<ModeSummary>& modes);

}  // namespace tandemtune
