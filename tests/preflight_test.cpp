// The pre-flight routine (uncertainty.cpp, docs/model.md §13): its estimates against their
// analytic values without noise, its residual noise against an independent simulation of the
// sensor's held noise, what it removes in closed loop, and the step a coupling cannot do.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "tandemtune/core/disturbance.hpp"
#include "tandemtune/core/model.hpp"
#include "tandemtune/core/scenario_schema.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/simulator.hpp"
#include "tandemtune/core/uncertainty.hpp"

namespace tandemtune {
namespace {

Scenario With(std::initializer_list<std::pair<const char*, const char*>> sets) {
  Scenario s;
  for (const auto& [key, value] : sets)
    EXPECT_EQ(ApplyOverride(key, value, &s).message(), "") << key;
  EXPECT_EQ(Validate(s).message(), "");
  return s;
}

// Biases, a wrong told mass and a wrong kF, no noise.
Scenario Erroneous(const char* hover) {
  return With({{"simulation.coupling", "physical"},
               {"payload.mass", "2.5"},
               {"disturbance.force_sensor.bias", "0.3"},
               {"disturbance.imu.accel_bias", "0.05"},
               {"disturbance.mass_estimate", "0.2"},
               {"uncertainty.thrust_constant", "0.05"},
               {"monte_carlo.samples", "8"},
               {"preflight.hover", hover}});
}

// Without noise the tare leaves no offset, the static force of the level pinned beam gives the
// payload's mass, and the hover speed gives the plant's kF: kF = m g / (4 ω_h²).
TEST(Preflight, WithoutNoiseItsEstimatesAreExact) {
  const Scenario none = Erroneous("0"), routine = Erroneous("10");
  bool mass_was_wrong = false, kf_was_wrong = false;
  for (std::uint64_t k = 0; k < 8; ++k) {
    const Model told = BuildSampleModel(none, DrawSample(none, k));
    const Model m = BuildSampleModel(routine, DrawSample(routine, k));
    mass_was_wrong |= std::abs(told.beam.estimated_mass - 2.5) > 0.05;
    kf_was_wrong |=
        std::abs(told.follower.thrust_constant / told.follower.design_thrust_constant - 1.0) > 0.01;
    for (int i = 0; i < 3; ++i) {
      EXPECT_NE(told.disturbance.force_bias[i], 0.0);
      EXPECT_EQ(m.disturbance.force_bias[i], 0.0);
      EXPECT_EQ(m.disturbance.accel_bias[i], 0.0);
    }
    EXPECT_DOUBLE_EQ(m.beam.estimated_mass, 2.5);
    const double held = m.follower.mass + 0.5 * 2.5;
    const double kf = held * routine.gravity / (4.0 * std::pow(m.follower.hover_speed, 2));
    EXPECT_NEAR(kf, m.follower.thrust_constant, 1e-14 * m.follower.thrust_constant);
  }
  EXPECT_TRUE(mass_was_wrong && kf_was_wrong);  // the samples did have something to remove
}

// Without a tare, the static reading carries the bias into the mass: m̂ = m_P − 2 b_z / g.
TEST(Preflight, WithoutATareTheBiasReachesTheMassRead) {
  Scenario s = Erroneous("10");
  ASSERT_EQ(ApplyOverride("preflight.tare", "off", &s).message(), "");
  const Scenario none = Erroneous("0");
  for (std::uint64_t k = 0; k < 8; ++k) {
    const Model m = BuildSampleModel(s, DrawSample(s, k));
    const double b_z = BuildSampleModel(none, DrawSample(none, k)).disturbance.force_bias[2];
    EXPECT_NE(b_z, 0.0);
    EXPECT_EQ(m.disturbance.force_bias[2], b_z);
    EXPECT_DOUBLE_EQ(m.beam.estimated_mass, 2.5 - 2.0 * b_z / s.gravity);
  }
}

// With noise, the tare leaves the average of the sensor's held noise over T_h. Its spread across
// 4000 samples against the same average of a first-order sequence simulated here, with its own
// generator (σ 0.3 N, 50 Hz, held every 4 ms, T_h = 8 s), and of a white one.
TEST(Preflight, TheTareLeavesTheNoisesAverageOverTheHover) {
  for (const char* bandwidth : {"50", "0"}) {
    const Scenario s = With({{"simulation.coupling", "physical"},
                             {"disturbance.force_sensor.noise", "0.3"},
                             {"disturbance.force_sensor.bandwidth", bandwidth},
                             {"monte_carlo.samples", "4000"},
                             {"preflight.hover", "8"}});
    const int n = 4000, holds = 2000;
    double tool = 0.0, here = 0.0;
    const double rho = std::string(bandwidth) == "0" ? 0.0 : std::exp(-2.0 * M_PI * 50.0 * 0.004);
    std::mt19937_64 engine(7);
    std::normal_distribution<double> normal;
    for (int k = 0; k < n; ++k) {
      const double r = BuildSampleModel(s, DrawSample(s, k)).disturbance.force_bias[0];
      tool += r * r;
      double x = 0.3 * normal(engine), sum = 0.0;  // stationary start, then AR(1)
      for (int j = 0; j < holds; ++j) {
        sum += x;
        x = rho * x + 0.3 * std::sqrt(1.0 - rho * rho) * normal(engine);
      }
      here += std::pow(sum / holds, 2);
    }
    EXPECT_NEAR(std::sqrt(tool / n), std::sqrt(here / n), 0.06 * std::sqrt(here / n))
        << "bandwidth " << bandwidth;
  }
}

// The offset's drift, a random walk from the ground tare: its value when the climb starts and its
// average over the hover (which the mass read sees) against a Brownian path simulated here by
// fine steps, and the held force reading's spread growing as q²(T_h + t) through the climb.
TEST(Preflight, TheDriftRunsFromTheTareThroughTheHoverIntoTheClimb) {
  const double q = 0.05, hover = 8.0, g = 9.81;
  const Scenario s = With({{"simulation.coupling", "physical"},
                           {"payload.mass", "2.5"},
                           {"disturbance.force_sensor.drift", "0.05"},
                           {"monte_carlo.samples", "4000"},
                           {"preflight.hover", "8"}});
  const int n = 4000, steps = 400;
  const std::size_t holds = 2500;  // 10 s of the climb at the 4 ms hold
  double tool_b = 0.0, tool_m = 0.0, tool_bm = 0.0, tool_late = 0.0;
  double here_b = 0.0, here_m = 0.0, here_bm = 0.0;
  std::mt19937_64 engine(11);
  std::normal_distribution<double> normal;
  for (int k = 0; k < n; ++k) {
    const Model m = BuildSampleModel(s, DrawSample(s, k));
    const double b = m.disturbance.force_drift_start[2];
    const double mean = -0.5 * g * (m.beam.estimated_mass - 2.5);  // m̂ = m − 2 M / g
    tool_b += b * b, tool_m += mean * mean, tool_bm += b * mean;
    DisturbanceGenerator generator;
    generator.Reset(m.disturbance);
    generator.Advance(0);
    tool_late += std::pow(generator.Advance(holds).Of<dynamics::ForceSensorError>()[2], 2);
    double w = 0.0, sum = 0.0;
    const double dt = hover / steps;
    for (int j = 0; j < steps; ++j) {
      const double dw = q * std::sqrt(dt) * normal(engine);
      sum += w + 0.5 * dw;  // the path's average over the step, to first order
      w += dw;
    }
    here_b += w * w, here_m += std::pow(sum / steps, 2), here_bm += w * sum / steps;
  }
  EXPECT_NEAR(std::sqrt(tool_b / n), std::sqrt(here_b / n), 0.06 * std::sqrt(here_b / n));
  EXPECT_NEAR(std::sqrt(tool_m / n), std::sqrt(here_m / n), 0.06 * std::sqrt(here_m / n));
  EXPECT_NEAR(tool_bm / std::sqrt(tool_b * tool_m), here_bm / std::sqrt(here_b * here_m), 0.05);
  const double late = q * std::sqrt(hover + 0.004 * holds);
  EXPECT_NEAR(std::sqrt(tool_late / n), late, 0.06 * late);
}

// In closed loop: a hover of the pinned beam with a wrong told mass and kF, no noise. far_end
// holds the spring's standing error without the routine and none after it.
TEST(Preflight, RemovesTheStandingErrorOfAWrongMassAndThrustConstant) {
  const auto hover = [](const char* preflight) {
    return With({{"simulation.coupling", "physical"},
                 {"follower.law", "far_end"},
                 {"follower.stiffness.z", "50"},
                 {"payload.mass", "2.5"},
                 {"manoeuvre.target.x", "0"},
                 {"manoeuvre.target.y", "0"},
                 {"manoeuvre.target.z", "0"},
                 {"acceptance.min_progress", "0"},
                 {"simulation.horizon", "40"},
                 {"simulation.integrator", "cvode"},
                 {"simulation.cvode_method", "bdf"},
                 {"simulation.cvode_rtol", "1e-10"},
                 {"simulation.cvode_atol", "1e-12"},
                 {"disturbance.mass_estimate", "0.2"},
                 {"uncertainty.thrust_constant", "0.05"},
                 {"monte_carlo.samples", "4"},
                 {"preflight.hover", preflight}});
  };
  const Scenario none = hover("0"), routine = hover("10");
  Workspace w;
  for (std::uint64_t k = 0; k < 4; ++k) {
    const RunResult before =
        Simulate(BuildSampleModel(none, DrawSample(none, k)), none.simulation, w);
    const RunResult after =
        Simulate(BuildSampleModel(routine, DrawSample(routine, k)), routine.simulation, w);
    ASSERT_EQ(before.status, RunStatus::kOk) << before.reason;
    ASSERT_EQ(after.status, RunStatus::kOk) << after.reason;
    EXPECT_GT(std::abs(before.metrics.final_value), 3e-4) << k;
    EXPECT_LT(std::abs(after.metrics.final_value), 1e-6) << k;
  }
}

TEST(Preflight, AStepTheCouplingCannotDoIsRefused) {
  Scenario s;
  ASSERT_EQ(ApplyOverride("preflight.hover", "10", &s).message(), "");
  EXPECT_EQ(Validate(s).message(),
            "preflight.mass_from_force: needs a grip that carries the beam (simulation.coupling = "
            "physical); set it off or preflight.hover = 0");
  ASSERT_EQ(ApplyOverride("preflight.mass_from_force", "off", &s).message(), "");
  EXPECT_EQ(Validate(s).message(), "");
  EXPECT_EQ(ApplyOverride("preflight.hover", "-1", &s).message(),
            "preflight.hover: must be in [0, 600] (got -1)");
  ASSERT_EQ(ApplyOverride("preflight.gain_scaling", "on", &s).message(), "");
  ASSERT_EQ(ApplyOverride("preflight.hover_thrust", "off", &s).message(), "");
  EXPECT_EQ(Validate(s).message(),
            "preflight.gain_scaling: scales by the hover speed the routine learns; needs "
            "preflight.hover > 0 and preflight.hover_thrust on");
}

// The dimensionless gain G = P_Z · 2 m g / ω_h (M61a): with the learnt hover speed, P_Z and D_Z
// scale by ω̂_h / ω_h, which with the mass read exactly is √(kF,design / kF,true), so that the loop
// gain 8 kF ω_h P_Z / m is the design's in every sample.
TEST(Preflight, TheGainScalingKeepsTheDesignsLoopGain) {
  Scenario s = Erroneous("10");
  ASSERT_EQ(ApplyOverride("preflight.gain_scaling", "on", &s).message(), "");
  ASSERT_EQ(Validate(s).message(), "");
  const Model design = BuildModel(s);
  for (std::uint64_t k = 0; k < 8; ++k) {
    const Model m = BuildSampleModel(s, DrawSample(s, k));
    const double kf = m.follower.thrust_constant, kf_design = m.follower.design_thrust_constant;
    const double ratio = std::sqrt(kf_design / kf);
    EXPECT_NEAR(m.admittance.p_z, design.admittance.p_z * ratio, 1e-12 * design.admittance.p_z);
    EXPECT_NEAR(m.admittance.d_z, design.admittance.d_z * ratio, 1e-12 * design.admittance.d_z);
    const double loop = 8.0 * kf * m.follower.hover_speed * m.admittance.p_z;
    const double designed = 8.0 * kf_design * design.follower.hover_speed * design.admittance.p_z;
    EXPECT_NEAR(loop, designed, 1e-12 * designed) << k;
  }
}

}  // namespace
}  // namespace tandemtune
