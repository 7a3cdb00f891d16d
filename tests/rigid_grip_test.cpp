// Rigid grips (docs/physical.md, "Rigid grips"): the clamp makes leader, beam and follower one
// body, which accelerates along the beam only by pitching it, so the height error is the pitch:
// Err_z = L_b sin θ with tan θ = a_x / g. A follower that leaves the horizontal to the clamp
// (far_end with its horizontal gains at 0) carries the beam where the default follower tips it, and
// its peak error is that identity's, from the leader's own acceleration in the same run.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tandemtune/core/model.hpp"
#include "tandemtune/core/part_lists.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/simulator.hpp"

namespace tandemtune {
namespace {

namespace vs = vehicle_state;
using Loop = dynamics::LoopOf<dynamics::PhysicalCoupling, dynamics::FarEndLaw>;

Scenario Clamped(bool horizontal_gains, double target_x) {
  Scenario s;
  for (const auto& [key, value] :
       std::vector<std::pair<const char*, const char*>>{{"simulation.coupling", "physical"},
                                                        {"grip.kind", "rigid"},
                                                        {"follower.law", "far_end"}}) {
    EXPECT_EQ(ApplyOverride(key, value, &s).message(), "") << key;
  }
  if (!horizontal_gains) s.follower.p_x = s.follower.p_y = s.follower.d_x = s.follower.d_y = 0.0;
  s.manoeuvre.target[0] = target_x;
  s.payload.mass = 2.5;
  s.follower.p_z = 140.0;
  EXPECT_EQ(Validate(s).message(), "");
  return s;
}

// The leader's x velocity and the height error at every output sample.
struct Trace : SampleObserver {
  std::vector<double> t, vx, err;
  void OnSample(std::size_t, double time, std::span<const double> x) override {
    t.push_back(time);
    vx.push_back(x[Loop::kLeader + vs::kVel]);
    err.push_back(x[Loop::kLeader + vs::kPos + 2] - x[Loop::kFollower + vs::kPos + 2]);
  }
};

TEST(RigidGrip, LeavingTheHorizontalToTheClampCarriesTheBeamAtThePitchItMustTake) {
  Workspace w;
  // The default follower fights the clamp with its own pitch and roll targets and tips the beam.
  const Scenario fighting = Clamped(true, 0.5);
  EXPECT_EQ(Simulate(BuildModel(fighting), fighting.simulation, w).status, RunStatus::kTilted);
  for (double target_x : {0.5, 1.15}) {
    const Scenario s = Clamped(false, target_x);
    Trace trace;
    const RunResult r = Simulate(BuildModel(s), s.simulation, w, &trace);
    ASSERT_EQ(r.status, RunStatus::kOk) << target_x;
    double a_peak = 0.0;  // central differences of the sampled velocity [m/s²]
    for (std::size_t k = 1; k + 1 < trace.t.size(); ++k) {
      a_peak = std::max(
          a_peak, std::abs(trace.vx[k + 1] - trace.vx[k - 1]) / (trace.t[k + 1] - trace.t[k - 1]));
    }
    const double pitch = std::atan(a_peak / s.gravity);
    EXPECT_NEAR(r.metrics.peak_abs, s.payload.beam_length * std::sin(pitch),
                0.03 * r.metrics.peak_abs)
        << target_x;
    RecordProperty(target_x == 0.5 ? "peak_0_5" : "peak_1_15", std::to_string(r.metrics.peak_abs));
  }
}

}  // namespace
}  // namespace tandemtune
