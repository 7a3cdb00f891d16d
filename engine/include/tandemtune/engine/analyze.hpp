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
#include "tandemtune/core/status.hpp"
#include "tandemtune/core/stop.hpp"
#include "tandemtune/engine/csv_tables.hpp"
#include "tandemtune/engine/jobs.hpp"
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

/// What `analyze` is asked besides its grid.
struct AnalyzeOptions {
  /// Eigenvalues with |λ| below it are neutral modes, counted apart [1/s].
  double tolerance = 1e-4;
  /// Invalid unless the tolerance is a positive number (field tolerance).
  Status Validate() const;
};

/// A grid linearised at hover: every point's summary, the CSV and its stability; empty when the
/// context's stop asked.
struct AnalyzeJobResult {
  std::vector<ModeSummary> modes;
  std::string csv;  ///< AnalyzeCsv
  GridStability stability;
  int states = 0;  ///< the size of A
  double wall_s = 0.0;
};
/// AnalyzeGrid over the job's grid with the context's threads and stop, one progress step per
/// point ("analyze").
AnalyzeJobResult RunAnalyzeJob(const GridJob& job, const AnalyzeOptions& options,
                               const JobContext& context);

/// The line a front end prints once the analysis has written `out`, ending in a newline:
/// "analyze: 6 points of 50 states in 0.013 s with 2 threads: 6 stable, right-most real part
/// -0.4338 1/s at worst; wrote a.csv".
std::string AnalyzeDoneLine(const GridJob& job, const AnalyzeJobResult& result, int threads,
                            const std::string& out);

}  // namespace tandemtune
