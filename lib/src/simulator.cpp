#include "tandemtune/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "tandemtune/batch.hpp"
#include "tandemtune/disturbance.hpp"
#include "tandemtune/dynamics.hpp"
#include "tandemtune/integrators.hpp"

namespace tandemtune {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Checks divergence (docs/model.md §5), forwards the sample to the observer and accumulates the
// Err_z metrics over k = 1 … N (t = 0 excluded from all but the IAE trapezoid, which starts at t =
// 0).
class MetricSink final : public SampleSink {
 public:
  MetricSink(const Model& model, double output_step, SampleObserver* observer, StopToken stop)
      : model_(model),
        output_step_(output_step),
        observer_(observer),
        stop_(stop),
        components_{model.layout->leader_height(),
                    model.layout->follower_height(),
                    model.layout->follower() + vehicle_state::kRotor,
                    model.layout->follower() + vehicle_state::kRotor + 1,
                    model.layout->follower() + vehicle_state::kRotor + 2,
                    model.layout->follower() + vehicle_state::kRotor + 3},
        vehicles_{model.layout->leader(), model.layout->follower()},
        coupling_checks_(model.layout->Block("coupling").size > 0) {
    if (model.disturbance.held) noise_.Reset(model.disturbance);
  }

  const DisturbanceInputs* Inputs() const override {
    return model_.disturbance.held ? &noise_.inputs() : nullptr;
  }

  std::span<const std::size_t> SampleComponents() const override {
    // The metric reads z_L and z_F (and the follower's rotors for the effort); an observer wants
    // everything.
    if (observer_ != nullptr || model_.track_tilt) return {};  // the tilt reads whole states
    return std::span(components_, model_.track_effort ? 6 : 2);
  }

  bool StopRequested() const override { return stop_.stop_requested(); }

  bool CheckState(std::span<const double> x) override {
    if (stop_.stop_requested()) {
      stopped_ = true;
      return false;
    }
    if (const char* why = DivergenceReason(x)) {
      reason_ = why;
      return false;
    }
    return true;
  }

  bool OnSample(std::size_t k, double t, std::span<const double> x) override {
    if (stop_.stop_requested()) {
      stopped_ = true;
      return false;
    }
    if (observer_ != nullptr) observer_->OnSample(k, t, x);
    ++samples_;
    end_time_ = t;
    const double err = x[components_[0]] - x[components_[1]];
    const double abs_err = std::abs(err);
    if (k > 0) {
      peak_ = std::max(peak_, abs_err);
      max_ = std::max(max_, err);
      min_ = std::min(min_, err);
      sum_squares_ += err * err;
      iae_ += 0.5 * (previous_abs_ + abs_err) * output_step_;
      ++count_;
      if (model_.track_effort) {  // docs/robust.md: the follower's rotor-speed rates
        for (std::size_t i = 2; i < 6; ++i) {
          const double d = (x[components_[i]] - previous_rotor_[i - 2]) / output_step_;
          effort_squares_ += d * d;
        }
      }
    }
    previous_abs_ = abs_err;
    final_ = err;
    if (model_.track_effort) {
      for (std::size_t i = 2; i < 6; ++i) previous_rotor_[i - 2] = x[components_[i]];
    }
    if (model_.track_tilt) tilt_ = std::max(tilt_, std::abs(BeamTilt(model_, x)));
    if (model_.disturbance.held) noise_.Advance(k);  // the values held over [t_k, t_{k+1})
    return true;
  }

  // docs/model.md §5: non-finite state, |φ| or |θ| at the limit, or a position outside the box.
  const char* DivergenceReason(std::span<const double> x) const {
    namespace vs = vehicle_state;
    for (double v : x) {
      if (!std::isfinite(v)) return "a state became non-finite";
    }
    for (std::size_t vehicle : vehicles_) {
      for (std::size_t i = 0; i < 2; ++i) {
        if (std::abs(x[vehicle + vs::kEuler + i]) >= model_.divergence_angle) {
          return "roll or pitch reached the divergence angle";
        }
      }
      for (std::size_t i = 0; i < 3; ++i) {
        if (std::abs(x[vehicle + vs::kPos + i]) > model_.divergence_half_width) {
          return "a position left the divergence box";
        }
      }
    }
    return coupling_checks_ ? CouplingDivergence(model_, x) : nullptr;
  }

  const char* reason() const { return reason_; }
  bool stopped() const { return stopped_; }
  std::size_t samples() const { return samples_; }
  double end_time() const { return end_time_; }

  Metrics metrics() const {
    Metrics m;
    m.peak_abs = peak_;
    m.max = max_;
    m.min = min_;
    m.rms = count_ > 0 ? std::sqrt(sum_squares_ / static_cast<double>(count_)) : kNaN;
    m.iae = iae_;
    m.final_value = final_;
    if (model_.track_effort && count_ > 0) {
      m.effort = std::sqrt(effort_squares_ / static_cast<double>(4 * count_));
    }
    if (model_.track_tilt) m.tilt = tilt_;
    return m;
  }

 private:
  const Model& model_;
  double output_step_;
  SampleObserver* observer_;
  StopToken stop_;
  std::size_t components_[6];   // z_L, z_F, the follower's four rotor speeds
  std::size_t vehicles_[2];     // the vehicles' blocks
  bool coupling_checks_;        // the coupling has states, and rules of its own for them
  DisturbanceGenerator noise_;  // a sample's held noise (docs/model.md §11)
  bool stopped_ = false;
  const char* reason_ = nullptr;
  std::size_t samples_ = 0;
  double end_time_ = 0.0;
  double peak_ = 0.0;
  double max_ = -std::numeric_limits<double>::infinity();
  double min_ = std::numeric_limits<double>::infinity();
  double sum_squares_ = 0.0;
  double iae_ = 0.0;
  double effort_squares_ = 0.0;
  double tilt_ = 0.0;
  double previous_rotor_[4] = {0.0, 0.0, 0.0, 0.0};
  double previous_abs_ = 0.0;
  double final_ = kNaN;
  std::size_t count_ = 0;
};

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

void EvaluateDerivatives(const Model& model, const double* x, double* dx,
                         const DisturbanceInputs* held) {
  dynamics::WithLoop(model.system,
                     [&](auto loop) { decltype(loop)::Derivatives(model, x, dx, held); });
}

Workspace::Workspace() = default;
Workspace::~Workspace() = default;

Workspace::Integrator& Workspace::GetIntegrator(IntegratorKind kind) {
  switch (kind) {
    case IntegratorKind::kCvode:
      if (!cvode_) cvode_ = MakeCvodeIntegrator();
      return *cvode_;
    case IntegratorKind::kRk4Dense:
    case IntegratorKind::kAuto:  // resolved before (ResolveIntegrator); never reaches here
      if (!rk4_dense_) rk4_dense_ = MakeRk4DenseIntegrator();
      return *rk4_dense_;
    case IntegratorKind::kDp5:
      if (!dp5_) dp5_ = MakeDp5Integrator(false);
      return *dp5_;
    case IntegratorKind::kDopri5:
      if (!dopri5_) dopri5_ = MakeDp5Integrator(true);
      return *dopri5_;
    case IntegratorKind::kDirk:
      if (!dirk_) dirk_ = MakeArkodeIntegrator();
      return *dirk_;
    case IntegratorKind::kRk4:
      break;
  }
  if (!rk4_) rk4_ = MakeRk4Integrator();
  return *rk4_;
}

namespace {

RunResult SimulateOnce(const Model& model, const SimulationParams& numerics, Workspace& workspace,
                       SampleObserver* observer, StopToken stop) {
  std::array<double, kMaxStateSize> buffer{};
  std::span<double> state(buffer.data(), model.layout->size());
  InitialState(model, state);

  MetricSink sink(model, numerics.output_step, observer, stop);
  const IntegrationOutcome outcome =
      workspace.GetIntegrator(numerics.integrator).Integrate(model, numerics, state, sink);

  RunResult result;
  result.stats = outcome.stats;
  result.samples = sink.samples();
  result.end_time = sink.end_time();
  // A solver that gives up between two samples may have been chasing a state that already left the
  // valid region (CVODE leaves its last reached state in `state`): that is divergence, not failure.
  if (sink.reason() == nullptr &&
      (sink.stopped() || (outcome.solver_failed && stop.stop_requested()))) {
    result.status = RunStatus::kStopped;
    result.reason = "stopped on request";
    result.metrics = Metrics{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
    return result;
  }
  const char* diverged = sink.reason();
  if (diverged == nullptr && outcome.rhs_non_finite) diverged = "a state became non-finite";
  if (diverged == nullptr && outcome.solver_failed) diverged = sink.DivergenceReason(state);
  if (diverged != nullptr) {
    result.status = RunStatus::kDiverged;
    result.reason = diverged;
  } else if (outcome.solver_failed) {
    result.status = RunStatus::kFailed;
    result.reason = outcome.message;
  } else {
    result.status = RunStatus::kOk;
    result.metrics = sink.metrics();
    return result;
  }
  result.metrics = Metrics{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
  return result;
}

// The step of a fixed-step integrator; nullptr for CVODE.
double* FixedStep(SimulationParams& numerics) {
  switch (numerics.integrator) {
    case IntegratorKind::kRk4:
      return &numerics.rk4_step;
    case IntegratorKind::kRk4Dense:
    case IntegratorKind::kDp5:
      return &numerics.dense_step;
    case IntegratorKind::kCvode:
    case IntegratorKind::kAuto:
    case IntegratorKind::kDopri5:
    case IntegratorKind::kDirk:
      break;
  }
  return nullptr;
}

}  // namespace

SimulationParams ResolveRun(const Model& model, const SimulationParams& numerics) {
  SimulationParams r =
      ResolveIntegrator(numerics, model.leader.rotor_limits, model.disturbance.fixed_step);
  if (numerics.integrator != IntegratorKind::kAuto || numerics.coupling != Coupling::kPhysical ||
      numerics.stiff_method != StiffMethod::kExplicit || r.integrator != IntegratorKind::kCvode) {
    return r;  // not the stiff path (held noise resolved to rk4 already)
  }
  std::array<double, kMaxStateSize> x{};
  const std::span<double> state(x.data(), model.layout->size());
  InitialState(model, state);
  const double rho = SpectralRadiusEstimate(model, state);
  if (!(rho > 0.0) || !std::isfinite(rho)) return r;
  const double h = std::min(numerics.dense_step, numerics.stiff_step_factor / rho);
  if (h < numerics.stiff_min_step) return r;
  constexpr double kMultiple = 16.0;
  const double steps = kMultiple * std::ceil(numerics.horizon / h / kMultiple);
  r.integrator = IntegratorKind::kRk4Dense;
  r.dense_step = numerics.horizon / steps;
  return r;
}

RunResult Simulate(const Model& model, const SimulationParams& numerics, Workspace& workspace,
                   SampleObserver* observer, StopToken stop) {
  return SimulateResolved(model, numerics, ResolveRun(model, numerics), workspace, observer, stop);
}

RunResult SimulateResolved(const Model& model, const SimulationParams& numerics,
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
  RunResult result = SimulateOnce(model, attempt, workspace, observer, stop);
  if (step == nullptr) return result;
  result.step = *step;
  // Not diverged, or diverged in its initial state (no step was taken): nothing to retry.
  if (result.status != RunStatus::kDiverged || result.samples == 0) return result;
  // A step-doubling check, run only when the fixed step ends a run diverged (docs/design.md).
  IntegratorStats total = result.stats;
  for (int halving = 1; halving <= kMaxStepHalvings; ++halving) {
    const double previous_end = result.end_time, previous_step = *step;
    *step = previous_step / 2.0;  // still divides the output step and the horizon
    if (observer != nullptr) observer->Restart();
    result = SimulateOnce(model, attempt, workspace, observer, stop);
    total.steps += result.stats.steps;
    total.rhs_evals += result.stats.rhs_evals;
    total.jacobian_evals += result.stats.jacobian_evals;
    total.linear_setups += result.stats.linear_setups;
    total.jacobian_rhs_evals += result.stats.jacobian_rhs_evals;
    result.stats = total;
    result.step = *step;
    result.halvings = halving;
    if (result.status != RunStatus::kDiverged) return result;
    // The closed loop's own divergence happens at a time of its own, whatever the step; one in the
    // first few steps tells nothing, so the step is halved again.
    const double tolerance =
        std::max(0.05 * previous_end, 2.0 * previous_step + numerics.output_step);
    if (previous_end >= 20.0 * previous_step &&
        std::abs(result.end_time - previous_end) <= tolerance) {
      return result;  // physical
    }
  }
  result.status = RunStatus::kIntegrationFailed;
  result.reason =
      "the fixed-step integrator is unstable at every step down to 1/32 of the configured one; use "
      "simulation.integrator: cvode";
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
