// Classical fixed-step Runge–Kutta 4 (docs/model.md §5). The step divides Δt_out, so every output
// sample is a step boundary; sample times are k·Δt_out, never accumulated.
#include <algorithm>
#include <array>
#include <cmath>

#include "tandemtune/core/internal/integrators.hpp"
#include "tandemtune/core/internal/run_steps.hpp"

namespace tandemtune {
namespace {

// The stages of one classical RK4 step (run_steps.hpp's Rk4Step), for rk4 and rk4_dense.
struct Rk4Stages {
  std::array<double, kMaxStateSize> k1{}, k2{}, k3{}, k4{}, tmp{};

  // Advances x by h, given k1 = f(x) already in `k1`: three more evaluations, with the held
  // disturbance values `held` (nullptr: none).
  void Advance(const Model& model, std::span<double> x, double h,
               const DisturbanceInputs* held = nullptr) {
    Rk4Step([&](const double* at, double* dx) { EvaluateDerivatives(model, at, dx, held); },
            x.data(), k1.data(), k2.data(), k3.data(), k4.data(), tmp.data(), x.size(), h);
  }
};

class Rk4Integrator final : public Workspace::Integrator {
 public:
  IntegrationOutcome Integrate(const Model& model, const SimulationParams& numerics,
                               std::span<double> x, SampleSink& sink) override {
    IntegrationOutcome outcome;
    const auto outputs =
        static_cast<std::size_t>(std::llround(numerics.horizon / numerics.output_step));
    const auto substeps = static_cast<long>(std::llround(numerics.output_step / numerics.rk4_step));
    const double h = numerics.output_step / static_cast<double>(substeps);
    if (!sink.CheckState(x) || !sink.OnSample(0, 0.0, x)) return outcome;
    // Held noise changes only at the samples, which are step boundaries: every step of the
    // interval after sample k sees its values (docs/model.md §11).
    const DisturbanceInputs* held = sink.Inputs();
    for (std::size_t k = 1; k <= outputs; ++k) {
      for (long j = 0; j < substeps; ++j) {
        EvaluateDerivatives(model, x.data(), stages_.k1.data(), held);
        stages_.Advance(model, x, h, held);
      }
      outcome.stats.steps += substeps;
      outcome.stats.rhs_evals += 4 * substeps;
      if (!sink.CheckState(x) ||
          !sink.OnSample(k, static_cast<double>(k) * numerics.output_step, x)) {
        break;
      }
    }
    return outcome;
  }

 private:
  Rk4Stages stages_;
};

}  // namespace

std::unique_ptr<Workspace::Integrator> MakeRk4Integrator() {
  return std::make_unique<Rk4Integrator>();
}

}  // namespace tandemtune

namespace tandemtune {
namespace {

// The fast path: classical RK4 with a fixed step larger than Δt_out and cubic Hermite
// dense output from the step ends' states and derivatives. The derivative at a step's end is the
// next step's first stage, so the interpolation costs no extra evaluation. Its error is O(h⁴),
// like RK4's own. Divergence is checked at every step end; at the samples only the components the
// sink reads are interpolated.
class Rk4DenseIntegrator final : public Workspace::Integrator {
 public:
  IntegrationOutcome Integrate(const Model& model, const SimulationParams& numerics,
                               std::span<double> x, SampleSink& sink) override {
    IntegrationOutcome outcome;
    const std::size_t n = x.size();
    const auto steps =
        static_cast<std::size_t>(std::llround(numerics.horizon / numerics.dense_step));
    const double h = numerics.horizon / static_cast<double>(steps);
    const auto outputs =
        static_cast<std::size_t>(std::llround(numerics.horizon / numerics.output_step));
    std::span<double> sample(sample_.data(), n);
    const std::span<const std::size_t> wanted = sink.SampleComponents();
    if (!sink.CheckState(x) || !sink.OnSample(0, 0.0, x)) return outcome;
    std::array<double, kMaxStateSize>& f1 = stages_.k1;  // f at the current step's start, then end
    EvaluateDerivatives(model, x.data(), f1.data());
    ++outcome.stats.rhs_evals;
    std::size_t k = 1;  // the next sample
    for (std::size_t step = 0; step < steps; ++step) {
      const double t0 = static_cast<double>(step) * h;
      std::copy(x.begin(), x.end(), x0_.begin());
      std::copy(f1.begin(), f1.begin() + static_cast<std::ptrdiff_t>(n), f0_.begin());
      stages_.Advance(model, x, h);
      ++outcome.stats.steps;
      outcome.stats.rhs_evals += 3;
      if (!sink.CheckState(x)) return outcome;
      EvaluateDerivatives(model, x.data(), f1.data());  // f(x1): the next step's first stage
      ++outcome.stats.rhs_evals;
      if (RotorSaturated(model, x.data(), f1.data())) sink.OnSaturation();
      // Samples in (t0, t1]: cubic Hermite between (x0, f0) and (x1, f1).
      if (!HermiteSamples(t0, h, x0_.data(), f0_.data(), x.data(), f1.data(), step + 1 == steps,
                          numerics.output_step, outputs, k, sample, wanted, sink)) {
        return outcome;
      }
    }
    return outcome;
  }

 private:
  Rk4Stages stages_;
  std::array<double, kMaxStateSize> x0_{}, f0_{}, sample_{};
};

}  // namespace

bool RotorSaturated(const Model& model, const double* x, const double* dx) {
  constexpr double kTolerance = 1e-6;  // [rpm]
  for (const auto& [vehicle, block] : {std::pair{&model.leader, model.layout->leader()},
                                       std::pair{&model.follower, model.layout->follower()}}) {
    const double floor = vehicle->rotor_limits ? vehicle->rotor_min : 0.0;
    for (std::size_t i = 0; i < 4; ++i) {
      const std::size_t k = block + vehicle_state::kRotor + i;
      const double command = x[k] + dx[k] / vehicle->rotor_rate;
      if (command <= floor + kTolerance) return true;
      if (vehicle->rotor_limits && command >= vehicle->rotor_max - kTolerance) return true;
    }
  }
  return false;
}

std::unique_ptr<Workspace::Integrator> MakeRk4DenseIntegrator() {
  return std::make_unique<Rk4DenseIntegrator>();
}

}  // namespace tandemtune
