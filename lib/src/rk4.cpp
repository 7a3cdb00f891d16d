// Classical fixed-step Runge–Kutta 4 (SPEC §5). The step divides Δt_out, so every output sample is
// a step boundary; sample times are k·Δt_out, never accumulated.
#include <array>
#include <cmath>

#include "tandemtune/integrators.hpp"

namespace tandemtune {
namespace {

class Rk4Integrator final : public Workspace::Integrator {
 public:
  IntegrationOutcome Integrate(const Model& model, const SimulationParams& numerics,
                               std::span<double> x, SampleSink& sink) override {
    IntegrationOutcome outcome;
    const std::size_t n = x.size();
    const auto outputs =
        static_cast<std::size_t>(std::llround(numerics.horizon / numerics.output_step));
    const auto substeps = static_cast<long>(std::llround(numerics.output_step / numerics.rk4_step));
    const double h = numerics.output_step / static_cast<double>(substeps);
    if (!sink.OnSample(0, 0.0, x)) return outcome;
    for (std::size_t k = 1; k <= outputs; ++k) {
      for (long j = 0; j < substeps; ++j) {
        EvaluateDerivatives(model, x.data(), k1_.data());
        for (std::size_t i = 0; i < n; ++i) tmp_[i] = x[i] + 0.5 * h * k1_[i];
        EvaluateDerivatives(model, tmp_.data(), k2_.data());
        for (std::size_t i = 0; i < n; ++i) tmp_[i] = x[i] + 0.5 * h * k2_[i];
        EvaluateDerivatives(model, tmp_.data(), k3_.data());
        for (std::size_t i = 0; i < n; ++i) tmp_[i] = x[i] + h * k3_[i];
        EvaluateDerivatives(model, tmp_.data(), k4_.data());
        for (std::size_t i = 0; i < n; ++i) {
          x[i] += (h / 6.0) * (k1_[i] + 2.0 * (k2_[i] + k3_[i]) + k4_[i]);
        }
      }
      outcome.stats.steps += substeps;
      outcome.stats.rhs_evals += 4 * substeps;
      if (!sink.OnSample(k, static_cast<double>(k) * numerics.output_step, x)) break;
    }
    return outcome;
  }

 private:
  std::array<double, kMaxStateSize> k1_{}, k2_{}, k3_{}, k4_{}, tmp_{};
};

}  // namespace

std::unique_ptr<Workspace::Integrator> MakeRk4Integrator() {
  return std::make_unique<Rk4Integrator>();
}

}  // namespace tandemtune
