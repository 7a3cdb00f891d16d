#include "tandemtune/sweep.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <numeric>
#include <vector>

#include "tandemtune/model.hpp"
#include "tandemtune/uncertainty.hpp"

namespace tandemtune {

// docs/model.md §10 (M50).
double Aggregate(ObjectiveKind kind, double level, std::span<double> values) {
  const std::size_t n = values.size();
  if (n == 0 || kind == ObjectiveKind::kNominal) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const auto rank = [&](double q) {  // ⌈q·n⌉, in [1, n]
    const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(n) - 1e-12));
    return std::clamp<std::size_t>(k, 1, n);
  };
  switch (kind) {
    case ObjectiveKind::kMean:
      return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(n);
    case ObjectiveKind::kQuantile:
      return values[rank(level) - 1];
    case ObjectiveKind::kWorst:
      return values[n - 1];
    case ObjectiveKind::kCvar: {
      const std::size_t tail = rank(1.0 - level);
      return std::accumulate(values.end() - static_cast<std::ptrdiff_t>(tail), values.end(), 0.0) /
             static_cast<double>(tail);
    }
    case ObjectiveKind::kNominal:
      break;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

namespace {

double Finite(double v) {
  return std::isfinite(v) ? v : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

PointResult EvaluatePoint(const Scenario& scenario, Workspace& workspace, StopToken stop,
                          const GainSchedule* schedule) {
  const Model model = BuildModel(scenario);
  const RunResult run = Simulate(model, scenario.simulation, workspace, nullptr, stop);
  return EvaluateSamples(scenario, run, workspace, stop, schedule);
}

PointResult EvaluateSamples(const Scenario& scenario, const RunResult& run, Workspace& workspace,
                            StopToken stop, const GainSchedule* schedule) {
  PointResult p;
  p.status = run.status;
  p.metrics = run.metrics;
  p.stats = run.stats;
  p.objective = run.status == RunStatus::kOk ? run.metrics.Objective(scenario.tuning)
                                             : std::numeric_limits<double>::quiet_NaN();
  if (!IsMonteCarlo(scenario) || run.status == RunStatus::kStopped) return p;
  // docs/robust.md: the samples, each its own truth under the nominal design; the same sample
  // index is the same truth at every gain (common random numbers).
  const int n = scenario.monte_carlo.samples;
  std::vector<double> values(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const Model truth =
        BuildSampleModel(scenario, DrawSample(scenario, static_cast<std::uint64_t>(k)), schedule);
    const RunResult sample = Simulate(truth, scenario.simulation, workspace, nullptr, stop);
    if (sample.status == RunStatus::kStopped) {
      p.status = RunStatus::kStopped;
      return p;
    }
    p.stats.rhs_evals += sample.stats.rhs_evals;
    const bool ok = sample.status == RunStatus::kOk;
    p.samples_ok += ok ? 1 : 0;
    if (!ok && p.first_failure == nullptr) {
      p.first_failed_sample = k;
      p.first_failure = sample.reason;
    }
    values[static_cast<std::size_t>(k)] =
        ok ? sample.metrics.Objective(scenario.tuning) : std::numeric_limits<double>::infinity();
  }
  p.samples = n;
  const TuningParams& t = scenario.tuning;
  if (t.objective != ObjectiveKind::kNominal) {
    p.objective = Finite(Aggregate(t.objective, t.objective_level, values));
  }
  p.sample_mean = Finite(Aggregate(ObjectiveKind::kMean, 0.5, values));
  p.sample_median = Finite(Aggregate(ObjectiveKind::kQuantile, 0.5, values));
  p.sample_p95 = Finite(Aggregate(ObjectiveKind::kQuantile, 0.95, values));
  p.sample_worst = Finite(Aggregate(ObjectiveKind::kWorst, 0.5, values));
  return p;
}

namespace {

// The engine: point i's scenario comes from `scenario_at(i)`, its schedule (or null) from
// `schedule_at(i)`; everything else is shared.
template <class ScenarioAt, class ScheduleAt>
SweepSummary RunIndexed(std::size_t count, const ScenarioAt& scenario_at,
                        const ScheduleAt& schedule_at, std::span<PointResult> results,
                        const SweepOptions& options) {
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
      const PointResult point =
          EvaluatePoint(scenario_at(index), workspace, options.stop, schedule_at(index));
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
  constexpr auto none = [](std::size_t) -> const GainSchedule* { return nullptr; };
  return RunIndexed(
      grid.size(), [&](std::size_t i) { return grid.ScenarioAt(base, i); }, none, results, options);
}

SweepSummary RunScenarios(std::span<const Scenario> scenarios, std::span<PointResult> results,
                          const SweepOptions& options) {
  return RunScenarios(scenarios, {}, results, options);
}

SweepSummary RunScenarios(std::span<const Scenario> scenarios,
                          std::span<const GainSchedule* const> schedules,
                          std::span<PointResult> results, const SweepOptions& options) {
  return RunIndexed(
      scenarios.size(), [&](std::size_t i) -> const Scenario& { return scenarios[i]; },
      [&](std::size_t i) { return i < schedules.size() ? schedules[i] : nullptr; }, results,
      options);
}

}  // namespace tandemtune
