// The right-hand side's physics and every loop's sign (docs/model.md §2–§5).
#include "tandemtune/core/internal/dynamics.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tandemtune/core/model.hpp"
#include "tandemtune/core/simulator.hpp"

namespace tandemtune {
namespace {

namespace vs = vehicle_state;
using Loop = dynamics::PaperForceLoop;

std::vector<double> Initial(const Model& model) {
  std::vector<double> x(model.layout->size());
  InitialState(model, x);
  return x;
}

// The force the follower's sensor reads in the paper coupling: the leader's net force (eq. 16).
void SensedForce(const Model& model, const std::vector<double>& x, double force[3]) {
  double acc[3];
  dynamics::ThrustAcceleration(model.leader, model.gravity, x.data() + Loop::kLeader, acc);
  const dynamics::CouplingReading<double> r =
      dynamics::PaperCoupling::Sense(model, dynamics::PaperCoupling::Interaction<double>{},
                                     static_cast<const double*>(nullptr), acc);
  for (int i = 0; i < 3; ++i) force[i] = r.force[i];
}

// One vehicle at hover, level and at rest, with its rotors at ω_h.
struct HoveringVehicle {
  Model model = BuildModel(Scenario{});
  std::vector<double> x = Initial(model);
  double* leader = x.data() + Loop::kLeader;
  const VehicleModel& v = model.leader;

  // The derivative of the leader's block with the given outer-loop command.
  std::array<double, vs::kSize> Derivative(dynamics::AttitudeCommand<double> cmd) {
    std::array<double, vs::kSize> dx{};
    double acc[3];
    dynamics::VehicleDerivatives<double>(v, model.gravity, leader,
                                         dynamics::EulerTrig<double>(leader), cmd, nullptr,
                                         dx.data(), acc);
    return dx;
  }
  // Sets the rotor speeds to the mixer's output for these increments (eq. 7, corrected).
  void SetRotors(double d_roll, double d_pitch, double d_yaw, double d_collective) {
    const double b = v.hover_speed + d_collective;
    leader[vs::kRotor + 0] = b - d_pitch + d_yaw;
    leader[vs::kRotor + 1] = b + d_roll - d_yaw;
    leader[vs::kRotor + 2] = b + d_pitch + d_yaw;
    leader[vs::kRotor + 3] = b - d_roll - d_yaw;
  }
};

TEST(Dynamics, HoverRotorSpeedBalancesGravity) {
  HoveringVehicle h;
  const auto dx = h.Derivative({0.0, 0.0, 0.0});
  for (std::size_t i = 0; i < vs::kSize; ++i) EXPECT_NEAR(dx[i], 0.0, 1e-12) << i;
}

TEST(Dynamics, HoverWithZeroCommandStaysAtRestForTheWholeRun) {
  Scenario s;
  s.manoeuvre.target = {0.0, 0.0, 0.0};  // the leader is asked to stay where it starts
  const Model model = BuildModel(s);
  struct MaxDrift final : SampleObserver {
    std::vector<double> initial;
    double drift = 0.0;
    void OnSample(std::size_t, double, std::span<const double> x) override {
      for (std::size_t i = 0; i < x.size(); ++i) {
        const double scale = std::max(1.0, std::abs(initial[i]));
        drift = std::max(drift, std::abs(x[i] - initial[i]) / scale);
      }
    }
  } observer;
  observer.initial = Initial(model);
  Workspace workspace;
  const RunResult run = Simulate(model, s.simulation, workspace, &observer);
  ASSERT_EQ(run.status, RunStatus::kOk);
  EXPECT_LT(observer.drift, 1e-10);
  EXPECT_LT(run.metrics.peak_abs, 1e-10);
}

TEST(Dynamics, PositiveRollIncrementGivesPositiveRollRate) {
  HoveringVehicle h;
  h.SetRotors(50.0, 0.0, 0.0, 0.0);
  const auto dx = h.Derivative({0.0, 0.0, 0.0});
  EXPECT_GT(dx[vs::kRate + 0], 0.0);
  EXPECT_NEAR(dx[vs::kRate + 1], 0.0, 1e-12);
}

TEST(Dynamics, PositivePitchIncrementGivesPositivePitchRate) {
  HoveringVehicle h;
  h.SetRotors(0.0, 50.0, 0.0, 0.0);
  const auto dx = h.Derivative({0.0, 0.0, 0.0});
  EXPECT_GT(dx[vs::kRate + 1], 0.0);
  EXPECT_NEAR(dx[vs::kRate + 0], 0.0, 1e-12);
}

TEST(Dynamics, PositiveYawIncrementGivesPositiveYawRate) {
  HoveringVehicle h;
  h.SetRotors(0.0, 0.0, 50.0, 0.0);
  const auto dx = h.Derivative({0.0, 0.0, 0.0});
  EXPECT_GT(dx[vs::kRate + 2], 0.0);
}

TEST(Dynamics, PositiveCollectiveAcceleratesUpwards) {
  HoveringVehicle h;
  h.SetRotors(0.0, 0.0, 0.0, 50.0);
  const auto dx = h.Derivative({0.0, 0.0, 0.0});
  EXPECT_GT(dx[vs::kVel + 2], 0.0);
  EXPECT_NEAR(dx[vs::kVel + 0], 0.0, 1e-12);
}

TEST(Dynamics, PositivePitchMovesAlongPlusXAndPositiveRollAlongMinusY) {
  HoveringVehicle h;
  h.leader[vs::kEuler + 1] = 0.1;
  EXPECT_GT(h.Derivative({0.0, 0.1, 0.0})[vs::kVel + 0], 0.0);
  h.leader[vs::kEuler + 1] = 0.0;
  h.leader[vs::kEuler + 0] = 0.1;
  EXPECT_LT(h.Derivative({0.1, 0.0, 0.0})[vs::kVel + 1], 0.0);
}

TEST(Dynamics, InnerLoopsDriveTheRotorsTowardsTheSetpoint) {
  HoveringVehicle h;
  const auto roll = h.Derivative({0.1, 0.0, 0.0});  // φ^d > φ: rotor 2 up, rotor 4 down
  EXPECT_GT(roll[vs::kRotor + 1], 0.0);
  EXPECT_LT(roll[vs::kRotor + 3], 0.0);
  const auto pitch = h.Derivative({0.0, 0.1, 0.0});  // θ^d > θ: rotor 3 up, rotor 1 down
  EXPECT_GT(pitch[vs::kRotor + 2], 0.0);
  EXPECT_LT(pitch[vs::kRotor + 0], 0.0);
  h.leader[vs::kEuler + 0] = 0.1;  // already rolled past a zero setpoint: torque back
  h.SetRotors(0.0, 0.0, 0.0, 0.0);
  EXPECT_LT(h.Derivative({0.0, 0.0, 0.0})[vs::kRotor + 1], 0.0);
}

TEST(Dynamics, UpwardContactForceMakesTheFollowerAccelerateUpwards) {
  const Model model = BuildModel(Scenario{});
  std::vector<double> x = Initial(model);
  for (std::size_t i = 0; i < 4; ++i)
    x[Loop::kLeader + vs::kRotor + i] += 100.0;  // leader pulls up
  double force[3];
  SensedForce(model, x, force);
  ASSERT_GT(force[2], 0.0);
  std::vector<double> dx(x.size());
  EvaluateDerivatives(model, x.data(), dx.data());
  for (std::size_t i = 0; i < 4; ++i) EXPECT_GT(dx[Loop::kFollower + vs::kRotor + i], 0.0) << i;
  // Integrate briefly: the follower's rotors speed up, then it accelerates upwards.
  for (int step = 0; step < 50; ++step) {
    EvaluateDerivatives(model, x.data(), dx.data());
    for (std::size_t i = 0; i < Loop::kSize; ++i) x[i] += 1e-3 * dx[i];
  }
  std::vector<double> later(x.size());
  EvaluateDerivatives(model, x.data(), later.data());
  EXPECT_GT(later[Loop::kFollower + vs::kVel + 2], 0.0);
}

TEST(Dynamics, LeaderAndFollowerMoveTowardsAHorizontalTarget) {
  Scenario s;
  s.manoeuvre.target = {1.0, -1.0, 0.0};
  s.simulation.horizon = 20.0;
  struct Final final : SampleObserver {
    std::vector<double> x;
    void OnSample(std::size_t, double, std::span<const double> v) override {
      x.assign(v.begin(), v.end());
    }
  } last;
  Workspace workspace;
  const RunResult run = Simulate(BuildModel(s), s.simulation, workspace, &last);
  ASSERT_EQ(run.status, RunStatus::kOk);
  EXPECT_NEAR(last.x[Loop::kLeader + vs::kPos + 0], 1.0, 0.05);
  EXPECT_NEAR(last.x[Loop::kLeader + vs::kPos + 1], -1.0, 0.05);
  // The follower is pulled the same way from its start at (−L_b, 0, 0).
  EXPECT_GT(last.x[Loop::kFollower + vs::kPos + 0], -s.payload.beam_length + 0.5);
  EXPECT_LT(last.x[Loop::kFollower + vs::kPos + 1], -0.5);
}

TEST(Dynamics, InThePaperCouplingContactVelocityEqualsLeaderVelocity) {
  const Scenario s;
  struct Gap final : SampleObserver {
    double velocity = 0.0, moved = 0.0;
    void OnSample(std::size_t, double, std::span<const double> x) override {
      for (std::size_t i = 0; i < 3; ++i) {
        velocity =
            std::max(velocity, std::abs(x[Loop::kLaw + dynamics::AdmittanceLaw::kContactVel + i] -
                                        x[Loop::kLeader + vs::kVel + i]));
        moved = std::max(moved, std::abs(x[Loop::kLeader + vs::kVel + i]));
      }
    }
  } gap;
  Workspace workspace;
  ASSERT_EQ(Simulate(BuildModel(s), s.simulation, workspace, &gap).status, RunStatus::kOk);
  EXPECT_GT(gap.moved, 0.1);  // the leader really moved
  EXPECT_LT(gap.velocity, 1e-12);
}

TEST(Model, DesignedAttitudeGainsFollowTheMassAndExplicitOnesDoNot) {
  Scenario light, heavy;
  light.payload.mass = 0.0;
  heavy.payload.mass = 5.0;
  const Model a = BuildModel(light), b = BuildModel(heavy);
  EXPECT_NEAR(a.leader.hover_speed, std::sqrt(1.0 * 9.81 / (4 * 0.14e-6)), 1e-9);
  EXPECT_NEAR(b.leader.kp_roll / a.leader.kp_roll, a.leader.hover_speed / b.leader.hover_speed,
              1e-12);
  light.attitude.gain_mode = heavy.attitude.gain_mode = AttitudeGainMode::kExplicit;
  light.attitude.explicit_gains = heavy.attitude.explicit_gains = {40, 10, 40, 10, 900, 400};
  EXPECT_EQ(BuildModel(light).leader.kp_roll, BuildModel(heavy).leader.kp_roll);
  EXPECT_EQ(BuildModel(heavy).follower.kd_yaw, 400.0);
}

}  // namespace
}  // namespace tandemtune
