// The far_end law with integral action (follower_law.hpp, docs/model.md §9): against hand
// calculations of the steady state of a hover with a thrust-constant error, the anti-windup
// clamps under rotor limits and at the integral's own limit, and the library's checks that every
// law passes (the batch lanes its scalar runs bit for bit, its Jacobian central differences').
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "hover_scenario.hpp"
#include "jacobian_check.hpp"
#include "tandemtune/core/model.hpp"
#include "tandemtune/core/part_lists.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/simulator.hpp"

namespace tandemtune {
namespace {

using Loop = dynamics::LoopOf<dynamics::PhysicalCoupling, dynamics::FarEndIntegralLaw>;
using dynamics::FarEndIntegralLaw;
constexpr std::size_t kXi = Loop::kLaw + FarEndIntegralLaw::kIntegral;

void Set(Scenario& s, const char* key, const char* value) {
  ASSERT_EQ(ApplyOverride(key, value, &s).message(), "") << key;
}

// A hover of the pinned beam on the physical coupling, far_end_integral, K_z = 50 N/m, with the
// explicit reference integrator.
Scenario Hover(const char* law, double horizon) {
  Scenario s;
  Set(s, "simulation.coupling", "physical");
  Set(s, "follower.law", law);
  Set(s, "follower.stiffness.z", "50");
  return test_support::Hover(s, horizon);
}

// The follower's plant thrust constant (1 + eps) times its design's: at its hover speed ω_h its
// rotors lift (1 + eps) m g.
Model WithThrustError(const Scenario& s, double eps) {
  Model m = BuildModel(s);
  m.follower.thrust_constant *= 1.0 + eps;
  return m;
}

// The run, and its state at the last output sample.
struct End {
  RunResult run;
  std::vector<double> state;
};
struct LastState : SampleObserver {
  std::vector<double> state;
  void OnSample(std::size_t, double, std::span<const double> x) override {
    state.assign(x.begin(), x.end());
  }
};
End Fly(const Scenario& s, const Model& m) {
  Workspace w;
  LastState last;
  const RunResult run = Simulate(m, s.simulation, w, &last);
  EXPECT_EQ(run.end_time, s.simulation.horizon);
  return {run, last.state};
}

// Steady hover with the plant's kF 5 % high: far_end keeps the standing error ΔT_F / (G K_z) of
// the spring balance, the integral law none, and its integral's share of the collective is the
// rotor-speed change that trims the thrust: ω_h (1/√(1 + ε) − 1).
TEST(FarEndIntegral, RemovesAConstantTrimErrorExactlyInSteadyState) {
  const double eps = 0.05;
  const Scenario plain = Hover("far_end", 60.0), integral = Hover("far_end_integral", 60.0);
  const Model mp = WithThrustError(plain, eps), mi = WithThrustError(integral, eps);
  const End a = Fly(plain, mp), b = Fly(integral, mi);
  ASSERT_EQ(a.run.status, RunStatus::kOk) << a.run.reason;
  ASSERT_EQ(b.run.status, RunStatus::kOk) << b.run.reason;

  // Hand calculation: the rotors trim at w = w_h / sqrt(1 + eps), so the collective's change
  // dw = w_h (1/sqrt(1 + eps) - 1) is the spring's share P_Z K_z h, h the height error.
  const double w_h = mp.follower.hover_speed;
  const double trim = w_h * (1.0 / std::sqrt(1.0 + eps) - 1.0);
  const double standing = std::abs(trim) / (plain.follower.p_z * 50.0);
  EXPECT_NEAR(std::abs(a.run.metrics.final_value), standing, 0.01 * standing);
  EXPECT_GT(std::abs(a.run.metrics.final_value), 5e-3);

  EXPECT_LT(std::abs(b.run.metrics.final_value), 1e-6);
  const double share = FarEndIntegralLaw::IntegralGain(mi) * b.state[kXi];
  EXPECT_NEAR(share, trim, 1e-4 * std::abs(trim));
}

// Anti-windup. With the rotors bounded 100 rpm above w_h and the plant's kF 6 % low (the trim
// needs about 3 % more speed), the follower sinks for the 3 s flown, its beam tilting up to 1 rad;
// the integral stops growing once the collective reaches the bound, so its share stays within
// rotor_max - w_h, where the same run without rotor bounds takes it past. With room on the rotors
// but u_I,max = 40 rpm, under what the trim needs, the share ends at 40 rpm exactly.
TEST(FarEndIntegral, AntiWindupHoldsAtTheRotorBoundAndAtItsOwnLimit) {
  Scenario bounded = Hover("far_end_integral", 3.0);
  Set(bounded, "acceptance.max_tilt", "1");
  const double w_h = BuildModel(bounded).follower.hover_speed;
  Scenario free = bounded;
  bounded.vehicle.rotor_max = w_h + 100.0;
  free.vehicle.rotor_max = 1e5;
  ASSERT_EQ(Validate(bounded).message(), "");
  const Model m = WithThrustError(bounded, -0.06), mf = WithThrustError(free, -0.06);
  ASSERT_TRUE(m.follower.rotor_limits);
  const End saturated = Fly(bounded, m), unbounded = Fly(free, mf);
  ASSERT_EQ(saturated.run.status, RunStatus::kOk) << saturated.run.reason;
  const double share = FarEndIntegralLaw::IntegralGain(m) * saturated.state[kXi];
  EXPECT_GT(share, 0.0);
  EXPECT_LE(share, 100.0 + 1e-9);
  EXPECT_GT(FarEndIntegralLaw::IntegralGain(mf) * unbounded.state[kXi], 100.0);

  Scenario limited = Hover("far_end_integral", 60.0);
  Set(limited, "follower.far_end_integral.limit", "40");
  const Model ml = WithThrustError(limited, -0.06);
  const double need = ml.follower.hover_speed * (1.0 / std::sqrt(0.94) - 1.0);
  ASSERT_GT(need, 40.0);
  const End held = Fly(limited, ml);
  ASSERT_EQ(held.run.status, RunStatus::kOk) << held.run.reason;
  EXPECT_NEAR(FarEndIntegralLaw::IntegralGain(ml) * held.state[kXi], 40.0, 1e-6);
}

// With k_I = 0 the law is far_end to the bit: the same metrics, the integral left at 0.
TEST(FarEndIntegral, WithoutItsGainIsFarEnd) {
  Scenario a;
  Set(a, "simulation.coupling", "physical");
  Set(a, "follower.law", "far_end");
  Scenario b = a;
  Set(b, "follower.law", "far_end_integral");
  Set(b, "follower.far_end_integral.gain", "0");
  Workspace w;
  const RunResult ra = Simulate(BuildModel(a), a.simulation, w);
  const RunResult rb = Simulate(BuildModel(b), b.simulation, w);
  EXPECT_EQ(std::memcmp(&ra.metrics.peak_abs, &rb.metrics.peak_abs, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&ra.metrics.final_value, &rb.metrics.final_value, sizeof(double)), 0);
}

// Its exact Jacobian in the middle of a climb against central differences.
TEST(FarEndIntegral, JacobianMatchesCentralDifferences) {
  Scenario s;
  Set(s, "simulation.coupling", "physical");
  Set(s, "follower.law", "far_end_integral");
  const Model model = BuildModel(s);
  const std::vector<double> x = StateAtSample(model, s.simulation, 400);
  std::vector<double> f(x.size()), jacobian(x.size() * x.size());
  EvaluateJacobian(model, x.data(), f.data(), jacobian.data());
  // As the physical suite's: central differences err by h^2 f''' (1e-4 relative at the stiff
  // entries) and by round-off; a wrong entry is off by its own size.
  test_support::ExpectCentralDifferences(model, x, jacobian, 1e-4, 1e-9, "far_end_integral");
}

}  // namespace
}  // namespace tandemtune
