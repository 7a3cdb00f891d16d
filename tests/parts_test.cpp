// A follower law of one's own (tests/parts/integral_law.hpp), registered with one line, runs
// through everything the library's laws run through: the scenario names it, Simulate and the sweep
// engine fly it, the baseline batch kernel's lanes are its scalar runs bit for bit, and its Jet
// Jacobian agrees with central differences.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "batch_kernel.hpp"  // BaselineBatch: the SSE2 kernel's entry for the new law
#include "jacobian_check.hpp"
#include "parts/integral_law.hpp"
#include "tandemtune/core/batch.hpp"
#include "tandemtune/core/compose.hpp"
#include "tandemtune/core/model.hpp"
#include "tandemtune/core/scenario_schema.hpp"
#include "tandemtune/optimize/grid.hpp"
#include "tandemtune/optimize/sweep.hpp"

namespace tandemtune {
namespace {

// The one line.
const FollowerLawKind kIntegral = RegisterFollowerLaw<test_parts::IntegralLaw, BaselineBatch>();

bool SameBits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

Scenario WithLaw(double mass, double pz) {
  Scenario s;
  double law = 0.0;
  EXPECT_EQ(ParseValue(*FindParameter("follower.law"), "test_integral", &law).message(), "");
  FindParameter("follower.law")->set(s, law);
  s.payload.mass = mass;
  s.follower.p_z = pz;
  return s;
}

TEST(Parts, TheScenarioNamesARegisteredLawAndComposesItWithEveryCoupling) {
  const auto names = FollowerLawNames();
  ASSERT_EQ(names.size(), 6u);
  EXPECT_EQ(names[5], "test_integral");
  EXPECT_EQ(static_cast<std::size_t>(kIntegral), 5u);
  Scenario s = WithLaw(2.5, 140.0);
  EXPECT_EQ(s.follower.law, kIntegral);
  EXPECT_STREQ(ToString(s.follower.law), "test_integral");
  EXPECT_EQ(Validate(s).message(), "");
  const Model paper = BuildModel(s);
  EXPECT_EQ(paper.composition->law, "test_integral");
  EXPECT_EQ(paper.composition->sensor, "force_imu");
  EXPECT_EQ(paper.layout->Block("follower_law").size, 10u);
  s.simulation.coupling = Coupling::kPhysical;
  EXPECT_EQ(Validate(s).message(), "");
  const Model physical = BuildModel(s);
  EXPECT_EQ(physical.composition->sensor, "grip");
  EXPECT_TRUE(physical.composition->has_beam);
  // Its own setting is a scenario key with its range and its default, in the model.
  const ParameterInfo* ratio = FindParameter("follower.test_integral.ratio");
  ASSERT_NE(ratio, nullptr);
  EXPECT_EQ(ratio->get(s), 0.2);
  EXPECT_EQ(physical.law_settings.values[0], 0.2);
  EXPECT_EQ(CheckValue(*ratio, -1.0).message(), "must be in [0, 100] (got -1)");
  Scenario bad = s;
  ratio->set(bad, 150.0);
  EXPECT_EQ(Validate(bad).message(), "follower.test_integral.ratio: must be in [0, 100] (got 150)");
  ratio->set(bad, 0.5);
  EXPECT_EQ(BuildModel(bad).law_settings.values[0], 0.5);
  // A name is a law's once.
  EXPECT_THROW(RegisterFollowerLaw<test_parts::IntegralLaw>(), std::logic_error);
  // The choice's range lists it, and a name that is not a law is still refused.
  double value = 0.0;
  EXPECT_EQ(ParseValue(*FindParameter("follower.law"), "nonsense", &value).message(),
            "must be one of force | far_end | position | far_end_integral | force_washout | "
            "test_integral (got 'nonsense')");
}

TEST(Parts, SimulateFliesTheLawAndAgreesWithATightReference) {
  const Scenario s = WithLaw(2.5, 140.0);
  const Model model = BuildModel(s);
  Workspace workspace;
  const RunResult fast = Simulate(model, s.simulation, workspace);
  ASSERT_EQ(fast.status, RunStatus::kOk) << fast.reason;
  SimulationParams tight = s.simulation;
  tight.integrator = IntegratorKind::kCvode;
  tight.rtol = 1e-11;
  tight.atol = 1e-13;
  const RunResult reference = Simulate(model, tight, workspace);
  ASSERT_EQ(reference.status, RunStatus::kOk) << reference.reason;
  EXPECT_NEAR(fast.metrics.peak_abs, reference.metrics.peak_abs, 1e-5);
  EXPECT_NEAR(fast.metrics.final_value, reference.metrics.final_value, 1e-5);
  // The integral acts: the same gains without it (the article's law) fly otherwise; at a ratio of
  // 0 the law is the article's, to the integrators' accuracy.
  Scenario plain = s;
  plain.follower.law = FollowerLawKind::kForce;
  const RunResult force = Simulate(BuildModel(plain), plain.simulation, workspace);
  ASSERT_EQ(force.status, RunStatus::kOk);
  EXPECT_GT(std::abs(force.metrics.final_value - fast.metrics.final_value), 1e-4);
  Scenario none = s;
  FindParameter("follower.test_integral.ratio")->set(none, 0.0);
  const RunResult zero = Simulate(BuildModel(none), none.simulation, workspace);
  ASSERT_EQ(zero.status, RunStatus::kOk);
  EXPECT_NEAR(zero.metrics.peak_abs, force.metrics.peak_abs, 1e-6);
  EXPECT_NEAR(zero.metrics.final_value, force.metrics.final_value, 1e-6);
}

TEST(Parts, TheSweepEngineRunsItPointByPointAsSimulateDoes) {
  const Scenario base = WithLaw(2.5, 140.0);
  SweepGrid grid;
  ASSERT_EQ(grid.AddAxis({FindParameter("payload.mass"), {1.0, 4.0}}).message(), "");
  ASSERT_EQ(grid.AddAxis({FindParameter("follower.p_z"), {80.0, 140.0, 200.0}}).message(), "");
  ASSERT_EQ(grid.ValidatePoints(base).message(), "");
  std::vector<PointResult> results(grid.size());
  SweepOptions options;
  options.threads = 2;
  RunSweep(base, grid, results, options);
  Workspace workspace;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const Scenario s = grid.ScenarioAt(base, i);
    const RunResult run = Simulate(BuildModel(s), s.simulation, workspace);
    ASSERT_EQ(results[i].status, run.status) << i;
    EXPECT_TRUE(SameBits(results[i].objective, run.metrics.peak_abs)) << i;
  }
}

TEST(Parts, TheBaselineBatchKernelsLanesAreTheScalarRunsBitForBit) {
  const std::unique_ptr<BatchKernel> kernel = MakeBaselineBatchKernel();
  if (kernel == nullptr) GTEST_SKIP() << "no SIMD kernel on this machine";
  std::vector<Scenario> scenarios = {WithLaw(1.0, 90.0), WithLaw(1.0, 170.0)};
  std::vector<Model> models;
  for (const Scenario& s : scenarios) models.push_back(BuildModel(s));
  ASSERT_TRUE(kernel->Supports(*models[0].composition));
  const SimulationParams resolved = ResolveRun(models[0], scenarios[0].simulation);
  ASSERT_EQ(resolved, ResolveRun(models[1], scenarios[1].simulation));
  ASSERT_TRUE(Batchable(models[0], resolved));
  std::vector<const Model*> lanes = {&models[0], &models[1]};
  std::vector<RunResult> batched(2);
  bool rerun[2] = {true, true};
  kernel->Run(lanes, resolved, batched, std::span<bool>(rerun, 2), {});
  Workspace workspace;
  for (std::size_t j = 0; j < 2; ++j) {
    ASSERT_FALSE(rerun[j]) << j;
    const RunResult scalar = Simulate(models[j], scenarios[j].simulation, workspace);
    ASSERT_EQ(batched[j].status, scalar.status);
    EXPECT_EQ(batched[j].stats.rhs_evals, scalar.stats.rhs_evals);
    for (auto [a, b] : {std::pair{batched[j].metrics.peak_abs, scalar.metrics.peak_abs},
                        {batched[j].metrics.rms, scalar.metrics.rms},
                        {batched[j].metrics.iae, scalar.metrics.iae},
                        {batched[j].metrics.final_value, scalar.metrics.final_value},
                        {batched[j].metrics.growth, scalar.metrics.growth}}) {
      EXPECT_TRUE(SameBits(a, b)) << a << " against " << b;
    }
  }
  // The CPU's own kernel was built without the law: it says so, and SimulateEach runs it alone.
  const std::unique_ptr<BatchKernel> cpu = MakeBatchKernel();
  if (cpu != nullptr && std::string(cpu->instruction_set()) != "sse2") {
    EXPECT_FALSE(cpu->Supports(*models[0].composition));
  }
}

TEST(Parts, ItsJetJacobianAgreesWithCentralDifferences) {
  const Scenario s = WithLaw(2.5, 140.0);
  const Model model = BuildModel(s);
  const std::vector<double> x = StateAtSample(model, s.simulation, 400);  // mid-climb, 1.6 s
  const std::size_t n = x.size();
  ASSERT_EQ(n, model.layout->size());
  std::vector<double> dx(n), jacobian(n * n);
  EvaluateJacobian(model, x.data(), dx.data(), jacobian.data());
  const std::size_t nonzero =
      test_support::ExpectCentralDifferences(model, x, jacobian, 1e-5, 0.0, "test_integral");
  // Its signal is its state, in the time series before the coupling's.
  const auto& signals = model.layout->signals();
  const std::size_t at = model.layout->FindSignal("integral_err_z_Ns");
  ASSERT_LT(at, signals.size());
  EXPECT_EQ(at, model.layout->FindSignal("follower_rotor4_rpm") + 1);
  std::vector<double> values(signals.size());
  EvaluateSignals(model, x, values);
  const std::size_t integral_state = model.layout->Block("follower_law").offset + 9;
  EXPECT_TRUE(SameBits(values[at], x[integral_state]));
  EXPECT_NE(values[at], 0.0);
  // The integral's row: d(∫e_z)/dt = e_z depends on the follower's height.
  const std::size_t integral = model.layout->Block("follower_law").offset + 9;
  const std::size_t follower_z = model.layout->follower_height();
  EXPECT_NE(jacobian[follower_z * n + integral], 0.0);
  EXPECT_GT(nonzero, 200u);
}

}  // namespace
}  // namespace tandemtune
