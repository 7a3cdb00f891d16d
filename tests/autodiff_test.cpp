// The right-hand side is a template on the scalar type, so that automatic differentiation (and,
// later, SIMD batches) reuse the one model. Instantiated with Ceres' Jet, it gives the Jacobian of
// the closed loop; that Jacobian agrees with central differences of the double instantiation, and
// the Jet's value part is the double result.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tandemtune/core/internal/dynamics.hpp"
#include "tandemtune/core/model.hpp"
#include "tandemtune/core/simulator.hpp"

namespace tandemtune {
namespace {

using Loop = dynamics::PaperForceLoop;
using Jet = ceres::Jet<double, static_cast<int>(Loop::kSize)>;

TEST(AutoDiff, TheJetJacobianOfTheClosedLoopAgreesWithCentralDifferences) {
  Scenario s;
  s.payload.mass = 2.5;
  s.follower.p_z = 140.0;
  const Model model = BuildModel(s);
  const std::vector<double> x = StateAtSample(model, s.simulation, 400);  // mid-climb, 1.6 s
  ASSERT_EQ(x.size(), Loop::kSize);
  std::vector<Jet> xj(Loop::kSize), dxj(Loop::kSize);
  for (std::size_t j = 0; j < Loop::kSize; ++j) xj[j] = Jet(x[j], static_cast<int>(j));
  Loop::Derivatives(model, xj.data(), dxj.data());
  std::vector<double> dx(Loop::kSize);
  EvaluateDerivatives(model, x.data(), dx.data());
  // The value part is the double result (to the last bits: a Jet divides by a double through its
  // reciprocal).
  for (std::size_t i = 0; i < Loop::kSize; ++i) {
    EXPECT_NEAR(dxj[i].a, dx[i], 1e-14 * std::max(1.0, std::abs(dx[i]))) << i;
  }
  double worst = 0.0;
  std::size_t nonzero = 0;
  for (std::size_t j = 0; j < Loop::kSize; ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(x[j]));
    std::vector<double> up = x, down = x, f_up(Loop::kSize), f_down(Loop::kSize);
    up[j] += h;
    down[j] -= h;
    EvaluateDerivatives(model, up.data(), f_up.data());
    EvaluateDerivatives(model, down.data(), f_down.data());
    for (std::size_t i = 0; i < Loop::kSize; ++i) {
      const double numeric = (f_up[i] - f_down[i]) / (2 * h);
      const double exact = dxj[i].v[static_cast<Eigen::Index>(j)];
      const double scale = std::max({1.0, std::abs(exact), std::abs(numeric)});
      EXPECT_NEAR(exact, numeric, 1e-5 * scale) << "d dx[" << i << "] / d x[" << j << "]";
      worst = std::max(worst, std::abs(exact - numeric) / scale);
      nonzero += exact != 0.0 ? 1 : 0;
    }
  }
  EXPECT_GT(nonzero, 200u);  // a real Jacobian, not an empty one
  std::printf(
      "Jet Jacobian vs central differences: worst scaled difference %.2e over %zu entries\n", worst,
      nonzero);
}

}  // namespace
}  // namespace tandemtune
