#include "tandemtune/core/simulator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "metric_sink.hpp"
#include "tandemtune/core/batch.hpp"
#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/disturbance.hpp"
#include "tandemtune/core/internal/integrators.hpp"
#include "tandemtune/core/internal/run_steps.hpp"
#include "tandemtune/core/part_lists.hpp"
#include "tandemtune/core/spectrum.hpp"

namespace tandemtune {

// run_steps.hpp: here, compiled for the baseline instruction set.
Metrics ToMetrics(const ErrorAccumulator<double>& a, bool effort, std::size_t outputs) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  Metrics m;
  m.peak_abs = a.peak;
  m.max = a.max;
  m.min = a.min;
  m.rms = a.count > 0 ? std::sqrt(a.sum_squares / static_cast<double>(a.count)) : nan;
  m.iae = a.iae;
  m.final_value = a.final;
  if (effort && a.count > 0) {
    m.effort = std::sqrt(a.effort_squares / static_cast<double>(4 * a.count));
    m.peak_rotor_rate = a.peak_rate;
  }
  if (outputs >= 8) {
    m.tail_peak = a.last_quarter;
    if (a.third_quarter > 0.0) m.growth = a.last_quarter / a.third_quarter;
  }
  return m;
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

const char* ToString(RunStatus status) {
  switch (status) {
    case RunStatus::kOk:
      return "ok";
    case RunStatus::kDiverged:
      return "diverged";
    case RunStatus::kFailed:
      return "failed";
    case RunStatus::kStopped:
      return "stopped";
    case RunStatus::kIntegrationFailed:
      return "integration_failed";
    case RunStatus::kTilted:
      return "tilted";
    case RunStatus::kStalled:
      return "stalled";
  }
  return "?";
}

const char* MetricLabel(MetricKind kind) {
  switch (kind) {
    case MetricKind::kPeakAbs:
      return "peak |Err_z|";
    case MetricKind::kRms:
      return "RMS of Err_z";
    case MetricKind::kIae:
      return "IAE of Err_z";
    case MetricKind::kFinalAbs:
      return "|final Err_z|";
  }
  return "?";
}

std::string AggregatedMetricLabel(const TuningParams& t) {
  const std::string metric = MetricLabel(t.metric);
  const auto percent = [](double q) { return fmt::format("{:.4g}", 100.0 * q); };
  switch (t.objective) {
    case ObjectiveKind::kNominal:
      return metric;
    case ObjectiveKind::kMean:
      return "mean " + metric + " of the samples";
    case ObjectiveKind::kQuantile: {
      const std::string p = percent(t.objective_level);
      const bool whole = p.find('.') == std::string::npos;
      const int last = whole ? std::stoi(p) % 100 : 0;
      const char* suffix = !whole || (last >= 11 && last <= 13) ? "th"
                           : last % 10 == 1                     ? "st"
                           : last % 10 == 2                     ? "nd"
                           : last % 10 == 3                     ? "rd"
                                                                : "th";
      return fmt::format("{}{} percentile of {} over the samples", p, suffix, metric);
    }
    case ObjectiveKind::kWorst:
      return "worst " + metric + " of the samples";
    case ObjectiveKind::kCvar:
      return fmt::format("CVaR {} of {} (the mean of the worst {} % of the samples)",
                         t.objective_level, metric, percent(1.0 - t.objective_level));
  }
  return metric;
}

const char* MetricUnit(MetricKind kind) {
  return kind == MetricKind::kIae ? "m*s" : "m";
}

double Metrics::Objective(const TuningParams& tuning) const {
  // docs/model.md §5 (M56): w_m J + w_e E + w_t Θ; each term only where its weight is set, so the
  // default objective is the metric itself, bit for bit.
  double value = Get(tuning.metric);
  if (tuning.metric_weight != 1.0) value *= tuning.metric_weight;
  if (tuning.effort_weight > 0.0) value += tuning.effort_weight * effort;
  if (tuning.tilt_weight > 0.0) value += tuning.tilt_weight * tilt;
  return value;
}

double Metrics::Get(MetricKind kind) const {
  switch (kind) {
    case MetricKind::kPeakAbs:
      return peak_abs;
    case MetricKind::kRms:
      return rms;
    case MetricKind::kIae:
      return iae;
    case MetricKind::kFinalAbs:
      return std::abs(final_value);
  }
  return kNaN;
}

namespace detail {

RunResult FinishRun(const Model& model, const MetricSink& sink, const IntegrationOutcome& outcome,
                    std::span<const double> state, StopToken stop) {
  RunResult result;
  result.stats = outcome.stats;
  result.samples = sink.samples();
  result.end_time = sink.end_time();
  result.saturated = sink.saturated();
  // A solver that gives up between two samples may have been chasing a state that already left the
  // valid region (CVODE leaves its last reached state in `state`): that is divergence, not failure.
  if (!sink.departure() && (sink.stopped() || (outcome.solver_failed && stop.stop_requested()))) {
    result.status = RunStatus::kStopped;
    result.reason = "stopped on request";
    result.metrics = Metrics{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
    return result;
  }
  Departure departure = sink.departure();
  if (!departure && outcome.rhs_non_finite) {
    departure = {RunStatus::kDiverged, "a state became non-finite"};
  }
  if (!departure && outcome.solver_failed) departure = StateDeparture(model, state);
  if (departure) {
    result.status = departure.status;
    result.reason = departure.reason;
  } else if (outcome.solver_failed) {
    result.status = RunStatus::kFailed;
    result.reason = outcome.message;
  } else if (LeaderStalled(model, state)) {  // `state` is the horizon's
    result.status = RunStatus::kStalled;
    result.reason = "the leader covered less than acceptance.min_progress of its reference";
  } else {
    result.status = RunStatus::kOk;
    result.metrics = sink.metrics();
    return result;
  }
  result.metrics = Metrics{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
  return result;
}

}  // namespace detail

void EvaluateDerivatives(const Model& model, const double* x, double* dx,
                         const DisturbanceInputs* held) {
  const Composition& c = *model.composition;
  const bool library = dynamics::WithLibraryLoop(
      c.builtin, [&](auto loop) { decltype(loop)::Derivatives(model, x, dx, held); });
  if (!library) c.derivatives(model, x, dx, held);
}

Departure StateDeparture(const Model& model, std::span<const double> x) {
  namespace vs = vehicle_state;
  constexpr RunStatus kDiverged = RunStatus::kDiverged;
  for (double v : x) {
    if (!std::isfinite(v)) return {kDiverged, "a state became non-finite"};
  }
  for (std::size_t vehicle : {model.layout->leader(), model.layout->follower()}) {
    for (std::size_t i = 0; i < 2; ++i) {
      if (std::abs(x[vehicle + vs::kEuler + i]) >= model.divergence_angle) {
        return {kDiverged, "roll or pitch reached the divergence angle"};
      }
    }
    for (std::size_t i = 0; i < 3; ++i) {
      if (std::abs(x[vehicle + vs::kPos + i]) > model.divergence_half_width) {
        return {kDiverged, "a position left the divergence box"};
      }
    }
  }
  return model.composition->coupling_states ? CouplingDivergence(model, x) : Departure{};
}

Workspace::Workspace() = default;
Workspace::~Workspace() = default;

Workspace::Integrator& Workspace::GetIntegrator(IntegratorKind kind) {
  // auto never reaches here (ResolveRun resolves it); it would get rk4_dense.
  if (kind == IntegratorKind::kAuto) kind = IntegratorKind::kRk4Dense;
  std::unique_ptr<Integrator>& slot = integrators_[static_cast<std::size_t>(kind)];
  if (!slot) slot = MakeIntegrator(kind);
  return *slot;
}

namespace {

RunResult SimulateOnce(const Model& model, const SimulationParams& numerics, Workspace& workspace,
                       SampleObserver* observer, StopToken stop) {
  std::array<double, kMaxStateSize> buffer{};
  std::span<double> state(buffer.data(), model.layout->size());
  InitialState(model, state);

  detail::MetricSink sink(model, numerics, observer, stop);
  const IntegrationOutcome outcome =
      workspace.GetIntegrator(numerics.integrator).Integrate(model, numerics, state, sink);

  return detail::FinishRun(model, sink, outcome, state, stop);
}

}  // namespace

RunResult Simulate(const Model& model, const SimulationParams& numerics, Workspace& workspace,
                   SampleObserver* observer, StopToken stop) {
  return SimulateResolved(model, numerics, ResolveRun(model, numerics), workspace, observer, stop);
}

namespace {

static_assert(kMaxStepHalvings == 5, "the message below says 1/32 = 2^-kMaxStepHalvings");
constexpr const char* kUnstableAtEveryStep =
    "the fixed-step integrator is unstable at every step down to 1/32 of the configured one; use "
    "simulation.integrator: cvode";

// SimulateResolved but for its saturation rerun: the fixed step's halving and auto's fallback.
RunResult SimulateWithRetries(const Model& model, const SimulationParams& numerics,
                              const SimulationParams& resolved, Workspace& workspace,
                              SampleObserver* observer, StopToken stop) {
  SimulationParams attempt = resolved;
  if (model.disturbance.held && attempt.integrator != IntegratorKind::kRk4) {
    RunResult refused;  // Validate refuses such a scenario; a model built by hand gets this
    refused.status = RunStatus::kFailed;
    refused.reason = "held noise needs the fixed-step rk4 integrator";
    refused.metrics = Metrics{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
    return refused;
  }
  double* step = FixedStep(attempt);
  // A fixed step the user chose outside RK4's stability region at hover is halved first: with the
  // rotors bounded (or floored at 0) an unstable step need not blow up, and so need not show.
  int halvings = 0;
  if (step != nullptr && numerics.integrator != IntegratorKind::kAuto) {
    const double radius = HoverSpectrum(model).Radius();
    const auto unstable = [&] { return (*step) * radius > kRk4StableStepRadius; };
    for (; halvings < kMaxStepHalvings && unstable(); ++halvings) *step /= 2.0;
    if (unstable()) {
      RunResult refused;
      refused.status = RunStatus::kIntegrationFailed;
      refused.reason = kUnstableAtEveryStep;
      refused.metrics = Metrics{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
      refused.step = *step;
      refused.halvings = halvings;
      return refused;
    }
  }
  RunResult result = SimulateOnce(model, attempt, workspace, observer, stop);
  if (step == nullptr) return result;
  result.step = *step;
  result.halvings = halvings;
  // Not diverged (or tilted), or so in its initial state (no step was taken): nothing to retry.
  if (!IsDeparture(result.status) || result.samples == 0) return result;
  // A step-doubling check, run only when the fixed step ends a run diverged (docs/design.md).
  DepartureRetry retry(result, halvings);
  while (retry.More()) {
    *step = retry.NextStep();  // still divides the output step and the horizon
    if (observer != nullptr) observer->Restart();
    if (retry.Take(SimulateOnce(model, attempt, workspace, observer, stop), numerics.output_step)) {
      return retry.result();
    }
  }
  // `auto` is the tool's choice, not the user's: it falls back to the stiff path's BDF, which
  // held noise alone cannot take (docs/performance.md, "The verdict guard").
  if (numerics.integrator == IntegratorKind::kAuto && !model.disturbance.fixed_step) {
    if (observer != nullptr) observer->Restart();
    RunResult bdf = SimulateOnce(model, StiffNumerics(numerics, model.leader.rotor_limits),
                                 workspace, observer, stop);
    bdf.stats.steps += retry.total().steps;
    bdf.stats.rhs_evals += retry.total().rhs_evals;
    bdf.halvings = kMaxStepHalvings;
    return bdf;
  }
  return retry.Failed();
}

}  // namespace

bool DepartureRetry::Take(const RunResult& attempt, double output_step) {
  const double previous_end = result_.end_time, previous_step = result_.step;
  ++halving_;
  result_ = attempt;
  total_.steps += attempt.stats.steps;
  total_.rhs_evals += attempt.stats.rhs_evals;
  total_.jacobian_evals += attempt.stats.jacobian_evals;
  total_.linear_setups += attempt.stats.linear_setups;
  total_.jacobian_rhs_evals += attempt.stats.jacobian_rhs_evals;
  result_.stats = total_;
  result_.step = previous_step / 2.0;
  result_.halvings = halving_;
  if (!IsDeparture(result_.status)) return true;
  // The closed loop's own divergence happens at a time of its own, whatever the step; one in the
  // first few steps tells nothing, so the step is halved again.
  const double tolerance = std::max(0.05 * previous_end, 2.0 * previous_step + output_step);
  return previous_end >= 20.0 * previous_step &&
         std::abs(result_.end_time - previous_end) <= tolerance;  // physical
}

RunResult DepartureRetry::Failed() const {
  RunResult r = result_;
  r.status = RunStatus::kIntegrationFailed;
  r.reason = kUnstableAtEveryStep;
  return r;
}

RunResult SimulateResolved(const Model& model, const SimulationParams& numerics,
                           const SimulationParams& resolved, Workspace& workspace,
                           SampleObserver* observer, StopToken stop) {
  RunResult result = SimulateWithRetries(model, numerics, resolved, workspace, observer, stop);
  // `auto`'s explicit dense path was chosen for a smooth right-hand side; where a rotor command
  // saturated, the reference integrates the kinks (docs/performance.md, "The verdict guard").
  // So does it where the stiff path's loose BDF gave up.
  const bool stiff_bdf_failed = result.status == RunStatus::kFailed &&
                                resolved.integrator == IntegratorKind::kCvode &&
                                resolved.rtol != kReferenceRtol;
  if (numerics.integrator == IntegratorKind::kAuto && (result.saturated || stiff_bdf_failed) &&
      result.status != RunStatus::kStopped && !model.disturbance.fixed_step) {
    if (observer != nullptr) observer->Restart();
    RunResult reference =
        SimulateOnce(model, ReferenceNumerics(model, numerics), workspace, observer, stop);
    reference.stats.steps += result.stats.steps;
    reference.stats.rhs_evals += result.stats.rhs_evals;
    reference.saturated = result.saturated;
    return reference;
  }
  return result;
}

std::vector<double> StateAtSample(const Model& model, const SimulationParams& numerics,
                                  std::size_t k) {
  class Grab final : public SampleObserver {
   public:
    Grab(std::size_t wanted, std::vector<double> initial)
        : wanted_(wanted), x_(std::move(initial)) {}
    void OnSample(std::size_t i, double, std::span<const double> s) override {
      if (i == wanted_) {
        std::copy(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(x_.size()), x_.begin());
      }
    }
    std::vector<double> take() { return std::move(x_); }

   private:
    std::size_t wanted_;
    std::vector<double> x_;
  };
  std::vector<double> initial(model.layout->size());
  InitialState(model, initial);
  Grab grab(k, std::move(initial));
  Workspace workspace;
  Simulate(model, numerics, workspace, &grab);
  return grab.take();
}

}  // namespace tandemtune
