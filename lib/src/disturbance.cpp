#include "tandemtune/core/disturbance.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

#include "tandemtune/core/internal/random.hpp"

namespace tandemtune {
namespace {

using namespace streams;  // NOLINT: the generator's streams, random.hpp

// docs/model.md §11 (M55): the Dryden v/w filter σ √τ (1 + √3 τ s)/(1 + τ s)² as
// x1' = x2, x2' = (w − x1 − 2τ x2)/τ², y = σ √τ (x1 + √3 τ x2), discretised exactly over Δ: with
// a = 1/τ, e^{AΔ} = e^{−aΔ} [[1 + aΔ, Δ], [−a²Δ, 1 − aΔ]], stationary covariance
// P = diag(a/4, a³/4), and the step's noise covariance P − Φ P Φᵀ (Cholesky factor L).
void SecondOrder(double sigma, double tau, double step, double phi[2][2], double l[2][2],
                 double c[2], double p[2]) {
  const double a = 1.0 / tau, e = std::exp(-a * step);
  phi[0][0] = e * (1.0 + a * step);
  phi[0][1] = e * step;
  phi[1][0] = -e * a * a * step;
  phi[1][1] = e * (1.0 - a * step);
  p[0] = a / 4.0;
  p[1] = a * a * a / 4.0;
  // Q = P − Φ P Φᵀ, P diagonal.
  const double q00 = p[0] - (phi[0][0] * phi[0][0] * p[0] + phi[0][1] * phi[0][1] * p[1]);
  const double q01 = -(phi[0][0] * phi[1][0] * p[0] + phi[0][1] * phi[1][1] * p[1]);
  const double q11 = p[1] - (phi[1][0] * phi[1][0] * p[0] + phi[1][1] * phi[1][1] * p[1]);
  l[0][0] = std::sqrt(std::max(q00, 0.0));
  l[0][1] = 0.0;
  l[1][0] = l[0][0] > 0.0 ? q01 / l[0][0] : 0.0;
  l[1][1] = std::sqrt(std::max(q11 - l[1][0] * l[1][0], 0.0));
  c[0] = sigma * std::sqrt(tau);
  c[1] = sigma * std::sqrt(tau) * std::sqrt(3.0) * tau;
}

double Output(const double c[2], const double x[2]) {
  return c[0] * x[0] + c[1] * x[1];
}

// x ← Φ x + L z.
void Step(const double phi[2][2], const double l[2][2], double z0, double z1, double x[2]) {
  const double x0 = phi[0][0] * x[0] + phi[0][1] * x[1] + l[0][0] * z0;
  const double x1 = phi[1][0] * x[0] + phi[1][1] * x[1] + l[1][0] * z0 + l[1][1] * z1;
  x[0] = x0;
  x[1] = x1;
}

}  // namespace

// The held force error: the noise, plus the drift where there is one.
void DisturbanceGenerator::SumForce() {
  double* force = inputs_.Of<dynamics::ForceSensorError>();
  for (int i = 0; i < 3; ++i) {
    force[i] = d_->force_drift > 0.0 ? force_noise_[i] + force_drift_[i] : force_noise_[i];
  }
}

void DisturbanceGenerator::Reset(const DisturbanceModel& d) {
  d_ = &d;
  k_ = 0;
  inputs_ = DisturbanceInputs{};
  for (int i = 0; i < 3; ++i) force_noise_[i] = force_drift_[i] = 0.0;
  double* accel = inputs_.Of<dynamics::AccelerometerError>();
  double* leader = inputs_.Of<dynamics::LeaderPositionNoise>();
  double* gust = inputs_.Of<dynamics::WindDrag>();
  const double step = d.hold_step;
  // A first-order filter of bandwidth f, sampled: y_k = φ y_{k−1} + σ √(1 − φ²) z_k, φ = e^{−2π f
  // Δ}.
  force_phi_ = d.force_bandwidth > 0.0 ? std::exp(-2.0 * M_PI * d.force_bandwidth * step) : 0.0;
  gust_u_phi_ = d.turbulence > 0.0 ? std::exp(-step / d.gust_tau_horizontal) : 0.0;
  double z[4];
  if (d.force_noise > 0.0) {
    RandomStream(d.seed, d.sample, kInitialForce).Normals(0, z);
    for (int i = 0; i < 3; ++i) force_noise_[i] = d.force_noise * z[i];
  }
  for (int i = 0; i < 3; ++i) force_drift_[i] = d.force_drift > 0.0 ? d.force_drift_start[i] : 0.0;
  SumForce();
  if (d.turbulence > 0.0) {
    double pv[2], pw[2];  // the stationary variances of the v and w filters' states
    SecondOrder(d.turbulence, d.gust_tau_horizontal, step, gust_v_.phi, gust_v_.l, gust_v_.c, pv);
    SecondOrder(d.turbulence, d.gust_tau_vertical, step, gust_w_.phi, gust_w_.l, gust_w_.c, pw);
    RandomStream(d.seed, d.sample, kInitialGust).Normals(0, z);
    gust[0] = d.turbulence * z[0];
    gust_v_.x[0] = std::sqrt(pv[0]) * z[1];
    gust_v_.x[1] = std::sqrt(pv[1]) * z[2];
    gust_w_.x[0] = std::sqrt(pw[0]) * z[3];
    RandomStream(d.seed, d.sample, kInitialGust).Normals(1, z);
    gust_w_.x[1] = std::sqrt(pw[1]) * z[0];
    gust[1] = Output(gust_v_.c, gust_v_.x);
    gust[2] = Output(gust_w_.c, gust_w_.x);
  }
  // White noise: interval 0 draws like every other.
  if (d.accel_noise > 0.0) {
    RandomStream(d.seed, d.sample, kAccelNoise).Normals(0, z);
    for (int i = 0; i < 3; ++i) accel[i] = d.accel_noise * z[i];
  }
  if (d.leader_noise > 0.0) {
    RandomStream(d.seed, d.sample, kLeaderNoise).Normals(0, z);
    for (int i = 0; i < 3; ++i) leader[i] = d.leader_noise * z[i];
  }
}

const DisturbanceInputs& DisturbanceGenerator::Advance(std::size_t k) {
  const DisturbanceModel& d = *d_;
  double* accel = inputs_.Of<dynamics::AccelerometerError>();
  double* leader = inputs_.Of<dynamics::LeaderPositionNoise>();
  double* gust = inputs_.Of<dynamics::WindDrag>();
  while (k_ < k) {  // one interval at a time: the filters see every draw
    ++k_;
    double z[4];
    if (d.force_noise > 0.0) {
      RandomStream(d.seed, d.sample, kForceNoise).Normals(k_, z);
      const double gain = d.force_noise * std::sqrt(1.0 - force_phi_ * force_phi_);
      for (int i = 0; i < 3; ++i) force_noise_[i] = force_phi_ * force_noise_[i] + gain * z[i];
    }
    // docs/model.md §11 (M53b): the drift's exact increment over one hold, q √Δt z.
    if (d.force_drift > 0.0) {
      RandomStream(d.seed, d.sample, kForceDrift).Normals(k_, z);
      const double gain = d.force_drift * std::sqrt(d.hold_step);
      for (int i = 0; i < 3; ++i) force_drift_[i] += gain * z[i];
    }
    SumForce();
    if (d.accel_noise > 0.0) {
      RandomStream(d.seed, d.sample, kAccelNoise).Normals(k_, z);
      for (int i = 0; i < 3; ++i) accel[i] = d.accel_noise * z[i];
    }
    if (d.leader_noise > 0.0) {
      RandomStream(d.seed, d.sample, kLeaderNoise).Normals(k_, z);
      for (int i = 0; i < 3; ++i) leader[i] = d.leader_noise * z[i];
    }
    if (d.turbulence > 0.0) {
      double w[4];
      RandomStream(d.seed, d.sample, kGustUV).Normals(k_, z);
      RandomStream(d.seed, d.sample, kGustW).Normals(k_, w);
      gust[0] =
          gust_u_phi_ * gust[0] + d.turbulence * std::sqrt(1.0 - gust_u_phi_ * gust_u_phi_) * z[0];
      Step(gust_v_.phi, gust_v_.l, z[1], z[2], gust_v_.x);
      Step(gust_w_.phi, gust_w_.l, z[3], w[0], gust_w_.x);
      gust[1] = Output(gust_v_.c, gust_v_.x);
      gust[2] = Output(gust_w_.c, gust_w_.x);
    }
  }
  return inputs_;
}

struct HeldNoiseRecords::Entry {
  DisturbanceModel key;
  std::vector<double> values;
  HeldNoiseRecord record;
};

HeldNoiseRecords::HeldNoiseRecords(std::size_t budget_bytes) : budget_(budget_bytes) {}
HeldNoiseRecords::~HeldNoiseRecords() = default;

const HeldNoiseRecord* HeldNoiseRecords::Find(const DisturbanceModel& d, std::size_t intervals) {
  for (const auto& e : entries_) {
    if (e->key.sample == d.sample && SameHeldNoise(e->key, d)) {
      return e->record.intervals >= intervals ? &e->record : nullptr;
    }
  }
  constexpr std::size_t size = DisturbanceInputs::kSize;
  static_assert(size <= 256, "a slot index is a byte");
  if (bytes_ + intervals * size * sizeof(double) + sizeof(Entry) > budget_) return nullptr;
  // Drawn whole first: a slot is recorded unless it is +0 in every interval.
  std::vector<double> all(intervals * size);
  DisturbanceGenerator generator;
  generator.Reset(d);
  for (std::size_t k = 0; k < intervals; ++k) {
    const DisturbanceInputs& in = generator.Advance(k);
    std::copy(in.values, in.values + size, all.begin() + static_cast<std::ptrdiff_t>(k * size));
  }
  auto entry = std::make_unique<Entry>();
  for (std::size_t i = 0; i < size; ++i) {
    for (std::size_t k = 0; k < intervals; ++k) {
      if (std::bit_cast<std::uint64_t>(all[k * size + i]) != 0) {
        entry->record.slots[entry->record.active++] = static_cast<std::uint8_t>(i);
        break;
      }
    }
  }
  const std::size_t active = entry->record.active;
  const std::size_t bytes = intervals * active * sizeof(double) + sizeof(Entry);
  entry->values.resize(intervals * active);
  for (std::size_t k = 0; k < intervals; ++k) {
    for (std::size_t a = 0; a < active; ++a) {
      entry->values[k * active + a] = all[k * size + entry->record.slots[a]];
    }
  }
  entry->key = d;
  entry->record.values = entry->values.data();
  entry->record.intervals = intervals;
  bytes_ += bytes;
  entries_.push_back(std::move(entry));
  return &entries_.back()->record;
}

}  // namespace tandemtune
