// The integrator interface behind Simulate (docs/model.md §5), which every integrator of the table
// in run_numerics.cpp implements (rk4, rk4_dense, dp5, dopri5, cvode, dirk), each delivering the
// state at every output sample t_k = k·Δt_out.
#pragma once

#include <algorithm>
#include <cstddef>
#include <memory>
#include <span>

#include "tandemtune/core/simulator.hpp"

namespace tandemtune {

/// What an integrator reports to: divergence checks of full states, and the output samples.
class SampleSink {
 public:
  /// The state components OnSample reads; empty means all. A dense-output integrator interpolates
  /// only these.
  virtual std::span<const std::size_t> SampleComponents() const = 0;
  /// Checks a full state for divergence (docs/model.md §5), at every sample of a fixed-step or
  /// CVODE run and at every step end of a dense-output one; returning false stops the integration.
  virtual bool CheckState(std::span<const double> state) = 0;
  /// Called at every output sample t_k = k·Δt_out (t = 0 included), in time order, after the
  /// CheckState of the same or an enclosing step; returning false stops the integration.
  virtual bool OnSample(std::size_t k, double t, std::span<const double> state) = 0;
  /// True once the caller asked to stop; an integrator that takes many internal steps between two
  /// samples (CVODE) polls it there too.
  virtual bool StopRequested() const { return false; }
  /// The disturbance values held over the interval that starts at the last OnSample (docs/model.md
  /// §11), for every right-hand side until the next one; nullptr without held noise. The pointer
  /// stays valid for the run.
  virtual const DisturbanceInputs* Inputs() const { return nullptr; }
  /// Told at a step end of a dense-output integrator that a rotor's command was saturated there
  /// (RotorSaturated): the step may not resolve the kink.
  virtual void OnSaturation() {}

 protected:
  ~SampleSink() = default;
};

/// Whether a rotor command of either vehicle sits at its floor (0, or rotor_min with bounds) or at
/// rotor_max, recovered from a state x and its derivative dx: ω_cmd = ω + τ_m ω̇ (M8), within
/// 1e-6 rpm. Saturation puts a kink in the right-hand side, which a long explicit step does not
/// resolve (docs/performance.md, "The verdict guard").
bool RotorSaturated(const Model& model, const double* x, const double* dx);

/// Why state x has left the valid region (docs/model.md §5: non-finite, |φ| or |θ| at the limit,
/// a position outside the box; the coupling's own rules, §9 and §12), or no departure: the test
/// of every scalar run's sink at each sample, and the batch kernel's for a lane it stops.
Departure StateDeparture(const Model& model, std::span<const double> x);

/// The step-doubling check of a fixed-step run that departed, diverged or tilted
/// (docs/design.md): the run is made again at half the step until it does not depart, or departs
/// at about the same time (physical), at most kMaxStepHalvings times. SimulateResolved makes the
/// attempts one run at a time, SimulateEach a batch of runs' attempts together; the decisions are
/// these.
class DepartureRetry {
 public:
  /// After `first`, made at first.step with `halvings` halvings already.
  DepartureRetry(const RunResult& first, int halvings)
      : result_(first), total_(first.stats), halving_(halvings) {}
  /// Whether another attempt is to be made, and at which step.
  bool More() const { return halving_ < kMaxStepHalvings; }
  double NextStep() const { return result_.step / 2.0; }
  /// Takes the attempt made at NextStep(); true when it is the run's result (result()).
  bool Take(const RunResult& attempt, double output_step);
  /// The last attempt, with every attempt's counters.
  const RunResult& result() const { return result_; }
  const IntegratorStats& total() const { return total_; }
  /// The run's result when no attempt settled it: the step is unstable at every halving.
  RunResult Failed() const;

 private:
  RunResult result_;
  IntegratorStats total_;
  int halving_;
};

/// What an integrator reports besides the samples.
struct IntegrationOutcome {
  bool solver_failed = false;   ///< the integrator could not continue
  bool rhs_non_finite = false;  ///< ... because the right-hand side became non-finite
  const char* message = "";     ///< static text naming the solver's failure
  IntegratorStats stats;
};

class Workspace::Integrator {
 public:
  virtual ~Integrator() = default;
  /// Integrates from `state` over numerics.horizon; `state` ends as the last state reached (also
  /// when the solver fails).
  virtual IntegrationOutcome Integrate(const Model& model, const SimulationParams& numerics,
                                       std::span<double> state, SampleSink& sink) = 0;
};

/// The integrator of this kind (run_numerics.cpp's table); nullptr for auto.
std::unique_ptr<Workspace::Integrator> MakeIntegrator(IntegratorKind kind);
std::unique_ptr<Workspace::Integrator> MakeRk4Integrator();
std::unique_ptr<Workspace::Integrator> MakeCvodeIntegrator();
std::unique_ptr<Workspace::Integrator> MakeRk4DenseIntegrator();
/// Dormand–Prince 5(4) (dopri.cpp): at the fixed dense_step, or `adaptive` at rtol/atol.
std::unique_ptr<Workspace::Integrator> MakeDp5Integrator(bool adaptive);
/// ARKODE's DIRK (arkode.cpp).
std::unique_ptr<Workspace::Integrator> MakeArkodeIntegrator();

/// Largest state vector of any coupling; integrators size their buffers by it.
inline constexpr std::size_t kMaxStateSize = 128;

/// Simulate with its numerics already resolved (`resolved` = ResolveRun(model, numerics)), for a
/// caller that has resolved them: the stiff path's spectral radius is estimated once per run.
RunResult SimulateResolved(const Model& model, const SimulationParams& numerics,
                           const SimulationParams& resolved, Workspace& workspace,
                           SampleObserver* observer, StopToken stop);

/// The samples of one step of h from t0: for k, k+1, … with t_k = k·Δt_out in (t0, t0 + h] (all
/// remaining ones when `last`), at(k, t_k, s) with s = (t_k − t0)/h ∈ (0, 1]; advances k. False
/// once `at` returns false. Every dense-output integrator and the batch kernel sample this way.
template <class At>
bool ForEachSample(double t0, double h, bool last, double output_step, std::size_t outputs,
                   std::size_t& k, At&& at) {
  const double t1 = t0 + h;
  for (; k <= outputs; ++k) {
    const double t = static_cast<double>(k) * output_step;
    if (t > t1 * (1.0 + 1e-12) && !last) break;
    if (!at(k, t, std::min(1.0, (t - t0) / h))) return false;
  }
  return true;
}

/// The cubic Hermite basis at s ∈ [0, 1]: x(s) = h00 x0 + h10 h f0 + h01 x1 + h11 h f1.
struct HermiteBasis {
  double h00, h10, h01, h11;
  explicit HermiteBasis(double s) {
    const double s2 = s * s, s3 = s2 * s;
    h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s;
    h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  }
};

/// Dense output between two step ends (t0, x0, f0) and (t0 + h, x1, f1) by cubic Hermite
/// interpolation, O(h⁴) like RK4 itself, of only the components the sink reads (`wanted`, its
/// SampleComponents(); all when empty). Advances k; false once the sink asks to stop.
inline bool HermiteSamples(double t0, double h, const double* x0, const double* f0,
                           const double* x1, const double* f1, bool last, double output_step,
                           std::size_t outputs, std::size_t& k, std::span<double> sample,
                           std::span<const std::size_t> wanted, SampleSink& sink) {
  return ForEachSample(
      t0, h, last, output_step, outputs, k, [&](std::size_t j, double t, double s) {
        const HermiteBasis b(s);
        auto interpolate = [&](std::size_t i) {
          sample[i] = b.h00 * x0[i] + b.h10 * h * f0[i] + b.h01 * x1[i] + b.h11 * h * f1[i];
        };
        if (wanted.empty()) {
          for (std::size_t i = 0; i < sample.size(); ++i) interpolate(i);
        } else {
          for (std::size_t i : wanted) interpolate(i);
        }
        return sink.OnSample(j, t, sample);
      });
}

}  // namespace tandemtune
