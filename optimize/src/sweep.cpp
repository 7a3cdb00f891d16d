#include "tandemtune/optimize/sweep.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <numeric>
#include <vector>

#include "tandemtune/core/batch.hpp"
#include "tandemtune/core/model.hpp"
#include "tandemtune/core/uncertainty.hpp"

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
                          const GainSchedule* schedule, bool batch) {
  const Model model = BuildModel(scenario);
  const RunResult run = Simulate(model, scenario.simulation, workspace, nullptr, stop);
  return EvaluateSamples(scenario, run, workspace, stop, schedule, batch);
}

namespace {

// docs/robust.md: the samples, each its own truth under the nominal design; the same sample index
// is the same truth at every gain (common random numbers).
void SampleTruths(const Scenario& scenario, const GainSchedule* schedule,
                  std::vector<Model>& truths) {
  truths.clear();
  const int n = scenario.monte_carlo.samples;
  truths.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    truths.push_back(
        BuildSampleModel(scenario, DrawSample(scenario, static_cast<std::uint64_t>(k)), schedule));
  }
}

// The point whose nominal run is `run` and, with Monte Carlo, whose sample k's run is sample(k).
template <class SampleAt>
PointResult Summarize(const Scenario& scenario, const RunResult& run, const SampleAt& sample_at) {
  PointResult p;
  p.status = run.status;
  p.metrics = run.metrics;
  p.stats = run.stats;
  p.objective = run.status == RunStatus::kOk ? run.metrics.Objective(scenario.tuning)
                                             : std::numeric_limits<double>::quiet_NaN();
  p.error = run.status == RunStatus::kOk ? run.metrics.Get(scenario.tuning.metric)
                                         : std::numeric_limits<double>::quiet_NaN();
  if (!IsMonteCarlo(scenario) || run.status == RunStatus::kStopped) return p;
  const int n = scenario.monte_carlo.samples;
  // Each sample's objective, and its metric alone (the same numbers without weights).
  std::vector<double> values(static_cast<std::size_t>(n)), errors(values.size());
  for (int k = 0; k < n; ++k) {
    const RunResult& sample = sample_at(static_cast<std::size_t>(k));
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
    constexpr double kInf = std::numeric_limits<double>::infinity();
    values[static_cast<std::size_t>(k)] = ok ? sample.metrics.Objective(scenario.tuning) : kInf;
    errors[static_cast<std::size_t>(k)] = ok ? sample.metrics.Get(scenario.tuning.metric) : kInf;
  }
  p.samples = n;
  const TuningParams& t = scenario.tuning;
  if (t.objective != ObjectiveKind::kNominal) {
    p.objective = Finite(Aggregate(t.objective, t.objective_level, values));
    p.error = Finite(Aggregate(t.objective, t.objective_level, errors));
  }
  // The spread of the metric over the samples, in its own unit.
  p.sample_mean = Finite(Aggregate(ObjectiveKind::kMean, 0.5, errors));
  p.sample_median = Finite(Aggregate(ObjectiveKind::kQuantile, 0.5, errors));
  p.sample_p95 = Finite(Aggregate(ObjectiveKind::kQuantile, 0.95, errors));
  p.sample_worst = Finite(Aggregate(ObjectiveKind::kWorst, 0.5, errors));
  return p;
}

}  // namespace

PointResult EvaluateSamples(const Scenario& scenario, const RunResult& run, Workspace& workspace,
                            StopToken stop, const GainSchedule* schedule, bool batch) {
  std::vector<Model> truths;
  std::vector<RunRequest> requests;
  std::vector<RunResult> runs;
  if (IsMonteCarlo(scenario) && run.status != RunStatus::kStopped) {
    SampleTruths(scenario, schedule, truths);
    for (const Model& truth : truths) requests.push_back({&truth, &scenario.simulation});
    runs.resize(requests.size());
    // The samples run in batches (batch.hpp): each one's result is its scalar run's.
    SimulateEach(requests, workspace, runs, stop, batch);
  }
  return Summarize(scenario, run, [&](std::size_t k) -> const RunResult& { return runs[k]; });
}

namespace {

// A chunk's Monte Carlo samples, sample by sample across its points: sample s of every point is
// one batch, whose lanes share one held-noise sequence (SameHeldNoise) and draw it once. Past
// kInterleavedRuns samples in the chunk (about 4 MB of models) Run declines, and each point runs
// its own as EvaluateSamples does: the same bits, in the memory of one point's samples. The
// buffers are a thread's, reused from chunk to chunk.
class ChunkSamples {
 public:
  static constexpr std::size_t kInterleavedRuns = 4096;

  /// Runs the samples of the chunk's points whose nominal run (`runs`) was not stopped; false
  /// (nothing run) past kInterleavedRuns.
  template <class ScheduleAt>
  bool Run(const std::vector<Scenario>& scenarios, const std::vector<RunResult>& runs,
           const std::vector<std::size_t>& indices, const ScheduleAt& schedule_at,
           Workspace& workspace, const SweepOptions& options) {
    std::size_t total = 0;
    for (const Scenario& s : scenarios) {
      if (IsMonteCarlo(s)) total += static_cast<std::size_t>(s.monte_carlo.samples);
    }
    if (total > kInterleavedRuns) return false;
    truths_.resize(scenarios.size());
    where_.resize(scenarios.size());
    requests_.clear();
    std::size_t most = 0;
    for (std::size_t k = 0; k < scenarios.size(); ++k) {
      truths_[k].clear();
      where_[k].clear();
      if (!IsMonteCarlo(scenarios[k]) || runs[k].status == RunStatus::kStopped) continue;
      SampleTruths(scenarios[k], schedule_at(indices[k]), truths_[k]);
      most = std::max(most, truths_[k].size());
    }
    for (std::size_t s = 0; s < most; ++s) {
      for (std::size_t k = 0; k < scenarios.size(); ++k) {
        if (s >= truths_[k].size()) continue;
        where_[k].push_back(requests_.size());
        requests_.push_back({&truths_[k][s], &scenarios[k].simulation});
      }
    }
    results_.resize(requests_.size());
    if (!requests_.empty()) {
      SimulateEach(requests_, workspace, results_, options.stop, options.batch);
    }
    return true;
  }
  /// Point k's sample s, after Run returned true.
  const RunResult& At(std::size_t k, std::size_t s) const { return results_[where_[k][s]]; }

 private:
  std::vector<std::vector<Model>> truths_;
  std::vector<std::vector<std::size_t>> where_;  ///< point k's sample s: results_[where_[k][s]]
  std::vector<RunRequest> requests_;
  std::vector<RunResult> results_;
};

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
  // Chunks of consecutive indices, one batch of nominal runs each (batch.hpp). A chunk depends
  // on the index alone, never on the thread, and each run's result is its scalar run's anyway.
  const auto chunk = static_cast<long long>(options.batch ? BatchWidth() : 1);
  const long long chunks = (n + chunk - 1) / chunk;
#pragma omp parallel num_threads(options.threads) reduction(+ : computed, skipped, rhs_evals) \
    reduction(|| : cancelled)
  {
    Workspace workspace;  // per thread, reused by every point this thread runs
    std::vector<Scenario> scenarios;
    std::vector<Model> models;
    std::vector<RunRequest> requests;
    std::vector<RunResult> runs;
    std::vector<std::size_t> indices;
    ChunkSamples chunk_samples;
#pragma omp for schedule(dynamic, 1)
    for (long long c = 0; c < chunks; ++c) {
      scenarios.clear(), models.clear(), requests.clear(), indices.clear();
      for (long long i = c * chunk; i < std::min(n, (c + 1) * chunk); ++i) {
        const auto index = static_cast<std::size_t>(i);
        if (!options.skip.empty() && options.skip[index] != 0) {
          ++skipped;
          continue;
        }
        indices.push_back(index);
        scenarios.push_back(scenario_at(index));
      }
      if (indices.empty()) continue;
      if (options.stop.stop_requested()) {
        cancelled = true;
        continue;
      }
      for (const Scenario& s : scenarios) models.push_back(BuildModel(s));
      for (std::size_t k = 0; k < models.size(); ++k) {
        requests.push_back({&models[k], &scenarios[k].simulation});
      }
      runs.resize(requests.size());
      SimulateEach(requests, workspace, runs, options.stop, options.batch);
      const bool interleaved =
          chunk_samples.Run(scenarios, runs, indices, schedule_at, workspace, options);
      for (std::size_t k = 0; k < indices.size(); ++k) {
        const std::size_t index = indices[k];
        if (options.stop.stop_requested()) {  // polled before each point, as without batches
          cancelled = true;
          continue;
        }
        const PointResult point =
            interleaved ? Summarize(scenarios[k], runs[k],
                                    [&](std::size_t s) -> const RunResult& {
                                      return chunk_samples.At(k, s);
                                    })
                        : EvaluateSamples(scenarios[k], runs[k], workspace, options.stop,
                                          schedule_at(index), options.batch);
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
