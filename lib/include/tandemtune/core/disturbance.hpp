// The held noise of a Monte Carlo sample (docs/model.md §11): force sensor, accelerometer and
// leader position noise, and Dryden turbulence, each a sequence of values held over the output
// intervals [t_k, t_{k+1}). The sequences are exact samples of their continuous spectra (shaping
// filters discretised exactly, stationary from t = 0) and pure functions of (seed, sample, k): the
// same for every integrator, step, thread and rank.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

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

/// One sample's held inputs over intervals 0 … intervals − 1, as DisturbanceGenerator draws them:
/// interval k's value of slot slots[a] is values[k · active + a]; every other slot of
/// DisturbanceInputs is +0 in every interval. Plain data, so that the batch kernels read it
/// without code of their own.
struct HeldNoiseRecord {
  const double* values = nullptr;
  std::size_t intervals = 0;
  std::size_t active = 0;
  std::uint8_t slots[DisturbanceInputs::kSize] = {};
};

/// Held-noise sequences drawn once and replayed. A sample's sequence is the same at every gain
/// and mass of a table (common random numbers), so a batch kernel records each one the first time
/// it meets it and reads it back after: the same bits as drawing it again (tests/batch_test.cpp),
/// at the cost of a copy. At most `budget_bytes` are recorded; past the budget, and for a
/// sequence longer than the one recorded, Find returns nullptr and the caller draws live. One per
/// workspace: not shared between threads.
class HeldNoiseRecords {
 public:
  static constexpr std::size_t kDefaultBudgetBytes = std::size_t{64} << 20;
  explicit HeldNoiseRecords(std::size_t budget_bytes = kDefaultBudgetBytes);
  ~HeldNoiseRecords();
  HeldNoiseRecords(const HeldNoiseRecords&) = delete;
  HeldNoiseRecords& operator=(const HeldNoiseRecords&) = delete;

  /// The record of d's held noise (the sequence SameHeldNoise identifies) over `intervals`
  /// intervals, drawn now if it is new and fits the budget; nullptr if it does not.
  const HeldNoiseRecord* Find(const DisturbanceModel& d, std::size_t intervals);
  /// Bytes recorded so far.
  std::size_t bytes() const { return bytes_; }

 private:
  struct Entry;
  std::vector<std::unique_ptr<Entry>> entries_;
  std::size_t budget_ = 0, bytes_ = 0;
};

}  // namespace tandemtune
