// The exact Jacobian of the closed loop: the templated right-hand side (closed_loop.hpp) evaluated
// once on Ceres' forward-mode dual numbers, one derivative direction per state. Used by CVODE's BDF
// Newton iteration (cvode.cpp) and by the linearisation of `analyze`.
#include <ceres/jet.h>

#include <array>

#include "tandemtune/dynamics.hpp"
#include "tandemtune/model.hpp"

namespace tandemtune {

void EvaluateJacobian(const Model& model, const double* x, double* dx, double* jacobian) {
  dynamics::WithLoop(model.system, [&](auto loop) {
    using Loop = decltype(loop);
    constexpr int n = static_cast<int>(Loop::kSize);
    using Jet = ceres::Jet<double, n>;
    std::array<Jet, Loop::kSize> xj, dxj;
    for (int j = 0; j < n; ++j) xj[j] = Jet(x[j], j);
    Loop::Derivatives(model, xj.data(), dxj.data());
    for (int i = 0; i < n; ++i) {
      dx[i] = dxj[i].a;
      for (int j = 0; j < n; ++j) jacobian[j * n + i] = dxj[i].v[j];
    }
  });
}

}  // namespace tandemtune
