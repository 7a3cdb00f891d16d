// One closed-loop run (issue 2, SPEC §5): integrate the model over the horizon, deliver the state
// at every output sample t_k = k·Δt_out, compute the Err_z metrics and detect divergence.
//
//   const Model model = BuildModel(scenario);
//   Workspace workspace;                    // one per thread, reused across runs
//   RunResult run = Simulate(model, scenario.simulation, workspace);
//   if (run.status == RunStatus::kOk) use(run.metrics.peak_abs);
#pragma once

#include <cstddef>
#include <memory>
#include <span>

#include "tandemtune/model.hpp"
#include "tandemtune/scenario.hpp"
#include "tandemtune/stop.hpp"

namespace tandemtune {

/// kStopped: the caller's StopToken asked to stop before the horizon; such a run is never a result.
enum class RunStatus { kOk, kDiverged, kFailed, kStopped };
const char* ToString(RunStatus status);  // "ok", "diverged", "failed", "stopped"

/// Err_z = z_L − z_F over the output samples k = 1 … T/Δt_out (SPEC §5). NaN unless the run is ok.
struct Metrics {
  double peak_abs;     ///< max |Err_z|, the default figure of merit [m]
  double max;          ///< largest Err_z (signed) [m]
  double min;          ///< smallest Err_z (signed) [m]
  double rms;          ///< root of the mean of the sample squares [m]
  double iae;          ///< ∫|Err_z| dt over [0, T], trapezoid rule [m·s]
  double final_value;  ///< Err_z(T) [m]

  /// The signed extreme of largest magnitude (max or min) [m].
  double dominant_extreme() const { return (max >= -min) ? max : min; }
  /// The scalar a run is tuned by.
  double Get(MetricKind kind) const;
};

struct IntegratorStats {
  long steps = 0;      ///< accepted integrator steps
  long rhs_evals = 0;  ///< right-hand-side evaluations
};

struct RunResult {
  RunStatus status = RunStatus::kFailed;
  const char* reason = "";  ///< why a run is not ok (static text); "" when ok
  std::size_t samples = 0;  ///< output samples delivered, t = 0 included
  double end_time = 0.0;    ///< time of the last delivered sample [s]
  Metrics metrics{};
  IntegratorStats stats;
};

/// Receives the state at every output sample, t = 0 included, in time order.
class SampleObserver {
 public:
  virtual ~SampleObserver() = default;
  virtual void OnSample(std::size_t k, double t, std::span<const double> state) = 0;
};

/// The SUNDIALS version the core was built with ("6.4.1").
const char* SundialsVersion();

/// Number of states of a coupling (50 for the paper coupling).
std::size_t StateSize(Coupling coupling);

/// ẋ = f(x) for the model's coupling; the one right-hand side every integrator calls.
void EvaluateDerivatives(const Model& model, const double* x, double* dx);

/// Per-thread scratch for runs: integrator buffers and the CVODE memory, created once and reused,
/// so a run allocates nothing. Not shareable between threads; one Model may be shared.
class Workspace {
 public:
  Workspace();
  ~Workspace();
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;

  class Integrator;  // the interface both integrators implement (integrators.hpp)
  Integrator& GetIntegrator(IntegratorKind kind);

 private:
  std::unique_ptr<Integrator> rk4_;
  std::unique_ptr<Integrator> cvode_;
  std::unique_ptr<Integrator> rk4_dense_;
};

/// The full state at output sample k of a run (e.g. a state in the middle of the climb, for
/// benchmarks of the right-hand side); the initial state if the run ends before it.
PaperState StateAtSample(const Model& model, const SimulationParams& numerics, std::size_t k);

/// Runs the closed loop from InitialState(model) with the integrator and steps of `numerics`
/// (which must have passed Validate as part of a Scenario). Never throws on divergence or solver
/// failure: the status says so and the metrics are NaN. `stop` is polled between output samples
/// (and by CVODE at every right-hand side); once it asks, the run ends with status kStopped.
RunResult Simulate(const Model& model, const SimulationParams& numerics, Workspace& workspace,
                   SampleObserver* observer = nullptr, StopToken stop = {});

}  // namespace tandemtune
