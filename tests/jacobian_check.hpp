// The exact Jacobian of a model's loop against central differences of its right-hand side, entry
// by entry: what the autodiff, physical and parts suites check.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "tandemtune/core/model.hpp"
#include "tandemtune/core/simulator.hpp"

namespace tandemtune::test_support {

/// Expects jacobian (column-major, n·n) to match (f(x + h e_j) − f(x − h e_j)) / 2h with
/// h = 1e-6 max(1, |x_j|), within `relative` of the larger of 1, the entry and the difference,
/// plus `roundoff` · max|f| / h (round-off of f's own size over h); returns the nonzero entries.
inline std::size_t ExpectCentralDifferences(const Model& model, const std::vector<double>& x,
                                            const std::vector<double>& jacobian, double relative,
                                            double roundoff, const std::string& what) {
  const std::size_t n = x.size();
  std::size_t nonzero = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(x[j]));
    std::vector<double> up = x, down = x, f_up(n), f_down(n);
    up[j] += h;
    down[j] -= h;
    EvaluateDerivatives(model, up.data(), f_up.data());
    EvaluateDerivatives(model, down.data(), f_down.data());
    for (std::size_t i = 0; i < n; ++i) {
      const double numeric = (f_up[i] - f_down[i]) / (2 * h);
      const double exact = jacobian[j * n + i];
      const double scale = std::max({1.0, std::abs(exact), std::abs(numeric)});
      const double floor = roundoff * std::max(std::abs(f_up[i]), std::abs(f_down[i])) / h;
      EXPECT_NEAR(exact, numeric, relative * scale + floor)
          << what << ": d f" << i << " / d x" << j;
      nonzero += exact != 0.0 ? 1 : 0;
    }
  }
  return nonzero;
}

}  // namespace tandemtune::test_support
