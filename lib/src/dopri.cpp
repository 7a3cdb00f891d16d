// The Dormand–Prince 5(4) pair (Hairer, Nørsett and Wanner, Solving ODEs I, §II.5 and §II.6):
// `dp5`, its fifth-order solution at a fixed step (simulation.dense_step), and `dopri5`, the pair
// with step control (simulation.cvode_rtol, cvode_atol). Both sample through the method's own
// continuous extension of order 4, which uses the seven stages the step already has (the seventh
// is the next step's first: FSAL), so the dense output costs no evaluation. The fewer-evaluations
// study of docs/performance.md measured both against rk4_dense; they stay selectable.
#include <algorithm>
#include <array>
#include <cmath>

#include "tandemtune/core/internal/integrators.hpp"

namespace tandemtune {
namespace {

// The tableau a_ij, the fifth-order weights b (= row 7, FSAL), the error weights b − b̂ and the
// dense output's d_i. The nodes c_i (1/5, 3/10, 4/5, 8/9, 1, 1) are not needed: the closed loop is
// autonomous, its right-hand side has no t (model.md §5).
constexpr double kA21 = 1.0 / 5;
constexpr double kA31 = 3.0 / 40, kA32 = 9.0 / 40;
constexpr double kA41 = 44.0 / 45, kA42 = -56.0 / 15, kA43 = 32.0 / 9;
constexpr double kA51 = 19372.0 / 6561, kA52 = -25360.0 / 2187, kA53 = 64448.0 / 6561,
                 kA54 = -212.0 / 729;
constexpr double kA61 = 9017.0 / 3168, kA62 = -355.0 / 33, kA63 = 46732.0 / 5247, kA64 = 49.0 / 176,
                 kA65 = -5103.0 / 18656;
constexpr double kB1 = 35.0 / 384, kB3 = 500.0 / 1113, kB4 = 125.0 / 192, kB5 = -2187.0 / 6784,
                 kB6 = 11.0 / 84;
constexpr double kE1 = 71.0 / 57600, kE3 = -71.0 / 16695, kE4 = 71.0 / 1920,
                 kE5 = -17253.0 / 339200, kE6 = 22.0 / 525, kE7 = -1.0 / 40;
constexpr double kD1 = -12715105075.0 / 11282082432, kD3 = 87487479700.0 / 32700410799,
                 kD4 = -10690763975.0 / 1880347072, kD5 = 701980252875.0 / 199316789632,
                 kD6 = -1453857185.0 / 822651844, kD7 = 69997945.0 / 29380423;

using Vec = std::array<double, kMaxStateSize>;

class DormandPrince {
 public:
  /// One step of h from x0 with k1 = f(x0): x1, k7 = f(x1), and the error estimate's weights.
  void Step(const Model& model, std::size_t n, const double* x0, double h) {
    for (std::size_t i = 0; i < n; ++i) y_[i] = x0[i] + h * kA21 * k1[i];
    EvaluateDerivatives(model, y_.data(), k2_.data());
    for (std::size_t i = 0; i < n; ++i) y_[i] = x0[i] + h * (kA31 * k1[i] + kA32 * k2_[i]);
    EvaluateDerivatives(model, y_.data(), k3_.data());
    for (std::size_t i = 0; i < n; ++i) {
      y_[i] = x0[i] + h * (kA41 * k1[i] + kA42 * k2_[i] + kA43 * k3_[i]);
    }
    EvaluateDerivatives(model, y_.data(), k4_.data());
    for (std::size_t i = 0; i < n; ++i) {
      y_[i] = x0[i] + h * (kA51 * k1[i] + kA52 * k2_[i] + kA53 * k3_[i] + kA54 * k4_[i]);
    }
    EvaluateDerivatives(model, y_.data(), k5_.data());
    for (std::size_t i = 0; i < n; ++i) {
      y_[i] = x0[i] +
              h * (kA61 * k1[i] + kA62 * k2_[i] + kA63 * k3_[i] + kA64 * k4_[i] + kA65 * k5_[i]);
    }
    EvaluateDerivatives(model, y_.data(), k6_.data());
    for (std::size_t i = 0; i < n; ++i) {
      x1[i] = x0[i] + h * (kB1 * k1[i] + kB3 * k3_[i] + kB4 * k4_[i] + kB5 * k5_[i] + kB6 * k6_[i]);
    }
    EvaluateDerivatives(model, x1.data(), k7.data());
  }

  /// The weighted RMS of the error estimate h Σ e_i k_i (Hairer's norm).
  double ErrorNorm(std::size_t n, const double* x0, double h, double rtol, double atol) const {
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double e = h * (kE1 * k1[i] + kE3 * k3_[i] + kE4 * k4_[i] + kE5 * k5_[i] +
                            kE6 * k6_[i] + kE7 * k7[i]);
      const double scale = atol + rtol * std::max(std::abs(x0[i]), std::abs(x1[i]));
      sum += (e / scale) * (e / scale);
    }
    return std::sqrt(sum / static_cast<double>(n));
  }

  /// The samples in (t0, t0 + h] through the continuous extension, on the wanted components.
  bool Samples(double t0, double h, const double* x0, bool last, double output_step,
               std::size_t outputs, std::size_t& k, std::span<double> sample,
               std::span<const std::size_t> wanted, SampleSink& sink) const {
    return ForEachSample(
        t0, h, last, output_step, outputs, k, [&](std::size_t j, double t, double s) {
          const double r = 1.0 - s;
          const auto interpolate = [&](std::size_t i) {
            const double diff = x1[i] - x0[i], b = h * k1[i] - diff;
            const double d = h * (kD1 * k1[i] + kD3 * k3_[i] + kD4 * k4_[i] + kD5 * k5_[i] +
                                  kD6 * k6_[i] + kD7 * k7[i]);
            sample[i] = x0[i] + s * (diff + r * (b + s * ((diff - h * k7[i] - b) + r * d)));
          };
          if (wanted.empty()) {
            for (std::size_t i = 0; i < sample.size(); ++i) interpolate(i);
          } else {
            for (std::size_t i : wanted) interpolate(i);
          }
          return sink.OnSample(j, t, sample);
        });
  }

  Vec k1{}, k7{}, x1{};

 private:
  Vec k2_{}, k3_{}, k4_{}, k5_{}, k6_{}, y_{};
};

class Dp5Integrator final : public Workspace::Integrator {
 public:
  explicit Dp5Integrator(bool adaptive) : adaptive_(adaptive) {}

  IntegrationOutcome Integrate(const Model& model, const SimulationParams& numerics,
                               std::span<double> x, SampleSink& sink) override {
    IntegrationOutcome outcome;
    const std::size_t n = x.size();
    const double horizon = numerics.horizon;
    const auto outputs = static_cast<std::size_t>(std::llround(horizon / numerics.output_step));
    std::span<double> sample(sample_.data(), n);
    const std::span<const std::size_t> wanted = sink.SampleComponents();
    if (!sink.CheckState(x) || !sink.OnSample(0, 0.0, x)) return outcome;
    EvaluateDerivatives(model, x.data(), dp_.k1.data());
    ++outcome.stats.rhs_evals;
    const auto fixed_steps = static_cast<std::size_t>(std::llround(horizon / numerics.dense_step));
    // The adaptive pair starts at a tenth of the output step and is free to grow (×5 at most per
    // step, ×0.2 at least); Hairer's controller with safety 0.9 and exponent 1/5.
    double h = adaptive_ ? 0.1 * numerics.output_step : horizon / static_cast<double>(fixed_steps);
    double t = 0.0;
    std::size_t k = 1, step = 0;
    while (true) {
      const bool last = adaptive_ ? t + h >= horizon * (1.0 - 1e-12) : step + 1 == fixed_steps;
      if (adaptive_ && last) h = horizon - t;
      std::copy(x.begin(), x.end(), x0_.begin());
      dp_.Step(model, n, x0_.data(), h);
      outcome.stats.rhs_evals += 6;
      if (adaptive_) {
        const double err = dp_.ErrorNorm(n, x0_.data(), h, numerics.rtol, numerics.atol);
        const double factor = std::isfinite(err)
                                  ? std::clamp(0.9 * std::pow(std::max(err, 1e-10), -0.2), 0.2, 5.0)
                                  : 0.2;
        if (!(err <= 1.0)) {  // rejected (a non-finite estimate too): retry smaller
          h *= factor;
          if (!(h > 1e-12 * horizon)) {
            outcome.solver_failed = true;
            outcome.message = "dopri5: the step fell below 1e-12 of the horizon";
            return outcome;
          }
          continue;
        }
        std::copy(dp_.x1.begin(), dp_.x1.begin() + static_cast<std::ptrdiff_t>(n), x.begin());
        ++outcome.stats.steps;
        if (!sink.CheckState(x)) return outcome;
        if (!dp_.Samples(t, h, x0_.data(), last, numerics.output_step, outputs, k, sample, wanted,
                         sink)) {
          return outcome;
        }
        if (last) return outcome;
        t += h;
        h *= factor;
      } else {
        std::copy(dp_.x1.begin(), dp_.x1.begin() + static_cast<std::ptrdiff_t>(n), x.begin());
        ++outcome.stats.steps;
        if (!sink.CheckState(x)) return outcome;
        t = static_cast<double>(step) * h;
        if (!dp_.Samples(t, h, x0_.data(), last, numerics.output_step, outputs, k, sample, wanted,
                         sink)) {
          return outcome;
        }
        if (last) return outcome;
        ++step;
      }
      dp_.k1 = dp_.k7;  // FSAL
    }
  }

 private:
  bool adaptive_;
  DormandPrince dp_;
  Vec x0_{}, sample_{};
};

}  // namespace

std::unique_ptr<Workspace::Integrator> MakeDp5Integrator(bool adaptive) {
  return std::make_unique<Dp5Integrator>(adaptive);
}

}  // namespace tandemtune
