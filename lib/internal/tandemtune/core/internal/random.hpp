// Counter-based random numbers for Monte Carlo (docs/robust.md): a draw is a pure function of
// (seed, sample, stream, index), computed by Random123's Philox4x64-10, so every thread count,
// MPI rank, integrator and resume draws the same numbers, and sample s sees the same realisation
// at every gain (common random numbers).
#pragma once

#include <Random123/philox.h>

#include <Random123/boxmuller.hpp>
#include <Random123/uniform.hpp>
#include <cstdint>

namespace tandemtune {

/// Every stream a Monte Carlo sample draws from (docs/robust.md), in one list so that no two
/// draws share one. Never renumber: a seed's samples would change.
namespace streams {
enum Stream : std::uint64_t {
  // Model error (docs/model.md §10): one per parameter and vehicle, at counter index 0.
  kThrust = 0,
  kDrag = 1,
  kMass = 2,
  kInertia = 3,
  kRotorLag = 4,
  kFollowerOffset = 8,  // the follower's streams are the leader's + 8
  kGripStiffness = 16,
  kGripDamping = 17,
  kMassEstimate = 18,
  kForceBias = 19,  // x, y, z: 19, 20, 21
  kAccelBias = 22,  // x, y, z: 22, 23, 24
  // Held noise (docs/model.md §11): interval k draws at counter index k; the stationary initial
  // states at index 0 (and 1) of their own streams.
  kForceNoise = 32,
  kAccelNoise = 33,
  kLeaderNoise = 34,
  kGustUV = 35,  // u, v's two, w's first
  kGustW = 36,   // w's second
  kInitialGust = 37,
  kInitialForce = 38,
  // The pre-flight routine (docs/model.md §13): the noise's averages over its windows, at counter
  // index 0: the force sensor's tare (x, y, z), the force sensor's and the accelerometer's over
  // the hover.
  kTareForce = 40,   // 40, 41, 42
  kHoverForce = 43,  // 43, 44, 45
  kHoverAccel = 46,  // 46, 47, 48
  // The force sensor's offset drift (docs/model.md §11): its value at the climb's start and its
  // average over the hover, jointly, at counter index 0 (x, y, z); its increments, one counter
  // index per output interval.
  kDriftStart = 49,  // 49, 50, 51
  kForceDrift = 52,
};
}  // namespace streams

/// One stream of draws: the key is (seed, sample), the counter (stream, index).
class RandomStream {
 public:
  RandomStream(std::uint64_t seed, std::uint64_t sample, std::uint64_t stream)
      : key_{{seed, sample}}, stream_(stream) {}

  /// Uniform in (0, 1] (Random123's u01: never 0).
  double Uniform(std::uint64_t index) const { return r123::u01<double>(Draw(index).v[0]); }

  /// Standard normal (Box–Muller on the draw's first two words).
  double Normal(std::uint64_t index) const {
    const auto r = Draw(index);
    return r123::boxmuller(r.v[0], r.v[1]).x;
  }

  /// Four independent standard normals from one draw (Box–Muller on both word pairs).
  void Normals(std::uint64_t index, double out[4]) const {
    const auto r = Draw(index);
    const auto a = r123::boxmuller(r.v[0], r.v[1]), b = r123::boxmuller(r.v[2], r.v[3]);
    out[0] = a.x;
    out[1] = a.y;
    out[2] = b.x;
    out[3] = b.y;
  }

 private:
  using Philox = r123::Philox4x64;
  Philox::ctr_type Draw(std::uint64_t index) const {
    return Philox()(Philox::ctr_type{{stream_, index, 0, 0}}, key_);
  }
  Philox::key_type key_;
  std::uint64_t stream_;
};

}  // namespace tandemtune
