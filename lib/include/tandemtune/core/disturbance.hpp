// The held noise of a Monte Carlo sample (docs/model.md §11): force sensor, accelerometer and
// leader position noise, and Dryden turbulence, each a sequence of values held over the output
// intervals [t_k, t_{k+1}). The sequences are exact samples of their continuous spectra (shaping
// filters discretised exactly, stationary from t = 0) and pure functions of (seed, sample, k): the
// same for every integrator, step, thread and rank.
#pragma once

#include <cstddef>

#include "tandemtune/core/disturbance_parts.hpp"
#include "tandemtune/core/model.hpp"

namespace tandemtune {

/// Generates the inputs of one run interval by interval; allocation-free. The shaping filters'
/// states are its own, advanced once per interval: y_k = Φ y_{k−1} + L z_k with Φ = e^{AΔ} and
/// L Lᵀ = P − Φ P Φᵀ (P the filter's stationary covariance), so y_k has the continuous filter's
/// variance and autocorrelation at every lag jΔ.
class DisturbanceGenerator {
 public:
  /// Starts a run: the filters drawn from their stationary distributions (interval 0).
  void Reset(const DisturbanceModel& d);
  /// The inputs held over [t_k, t_{k+1}); called for k = 0, 1, 2, … in order (k = 0 after Reset
  /// returns the initial draw).
  const DisturbanceInputs& Advance(std::size_t k);
  const DisturbanceInputs& inputs() const { return inputs_; }

 private:
  void SumForce();
  struct Second {  // a second-order Dryden filter (v or w): Φ, the noise factor L, the output C
    double phi[2][2] = {{0, 0}, {0, 0}}, l[2][2] = {{0, 0}, {0, 0}}, c[2] = {0, 0};
    double x[2] = {0, 0};
  };
  const DisturbanceModel* d_ = nullptr;
  DisturbanceInputs inputs_;
  double force_phi_ = 0.0, gust_u_phi_ = 0.0;
  double force_noise_[3] = {}, force_drift_[3] = {};  // the force reading's two parts [N]
  Second gust_v_, gust_w_;
  std::size_t k_ = 0;
};

}  // namespace tandemtune
