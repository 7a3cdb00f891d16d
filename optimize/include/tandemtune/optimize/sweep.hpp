// The parallel sweep engine (docs/optimize.md): one closed-loop run per grid point, in parallel
// with OpenMP (dynamic schedule, one Workspace per thread, no allocation inside a run). Each
// point's result depends only on its scenario, and results are stored by index, so they are
// identical whatever the thread count or the order points finish in.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>

#include "tandemtune/core/simulator.hpp"
#include "tandemtune/core/uncertainty.hpp"
#include "tandemtune/optimize/grid.hpp"

namespace tandemtune {

/// The outcome of one grid point.
struct PointResult {
  RunStatus status = RunStatus::kFailed;
  Metrics metrics{};  ///< NaN unless ok
  IntegratorStats stats;
  /// The tuning objective [m or m·s]: the tuning metric (scenario.tuning.metric) of the run, or
  /// with Monte Carlo (docs/robust.md) tuning.objective over the samples; NaN when not finite.
  double objective = 0.0;
  /// The error in the tuning metric's own unit [m or m·s]: the metric alone, aggregated as the
  /// objective is (the nominal run's, or the same aggregate of the samples' metric); the
  /// objective itself unless the objective weighs more than the metric (HasWeights). NaN when not
  /// finite.
  double error = 0.0;
  /// Monte Carlo only (else 0 and NaN): the samples run, how many were ok, and the tuning
  /// metric's mean, median, 95th percentile and worst over them (a sample that is not ok counts
  /// as +inf). status, metrics and stats above are the nominal model's run.
  int samples = 0;
  int samples_ok = 0;
  double sample_mean = std::numeric_limits<double>::quiet_NaN();
  double sample_median = std::numeric_limits<double>::quiet_NaN();
  double sample_p95 = std::numeric_limits<double>::quiet_NaN();
  double sample_worst = std::numeric_limits<double>::quiet_NaN();
  /// The first sample that is not ok: its index and its run's static reason (not checkpointed).
  int first_failed_sample = -1;
  const char* first_failure = nullptr;
};

/// The objective of `values`, one per sample (+inf for a sample that is not ok), sorted in place:
/// the mean; the quantile at `level`, the ⌈level·N⌉-th smallest; the worst; cvar, the mean of
/// the ⌈(1 − level)·N⌉ largest. +inf when the objective reaches a sample that is not ok.
/// kNominal is not an aggregate of the samples: NaN.
double Aggregate(ObjectiveKind kind, double level, std::span<double> values);

/// One closed-loop run of `scenario` (which must be valid). A run stopped by `stop` has status
/// kStopped and is no result.
PointResult EvaluatePoint(const Scenario& scenario, Workspace& workspace, StopToken stop = {},
                          const GainSchedule* schedule = nullptr, bool batch = true);

/// (`batch`: its samples in SIMD batches, batch.hpp; the results are the same bits either way.)
/// The point of `scenario` whose nominal model's run is `run` (a caller that has run it already,
/// for its time series): its objective, and with Monte Carlo its samples, run here.
/// With `schedule`, each sample's controllers take their gain from it at the mass they are told.
PointResult EvaluateSamples(const Scenario& scenario, const RunResult& run, Workspace& workspace,
                            StopToken stop = {}, const GainSchedule* schedule = nullptr,
                            bool batch = true);

struct SweepOptions {
  int threads = 1;  ///< OpenMP threads, ≥ 1
  /// Runs in SIMD batches (batch.hpp): the points in chunks of the batch width by index, a chunk's
  /// Monte Carlo samples sample by sample across its points, so that a batch's lanes share one
  /// held-noise sequence. false: one run at a time (the scalar baseline; same bytes).
  bool batch = true;
  /// Points already known (resume, or another MPI rank's share): 1 = do not compute. Empty = none.
  std::span<const std::uint8_t> skip;
  /// Called after each computed point, never concurrently (the engine serialises the calls).
  std::function<void(std::size_t index, const PointResult& result)> on_point;
  /// Polled before each point and inside each run; once it asks, no new point starts, a run in
  /// flight ends without a result, and neither is reported (SIGINT, SIGTERM, a fault hook).
  StopToken stop;
};

struct SweepSummary {
  std::size_t computed = 0;  ///< points run by this call
  std::size_t skipped = 0;   ///< points marked in `skip`
  bool cancelled = false;    ///< stopped by `stop` before every point was computed
  long rhs_evals = 0;        ///< right-hand-side evaluations of the computed points
};

/// Runs every scenario of a list (each must be valid): the same engine for points that are not a
/// cross product (e.g. a different gain per mass); results[i] for scenarios[i].
SweepSummary RunScenarios(std::span<const Scenario> scenarios, std::span<PointResult> results,
                          const SweepOptions& options);
/// The same, scenario i's samples flown with schedules[i] where it is not null.
SweepSummary RunScenarios(std::span<const Scenario> scenarios,
                          std::span<const GainSchedule* const> schedules,
                          std::span<PointResult> results, const SweepOptions& options);

/// Runs every point of `grid` applied to `base` (ValidatePoints must have passed) and stores point
/// i's result in results[i]; results.size() == grid.size().
SweepSummary RunSweep(const Scenario& base, const SweepGrid& grid, std::span<PointResult> results,
                      const SweepOptions& options);

}  // namespace tandemtune
