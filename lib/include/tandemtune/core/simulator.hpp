// One closed-loop run (docs/model.md §5): integrate the model over the horizon, deliver the state
// at every output sample t_k = k·Δt_out, compute the Err_z metrics and detect divergence.
//
//   const Model model = BuildModel(scenario);
//   Workspace workspace;                    // one per thread, reused across runs
//   RunResult run = Simulate(model, scenario.simulation, workspace);
//   if (run.status == RunStatus::kOk) use(run.metrics.peak_abs);
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "tandemtune/core/model.hpp"
#include "tandemtune/core/run_numerics.hpp"
#include "tandemtune/core/run_status.hpp"
#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/stop.hpp"

namespace tandemtune {

template <class P>
struct DisturbanceInputsT;
class BatchKernel;
using DisturbanceInputs = DisturbanceInputsT<double>;

/// Err_z = z_L − z_F over the output samples k = 1 … T/Δt_out (docs/model.md §5). NaN unless the
/// run is ok.
struct Metrics {
  double peak_abs;     ///< max |Err_z|, the default figure of merit [m]
  double max;          ///< largest Err_z (signed) [m]
  double min;          ///< smallest Err_z (signed) [m]
  double rms;          ///< root of the mean of the sample squares [m]
  double iae;          ///< ∫|Err_z| dt over [0, T], trapezoid rule [m·s]
  double final_value;  ///< Err_z(T) [m]
  /// With tuning.effort_weight > 0 (docs/robust.md): the RMS over the samples k = 1 … N of the
  /// follower's four rotor-speed rates (ω_i(t_k) − ω_i(t_{k−1}))/Δt_out [rpm/s]; NaN otherwise.
  double effort = std::numeric_limits<double>::quiet_NaN();
  /// With the effort: the largest of those rates, |ω_i(t_k) − ω_i(t_{k−1})|/Δt_out [rpm/s].
  double peak_rotor_rate = std::numeric_limits<double>::quiet_NaN();
  /// With tuning.tilt_weight > 0 (docs/model.md §5): the largest |tilt| of the beam from the
  /// horizontal over the samples [rad]; NaN otherwise.
  double tilt = std::numeric_limits<double>::quiet_NaN();
  /// The growth of the error's envelope at the end of the horizon (docs/model.md §12): peak
  /// |Err_z| over the samples of the last quarter of the horizon, (3N/4, N], divided by the peak
  /// over the quarter before, (N/2, 3N/4] [-]; NaN with fewer than 8 samples or a zero peak there.
  double growth = std::numeric_limits<double>::quiet_NaN();
  /// The peak |Err_z| of the last quarter itself [m].
  double tail_peak = std::numeric_limits<double>::quiet_NaN();

  /// The signed extreme of largest magnitude (max or min) [m].
  double dominant_extreme() const { return (max >= -min) ? max : min; }
  /// The scalar a run is tuned by.
  double Get(MetricKind kind) const;
  /// The run's objective: Get(tuning.metric) + tuning.effort_weight · effort (docs/robust.md).
  double Objective(const TuningParams& tuning) const;
};

/// Whether the objective weighs more than the tuning metric (an effort or tilt weight, or a metric
/// weight other than 1), so that the objective and the error differ (docs/model.md §5, (M56)).
inline bool HasWeights(const TuningParams& t) {
  return t.effort_weight > 0.0 || t.tilt_weight > 0.0 || t.metric_weight != 1.0;
}

/// How a metric is named in headings and sentences ("peak |Err_z|", "RMS of Err_z", "IAE of
/// Err_z", "|final Err_z|") and its unit ("m", or "m*s" for the IAE).
const char* MetricLabel(MetricKind kind);
const char* MetricUnit(MetricKind kind);
/// The tuning metric as the objective aggregates it, for axes, headers and sentences: "peak
/// |Err_z|" (nominal), "mean peak |Err_z| of the samples", "95th percentile of peak |Err_z| over
/// the samples", "worst peak |Err_z| of the samples", "CVaR 0.9 of peak |Err_z| (the mean of the
/// worst 10 % of the samples)".
std::string AggregatedMetricLabel(const TuningParams& tuning);

struct IntegratorStats {
  long steps = 0;      ///< accepted integrator steps
  long rhs_evals = 0;  ///< right-hand-side evaluations (CVODE: besides its difference quotients)
  long jacobian_evals = 0;      ///< CVODE BDF: Jacobians formed
  long linear_setups = 0;       ///< CVODE BDF: Newton matrices factored
  long jacobian_rhs_evals = 0;  ///< CVODE BDF: right-hand sides of the difference quotients
};

struct RunResult {
  RunStatus status = RunStatus::kFailed;
  const char* reason = "";  ///< why a run is not ok (static text); "" when ok
  std::size_t samples = 0;  ///< output samples delivered, t = 0 included
  double end_time = 0.0;    ///< time of the last delivered sample [s]
  Metrics metrics{};
  IntegratorStats stats;  ///< of every attempt together
  /// A fixed-step integrator's step that gave this result [s] (0 for CVODE), and how many times it
  /// was halved after the configured step went unstable.
  double step = 0.0;
  int halvings = 0;
  /// A rotor command was saturated at a step end of the dense-output RK4 (RotorSaturated): with
  /// `integrator: auto` such a run is integrated again by the reference.
  bool saturated = false;
};

/// Receives the state at every output sample, t = 0 included, in time order.
class SampleObserver {
 public:
  virtual ~SampleObserver() = default;
  virtual void OnSample(std::size_t k, double t, std::span<const double> state) = 0;
  /// The run starts again from t = 0 (a retry at a smaller step): forget the samples so far.
  virtual void Restart() {}
};

/// The SUNDIALS version the core was built with ("6.4.1").
const char* SundialsVersion();

/// ẋ = f(x) of the model's composed closed loop (closed_loop.hpp); the one right-hand side every
/// integrator calls. x and dx hold model.layout->size() values. `held`: a disturbed sample's
/// values over the current output interval (docs/model.md §11), from the run's SampleSink.
void EvaluateDerivatives(const Model& model, const double* x, double* dx,
                         const DisturbanceInputs* held = nullptr);

/// Per-thread scratch for runs: integrator buffers and the CVODE memory, created once and reused,
/// so a run allocates nothing. Not shareable between threads; one Model may be shared.
class Workspace {
 public:
  Workspace();
  ~Workspace();
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;

  class Integrator;  // the interface every integrator implements (integrators.hpp)
  Integrator& GetIntegrator(IntegratorKind kind);
  /// This thread's lock-step kernel (batch.hpp), made on first use; nullptr without one.
  BatchKernel* GetBatchKernel();

 private:
  std::unique_ptr<BatchKernel> batch_;
  bool batch_made_ = false;
  std::array<std::unique_ptr<Integrator>, kIntegratorKinds> integrators_;  // made on first use
};

/// The full state at output sample k of a run (e.g. a state in the middle of the climb, for
/// benchmarks of the right-hand side); the initial state if the run ends before it.
std::vector<double> StateAtSample(const Model& model, const SimulationParams& numerics,
                                  std::size_t k);

/// Runs the closed loop from InitialState(model) with the integrator and steps of `numerics`
/// (which must have passed Validate as part of a Scenario). Never throws on divergence or solver
/// failure: the status says so and the metrics are NaN.
///
/// A numerical failure is not a physical one: when a fixed-step integrator (rk4, rk4_dense) ends a
/// run diverged, the run is repeated with the step halved, up to kMaxStepHalvings times. A retry
/// that reaches the horizon gives the result; one that diverges at the same time as the previous
/// attempt (within 5 % or two steps) shows the divergence is the closed loop's own, and the run is
/// diverged; if every step down to the smallest diverges at shifting times, the status is
/// kIntegrationFailed. The observer is told to Restart before each retry. `stop` is polled between
/// output samples (and by CVODE at every right-hand side); once it asks, the run ends with status
/// kStopped.
RunResult Simulate(const Model& model, const SimulationParams& numerics, Workspace& workspace,
                   SampleObserver* observer = nullptr, StopToken stop = {});

/// How many times Simulate halves an unstable fixed step (30 ms → 0.94 ms for rk4_dense).
inline constexpr int kMaxStepHalvings = 5;
/// h ρ beyond which a fixed RK4 step the user chose is halved before the run: inside the
/// method's stability region (2.78 on the real axis, 2.83 on the imaginary one) with a margin.
inline constexpr double kRk4StableStepRadius = 2.5;

}  // namespace tandemtune
