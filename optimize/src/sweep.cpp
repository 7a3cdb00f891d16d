#include "tandemtune/sweep.hpp"

#include <omp.h>

#include <limits>
#include <mutex>

#include "tandemtune/model.hpp"

namespace tandemtune {

PointResult EvaluatePoint(const Scenario& scenario, Workspace& workspace, StopToken stop) {
  const Model model = BuildModel(scenario);
  const RunResult run = Simulate(model, scenario.simulation, workspace, nullptr, stop);
  PointResult p;
  p.status = run.status;
  p.metrics = run.metrics;
  p.stats = run.stats;
  p.objective = run.status == RunStatus::kOk ? run.metrics.Get(scenario.tuning.metric)
                                             : std::numeric_limits<double>::quiet_NaN();
  return p;
}

namespace {

// The engine: point i's scenario comes from `scenario_at(i)`; everything else is shared.
template <class ScenarioAt>
SweepSummary RunIndexed(std::size_t count, const ScenarioAt& scenario_at,
                        std::span<PointResult> results, const SweepOptions& options) {
  const auto n = static_cast<long long>(count);
  SweepSummary summary;
  std::mutex report;
  long long computed = 0, skipped = 0, rhs_evals = 0;
  bool cancelled = false;
#pragma omp parallel num_threads(options.threads) reduction(+ : computed, skipped, rhs_evals) \
    reduction(|| : cancelled)
  {
    Workspace workspace;  // per thread, reused by every point this thread runs
#pragma omp for schedule(dynamic, 1)
    for (long long i = 0; i < n; ++i) {
      const auto index = static_cast<std::size_t>(i);
      if (!options.skip.empty() && options.skip[index] != 0) {
        ++skipped;
        continue;
      }
      if (options.stop.stop_requested()) {
        cancelled = true;
        continue;
      }
      const PointResult point = EvaluatePoint(scenario_at(index), workspace, options.stop);
      if (point.status == RunStatus::kStopped) {
        cancelled = true;
        continue;
      }
      results[index] = point;
      ++computed;
      rhs_evals += results[index].stats.rhs_evals;
      if (options.on_point) {
        const std::lock_guard<std::mutex> lock(report);
        options.on_point(index, results[index]);
      }
    }
  }
  summary.computed = static_cast<std::size_t>(computed);
  summary.skipped = static_cast<std::size_t>(skipped);
  summary.rhs_evals = static_cast<long>(rhs_evals);
  summary.cancelled = cancelled;
  return summary;
}

}  // namespace

SweepSummary RunSweep(const Scenario& base, const SweepGrid& grid, std::span<PointResult> results,
                      const SweepOptions& options) {
  return RunIndexed(
      grid.size(), [&](std::size_t i) { return grid.ScenarioAt(base, i); }, results, options);
}

SweepSummary RunScenarios(std::span<const Scenario> scenarios, std::span<PointResult> results,
                          const SweepOptions& options) {
  return RunIndexed(
      scenarios.size(), [&](std::size_t i) -> const Scenario& { return scenarios[i]; }, results,
      options);
}

}  // namespace tandemtune
