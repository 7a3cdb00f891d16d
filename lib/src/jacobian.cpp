// The exact Jacobian of the closed loop: the templated right-hand side (closed_loop.hpp) evaluated
// once on Ceres' forward-mode dual numbers, one derivative direction per state (compose.hpp's
// LoopJacobian, generated for each composition). Used by CVODE's BDF
// Newton iteration (cvode.cpp) and by the linearisation of `analyze`.
#include <algorithm>
#include <array>
#include <cmath>

#include "tandemtune/core/composition.hpp"
#include "tandemtune/core/internal/integrators.hpp"
#include "tandemtune/core/model.hpp"

namespace tandemtune {

void EvaluateJacobian(const Model& model, const double* x, double* dx, double* jacobian) {
  model.composition->jacobian(model, x, dx, jacobian);
}

void JacobianPattern(const Model& model, std::span<const double> x, double* scratch,
                     char* pattern) {
  const std::size_t n = x.size();
  std::fill(pattern, pattern + n * n, 0);
  for (std::size_t i = 0; i < n; ++i) pattern[i * n + i] = 1;
  std::array<double, kMaxStateSize> probe{}, dx{};
  for (int trial = 0; trial < 3; ++trial) {
    for (std::size_t i = 0; i < n; ++i) {
      // A fixed sequence in [−1, 1) (golden-ratio steps): the same pattern on every run.
      const double r =
          trial == 0 ? 0.0
                     : 2.0 * std::fmod(0.6180339887498949 * static_cast<double>(3 * i + trial) +
                                           0.1 * trial,
                                       1.0) -
                           1.0;
      probe[i] = x[i] + 1e-6 * r * (1.0 + std::abs(x[i]));  // no command saturates
    }
    EvaluateJacobian(model, probe.data(), dx.data(), scratch);
    for (std::size_t k = 0; k < n * n; ++k) {
      if (scratch[k] != 0.0) pattern[k] = 1;  // NaN compares unequal: kept
    }
  }
}

}  // namespace tandemtune

namespace tandemtune {

double SpectralRadiusEstimate(const Model& model, std::span<const double> x) {
  const std::size_t n = x.size();
  std::array<double, kMaxStateSize> dx{}, v{}, w{};
  std::array<double, kMaxStateSize * kMaxStateSize> jacobian;
  EvaluateJacobian(model, x.data(), dx.data(), jacobian.data());
  // The power iteration's mean growth rate per product, ‖J^k v‖^(1/k), after a burn-in: it tends
  // to the spectral radius from any start with a component along the fastest mode (a fixed,
  // irrational-looking start has one), complex pairs included.
  for (std::size_t i = 0; i < n; ++i) v[i] = std::fmod(0.6180339887498949 * (i + 1), 1.0) - 0.5;
  constexpr int kBurnIn = 8, kProducts = 32;
  double log_growth = 0.0;
  for (int k = 0; k < kProducts; ++k) {
    std::fill(w.begin(), w.begin() + static_cast<std::ptrdiff_t>(n), 0.0);
    for (std::size_t j = 0; j < n; ++j) {  // w = J v, column by column (contiguous)
      const double* column = jacobian.data() + j * n;
      for (std::size_t i = 0; i < n; ++i) w[i] += column[i] * v[j];
    }
    double norm = 0.0;
    for (std::size_t i = 0; i < n; ++i) norm += w[i] * w[i];
    norm = std::sqrt(norm);
    if (!(norm > 0.0) || !std::isfinite(norm)) return norm;  // 0, or not finite
    if (k >= kBurnIn) log_growth += std::log(norm);
    for (std::size_t i = 0; i < n; ++i) v[i] = w[i] / norm;
  }
  return std::exp(log_growth / (kProducts - kBurnIn));
}

}  // namespace tandemtune
