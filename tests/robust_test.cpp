// Monte Carlo of model error (docs/robust.md): the generator's draws, the samples' truth, the
// objectives over samples, and the points that carry them.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "tandemtune/core/internal/random.hpp"
#include "tandemtune/core/model.hpp"
#include "tandemtune/core/scenario_schema.hpp"
#include "tandemtune/core/uncertainty.hpp"
#include "tandemtune/optimize/sweep.hpp"

namespace tandemtune {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(RandomStream, IsAPureFunctionOfSeedSampleStreamAndIndex) {
  const RandomStream a(7, 3, 2), b(7, 3, 2), other_seed(8, 3, 2), other_sample(7, 4, 2),
      other_stream(7, 3, 5);
  for (std::uint64_t i = 0; i < 100; ++i) {
    EXPECT_EQ(a.Uniform(i), b.Uniform(i));
    EXPECT_EQ(a.Normal(i), b.Normal(i));
  }
  EXPECT_NE(a.Uniform(0), other_seed.Uniform(0));
  EXPECT_NE(a.Uniform(0), other_sample.Uniform(0));
  EXPECT_NE(a.Uniform(0), other_stream.Uniform(0));
  EXPECT_NE(a.Uniform(0), a.Uniform(1));
}

TEST(RandomStream, DrawsHaveTheirDistributionsMoments) {
  const int n = 200000;
  const RandomStream r(1, 0, 0);
  double su = 0, suu = 0, sz = 0, szz = 0, szzzz = 0;
  for (int i = 0; i < n; ++i) {
    const double u = r.Uniform(static_cast<std::uint64_t>(i));
    ASSERT_GT(u, 0.0);
    ASSERT_LE(u, 1.0);
    su += u, suu += u * u;
    const double z = r.Normal(static_cast<std::uint64_t>(i));
    sz += z, szz += z * z, szzzz += z * z * z * z;
  }
  // Five standard errors: 1/√(12 n) for the uniform mean, √(2/n) for the normal variance.
  EXPECT_NEAR(su / n, 0.5, 5 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(suu / n - (su / n) * (su / n), 1.0 / 12, 5 * std::sqrt(1.0 / 180 / n));
  EXPECT_NEAR(sz / n, 0.0, 5 / std::sqrt(n));
  EXPECT_NEAR(szz / n, 1.0, 5 * std::sqrt(2.0 / n));
  EXPECT_NEAR(szzzz / n, 3.0, 5 * std::sqrt(96.0 / n));  // kurtosis of a normal
}

TEST(Aggregate, TheObjectivesOfAKnownSample) {
  std::vector<double> v = {5, 1, 4, 2, 3, 10, 6, 8, 7, 9};
  EXPECT_DOUBLE_EQ(Aggregate(ObjectiveKind::kMean, 0.9, v), 5.5);
  EXPECT_EQ(Aggregate(ObjectiveKind::kQuantile, 0.9, v), 9.0);   // the 9th of 10
  EXPECT_EQ(Aggregate(ObjectiveKind::kQuantile, 0.5, v), 5.0);   // the 5th
  EXPECT_EQ(Aggregate(ObjectiveKind::kQuantile, 0.51, v), 6.0);  // ⌈5.1⌉ = 6th
  EXPECT_EQ(Aggregate(ObjectiveKind::kWorst, 0.9, v), 10.0);
  EXPECT_DOUBLE_EQ(Aggregate(ObjectiveKind::kCvar, 0.8, v), 9.5);   // mean of the worst 2
  EXPECT_DOUBLE_EQ(Aggregate(ObjectiveKind::kCvar, 0.75, v), 9.0);  // worst ⌈2.5⌉ = 3
  EXPECT_TRUE(std::isnan(Aggregate(ObjectiveKind::kNominal, 0.9, v)));
  // A sample that is not ok counts as +inf: the worst sees it, the median does not.
  std::vector<double> failed = {1, 2, 3, kInf};
  EXPECT_EQ(Aggregate(ObjectiveKind::kWorst, 0.5, failed), kInf);
  EXPECT_EQ(Aggregate(ObjectiveKind::kQuantile, 0.5, failed), 2.0);
  EXPECT_EQ(Aggregate(ObjectiveKind::kMean, 0.5, failed), kInf);
}

Scenario Uncertain() {
  Scenario s;
  s.payload.mass = 2.0;
  s.follower.p_z = 150.0;
  s.uncertainty.thrust_constant = 0.05;
  s.uncertainty.rotor_time_constant = 0.1;
  s.disturbance.mass_estimate = 0.1;
  s.monte_carlo.samples = 8;
  return s;
}

TEST(DrawSample, FactorsLieInTheirSpreadAndAreTheSameAtEveryGain) {
  Scenario s = Uncertain();
  Scenario other_gain = s;
  other_gain.follower.p_z = 60.0;
  double low = 2, high = 0;
  for (std::uint64_t k = 0; k < 2000; ++k) {
    const PlantSample p = DrawSample(s, k), q = DrawSample(other_gain, k);
    EXPECT_EQ(p.leader.thrust_constant, q.leader.thrust_constant);  // common random numbers
    EXPECT_EQ(p.mass_estimate, q.mass_estimate);
    for (double f : {p.leader.thrust_constant, p.follower.thrust_constant}) {
      ASSERT_GE(f, 0.95);
      ASSERT_LE(f, 1.05);
      low = std::min(low, f), high = std::max(high, f);
    }
    EXPECT_EQ(p.leader.drag_constant, 1.0);  // no spread: exactly the design
    EXPECT_NE(p.leader.thrust_constant, p.follower.thrust_constant);  // each vehicle its own
  }
  EXPECT_LT(low, 0.951);
  EXPECT_GT(high, 1.049);
  // Normal spreads: σ = spread, clipped at 4 σ.
  s.uncertainty.distribution = SpreadDistribution::kNormal;
  double sum = 0, sum2 = 0;
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    const double f = DrawSample(s, static_cast<std::uint64_t>(k)).leader.thrust_constant - 1.0;
    ASSERT_LE(std::abs(f), 4 * 0.05 + 1e-15);
    sum += f, sum2 += f * f;
  }
  EXPECT_NEAR(std::sqrt(sum2 / n - (sum / n) * (sum / n)), 0.05, 0.05 * 5 / std::sqrt(2.0 * n));
}

TEST(BuildSampleModel, TheTruthChangesTheBodiesAndNotTheControllers) {
  const Scenario s = Uncertain();
  const Model nominal = BuildModel(s);
  PlantSample p;
  p.leader.thrust_constant = 0.95;
  p.follower.rotor_time_constant = 1.2;
  p.mass_estimate = 1.1;
  const Model m = BuildSampleModel(s, p);
  EXPECT_EQ(m.leader.thrust_constant, 0.95 * s.vehicle.thrust_constant);
  EXPECT_EQ(m.leader.design_thrust_constant, s.vehicle.thrust_constant);
  EXPECT_DOUBLE_EQ(m.follower.rotor_rate, 1.0 / (1.2 * s.vehicle.rotor_time_constant));
  // The controllers were designed for m̂ = 2.2 kg; the bodies carry the true 2 kg.
  EXPECT_DOUBLE_EQ(m.follower.trim_mass, s.vehicle.mass + 0.5 * 2.2);
  EXPECT_DOUBLE_EQ(m.follower.mass, s.vehicle.mass + 0.5 * 2.0);
  EXPECT_GT(m.leader.hover_speed, nominal.leader.hover_speed);  // ω_h for the heavier estimate
  EXPECT_GT(m.leader.kp_roll, 0.0);
  // Every factor 1: the nominal model, bit for bit, and the same run.
  const Model same = BuildSampleModel(s, PlantSample{});
  EXPECT_EQ(same.leader.kp_roll, nominal.leader.kp_roll);
  EXPECT_EQ(same.follower.mass, nominal.follower.mass);
  Workspace w;
  EXPECT_EQ(Simulate(same, s.simulation, w).metrics.peak_abs,
            Simulate(nominal, s.simulation, w).metrics.peak_abs);
}

TEST(EvaluatePoint, ZeroSpreadSamplesAreTheNominalRunExactly) {
  Scenario s;
  s.payload.mass = 3.0;
  s.monte_carlo.samples = 3;
  s.tuning.objective = ObjectiveKind::kWorst;
  Workspace w;
  const PointResult p = EvaluatePoint(s, w);
  Scenario nominal = s;
  nominal.monte_carlo.samples = 1;
  const PointResult q = EvaluatePoint(nominal, w);
  EXPECT_EQ(q.samples, 0);  // not Monte Carlo at all
  ASSERT_EQ(p.samples, 3);
  EXPECT_EQ(p.samples_ok, 3);
  EXPECT_EQ(p.objective, q.objective);
  EXPECT_EQ(p.sample_median, q.objective);
  EXPECT_EQ(p.sample_worst, q.objective);
  EXPECT_EQ(p.metrics.peak_abs, q.metrics.peak_abs);
}

// A thrust constant 5 % off costs the follower the beam's level: the article's observation that
// a schedule tuned on the nominal model fails off it. The robust objectives order as they must.
TEST(EvaluatePoint, ModelErrorRaisesTheErrorAndTheObjectivesOrder) {
  Scenario s = Uncertain();
  Workspace w;
  const PointResult p = EvaluatePoint(s, w);
  ASSERT_EQ(p.samples, 8);
  EXPECT_EQ(p.samples_ok, 8);
  EXPECT_EQ(p.objective, p.metrics.peak_abs);  // nominal: the nominal run's metric
  EXPECT_GT(p.sample_median, 2 * p.objective);
  EXPECT_LE(p.sample_median, p.sample_p95);
  EXPECT_LE(p.sample_p95, p.sample_worst);
  const auto objective = [&](ObjectiveKind kind) {
    s.tuning.objective = kind;
    const PointResult r = EvaluatePoint(s, w);
    EXPECT_EQ(r.sample_worst, p.sample_worst) << ToString(kind);  // the same samples
    return r.objective;
  };
  EXPECT_DOUBLE_EQ(objective(ObjectiveKind::kMean), p.sample_mean);
  EXPECT_EQ(objective(ObjectiveKind::kWorst), p.sample_worst);
  const double q90 = objective(ObjectiveKind::kQuantile), cvar90 = objective(ObjectiveKind::kCvar);
  EXPECT_GE(q90, p.sample_median);
  EXPECT_GE(cvar90, q90);  // the mean beyond the quantile
  EXPECT_LE(cvar90, p.sample_worst);
  s.monte_carlo.seed = 2;
  EXPECT_NE(EvaluatePoint(s, w).sample_worst, p.sample_worst);
}

TEST(GainSchedule, ASampleFliesTheScheduleAtTheMassItIsTold) {
  Scenario s;
  s.payload.mass = 2.5;
  s.disturbance.mass_estimate = 0.1;
  s.monte_carlo.samples = 4;
  s.tuning.objective = ObjectiveKind::kWorst;
  const auto pz = [](double m) { return 100.0 + 20.0 * m; };
  const GainSchedule schedule{{{FindParameter("follower.p_z"), pz}}};
  s.follower.p_z = pz(s.payload.mass);  // the nominal run knows the mass
  Workspace w;
  const PointResult scheduled = EvaluatePoint(s, w, {}, &schedule);
  // By hand: sample k's controllers at P_Z = S(m̂_k), m̂_k = m (1 + s u_k).
  double worst = 0.0;
  bool moved = false;
  for (std::uint64_t k = 0; k < 4; ++k) {
    const PlantSample sample = DrawSample(s, k);
    Scenario told = s;
    told.follower.p_z = pz(s.payload.mass * sample.mass_estimate);
    moved = moved || told.follower.p_z != s.follower.p_z;
    const RunResult r = Simulate(BuildSampleModel(told, sample), s.simulation, w);
    ASSERT_EQ(r.status, RunStatus::kOk);
    worst = std::max(worst, r.metrics.peak_abs);
  }
  EXPECT_TRUE(moved);
  EXPECT_EQ(scheduled.objective, worst);
  // At the true mass instead the samples differ; a flat schedule is no schedule at all.
  EXPECT_NE(EvaluatePoint(s, w).objective, scheduled.objective);
  const GainSchedule flat{{{FindParameter("follower.p_z"), [](double) { return 150.0; }}}};
  EXPECT_EQ(EvaluatePoint(s, w, {}, &flat).objective, EvaluatePoint(s, w).objective);
}

}  // namespace
}  // namespace tandemtune
