// The integrators against each other, RK4's order, the shape of the tuning problem, and runs that
// end badly (docs/model.md §5).
#include "tandemtune/core/simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "tandemtune/core/internal/dynamics.hpp"
#include "tandemtune/core/model.hpp"

namespace tandemtune {
namespace {

namespace vs = vehicle_state;
using Loop = dynamics::PaperForceLoop;

// These tests are of the fixed-step RK4 at 4 ms (docs/model.md §5); the fast path has its own
// below.
Scenario At(double mass, double pz, IntegratorKind integrator = IntegratorKind::kRk4) {
  Scenario s;
  s.payload.mass = mass;
  s.follower.p_z = pz;
  s.simulation.integrator = integrator;
  return s;
}

RunResult RunOnce(const Scenario& s, SampleObserver* observer = nullptr) {
  Workspace workspace;
  return Simulate(BuildModel(s), s.simulation, workspace, observer);
}

Scenario Cvode(Scenario s, double rtol) {
  s.simulation.integrator = IntegratorKind::kCvode;
  s.simulation.rtol = rtol;
  s.simulation.atol = rtol * 1e-2;
  return s;
}

class IntegratorsAgree : public ::testing::TestWithParam<double> {};

TEST_P(IntegratorsAgree, Rk4At4msMatchesCvodeOnPeakAndFinalErrZ) {
  const Scenario s = At(5.0, GetParam());
  const RunResult rk4 = RunOnce(s);
  const RunResult cvode = RunOnce(Cvode(s, 1e-10));
  ASSERT_EQ(rk4.status, RunStatus::kOk);
  ASSERT_EQ(cvode.status, RunStatus::kOk);
  EXPECT_EQ(rk4.samples, 3751u);
  EXPECT_EQ(cvode.samples, 3751u);
  std::printf("P_Z = %g: peak |Err_z| rk4 %.12f cvode %.12f (diff %.2e), final diff %.2e m\n",
              GetParam(), rk4.metrics.peak_abs, cvode.metrics.peak_abs,
              std::abs(rk4.metrics.peak_abs - cvode.metrics.peak_abs),
              std::abs(rk4.metrics.final_value - cvode.metrics.final_value));
  EXPECT_NEAR(rk4.metrics.peak_abs, cvode.metrics.peak_abs, 1e-7);
  EXPECT_NEAR(rk4.metrics.final_value, cvode.metrics.final_value, 1e-7);
  EXPECT_NEAR(rk4.metrics.rms, cvode.metrics.rms, 1e-7);
  EXPECT_EQ(rk4.stats.steps, 3750);
  EXPECT_EQ(rk4.stats.rhs_evals, 4 * 3750);
  EXPECT_GT(cvode.stats.rhs_evals, 0);
}

INSTANTIATE_TEST_SUITE_P(AtFiveKilograms, IntegratorsAgree, ::testing::Values(40.0, 120.0, 200.0));

// Err_z at every output sample.
struct ErrZTrace final : SampleObserver {
  std::vector<double> err;
  void OnSample(std::size_t, double, std::span<const double> x) override {
    err.push_back(x[Loop::kLeader + vs::kPos + 2] - x[Loop::kFollower + vs::kPos + 2]);
  }
};

TEST(Rk4, ConvergesAtFourthOrder) {
  // Output every 32 ms so that every step divides it; horizon 469 × 32 ms.
  Scenario s = At(5.0, 120.0);
  s.simulation.output_step = 0.032;
  s.simulation.horizon = 469 * 0.032;
  auto trace = [&](double step) {
    Scenario t = s;
    t.simulation.rk4_step = step;
    EXPECT_EQ(Validate(t).message(), "");
    ErrZTrace e;
    EXPECT_EQ(RunOnce(t, &e).status, RunStatus::kOk);
    return e.err;
  };
  const std::vector<double> reference = trace(0.0005);
  std::vector<double> errors;
  for (double step : {0.032, 0.016, 0.008}) {
    const std::vector<double> e = trace(step);
    ASSERT_EQ(e.size(), reference.size());
    double worst = 0.0;
    for (std::size_t k = 0; k < e.size(); ++k)
      worst = std::max(worst, std::abs(e[k] - reference[k]));
    errors.push_back(worst);
  }
  RecordProperty("max_abs_err_32_16_8_ms", std::to_string(errors[0]) + " " +
                                               std::to_string(errors[1]) + " " +
                                               std::to_string(errors[2]));
  std::printf("RK4 max |dErr_z| vs 0.5 ms: 32 ms %.3e, 16 ms %.3e, 8 ms %.3e (ratios %.1f, %.1f)\n",
              errors[0], errors[1], errors[2], errors[0] / errors[1], errors[1] / errors[2]);
  EXPECT_GE(errors[0] / errors[1], 8.0) << errors[0] << " " << errors[1];
  EXPECT_GE(errors[1] / errors[2], 8.0) << errors[1] << " " << errors[2];
}

TEST(TuningProblem, AtFiveKilogramsTheMiddleGainBeatsBothEnds) {
  const Metrics low = RunOnce(At(5.0, 40.0)).metrics;
  const Metrics mid = RunOnce(At(5.0, 120.0)).metrics;
  const Metrics high = RunOnce(At(5.0, 200.0)).metrics;
  EXPECT_LT(mid.peak_abs, low.peak_abs);
  EXPECT_LT(mid.peak_abs, high.peak_abs);
  // The follower lags well below the optimum and leads well above it.
  EXPECT_GT(low.dominant_extreme(), 0.0);
  EXPECT_LT(high.dominant_extreme(), 0.0);
  // Err_z takes both signs within one run.
  EXPECT_GT(mid.max, 0.0);
  EXPECT_LT(mid.min, 0.0);
  // docs/model.md §5: the fixed gain 200 is several times worse than the best one.
  EXPECT_GT(high.peak_abs / mid.peak_abs, 3.0);
}

TEST(Metrics, AreConsistentWithTheirDefinitions) {
  ErrZTrace e;
  const RunResult run = RunOnce(At(5.0, 200.0), &e);
  ASSERT_EQ(run.status, RunStatus::kOk);
  ASSERT_EQ(e.err.size(), 3751u);
  double peak = 0, sum_sq = 0, iae = 0, mx = -1e9, mn = 1e9;
  for (std::size_t k = 1; k < e.err.size(); ++k) {
    peak = std::max(peak, std::abs(e.err[k]));
    mx = std::max(mx, e.err[k]);
    mn = std::min(mn, e.err[k]);
    sum_sq += e.err[k] * e.err[k];
    iae += 0.5 * (std::abs(e.err[k - 1]) + std::abs(e.err[k])) * 0.004;
  }
  EXPECT_EQ(run.metrics.peak_abs, peak);
  EXPECT_EQ(run.metrics.max, mx);
  EXPECT_EQ(run.metrics.min, mn);
  EXPECT_NEAR(run.metrics.rms, std::sqrt(sum_sq / 3750.0), 1e-15);
  EXPECT_NEAR(run.metrics.iae, iae, 1e-12);
  EXPECT_EQ(run.metrics.final_value, e.err.back());
  EXPECT_EQ(run.metrics.Get(MetricKind::kPeakAbs), peak);
  EXPECT_EQ(run.metrics.Get(MetricKind::kFinalAbs), std::abs(e.err.back()));
}

TEST(Divergence, AnUnstableFollowerEndsTheRunWithAStatusAndNoNumbers) {
  for (IntegratorKind kind :
       {IntegratorKind::kRk4, IntegratorKind::kCvode, IntegratorKind::kAuto}) {
    // A high P_x without its derivative term makes the follower's horizontal loop unstable: it
    // rolls over.
    Scenario s = At(5.0, 200.0);
    s.follower.p_x = 5.0;
    s.follower.d_x = 0.0;
    s.simulation.integrator = kind;
    const RunResult run = RunOnce(s);
    EXPECT_EQ(run.status, RunStatus::kDiverged) << ToString(kind);
    EXPECT_STRNE(run.reason, "");
    EXPECT_LT(run.end_time, s.simulation.horizon);
    EXPECT_TRUE(std::isnan(run.metrics.peak_abs));
    EXPECT_TRUE(std::isnan(run.metrics.Get(MetricKind::kRms)));
  }
}

TEST(Divergence, LeavingTheBoxIsDetected) {
  Scenario s;
  s.simulation.divergence_half_width = 0.5;  // the manoeuvre goes to 1.15 m
  const RunResult run = RunOnce(s);
  EXPECT_EQ(run.status, RunStatus::kDiverged);
  EXPECT_STREQ(run.reason, "a position left the divergence box");
}

TEST(Divergence, AGainTooHighForTheFixedStepIsRetriedAtSmallerStepsOrReportedAsNumerical) {
  // The continuous loop at P_Z = 1e6 is stable (CVODE integrates it), but RK4 at 4 ms is not: the
  // step is halved until it is inside RK4's stability region at hover, and the numbers are
  // CVODE's. (The follower's rotors, floored at 0, keep the unstable step from blowing up: it is
  // the hover spectrum that shows it.)
  const RunResult cvode = RunOnce(Cvode(At(5.0, 1e6), 1e-10));
  ASSERT_EQ(cvode.status, RunStatus::kOk);
  for (IntegratorKind kind : {IntegratorKind::kRk4, IntegratorKind::kRk4Dense}) {
    Scenario s = At(5.0, 1e6);
    s.simulation.integrator = kind;
    const RunResult fixed = RunOnce(s);
    ASSERT_EQ(fixed.status, RunStatus::kOk) << ToString(kind);
    EXPECT_GE(fixed.halvings, 1) << ToString(kind);
    EXPECT_NEAR(fixed.metrics.peak_abs, cvode.metrics.peak_abs, 1e-6) << ToString(kind);
  }
  // At 1e8 no step down to 1/32 of the fast path's 30 ms is stable: a numerical failure, named
  // so, never "diverged" and never numbers.
  const RunResult hopeless = RunOnce(At(5.0, 1e8, IntegratorKind::kRk4Dense));
  EXPECT_EQ(hopeless.status, RunStatus::kIntegrationFailed);
  EXPECT_EQ(hopeless.halvings, kMaxStepHalvings);
  EXPECT_TRUE(std::isnan(hopeless.metrics.peak_abs));
  EXPECT_EQ(RunOnce(Cvode(At(5.0, 1e8), 1e-8)).status, RunStatus::kOk);
}

TEST(Divergence, APhysicalDivergenceIsTheSameWhateverTheStep) {
  // A leader told to reach a target 400 m away with a stiff gain flips over at 0.08 s: retried at
  // smaller steps it flips at the same time, so the run is diverged (CVODE agrees).
  Scenario s;
  s.manoeuvre.target[0] = 400.0;
  s.leader.kp[0] = 100.0;
  s.simulation.integrator = IntegratorKind::kRk4Dense;
  const RunResult fixed = RunOnce(s);
  EXPECT_EQ(fixed.status, RunStatus::kDiverged);
  EXPECT_GE(fixed.halvings, 1);
  const RunResult cvode = RunOnce(Cvode(s, 1e-8));
  EXPECT_EQ(cvode.status, RunStatus::kDiverged);
  EXPECT_NEAR(fixed.end_time, cvode.end_time, 0.01);
  // The default path integrates this loop, unstable at hover, with the reference itself.
  s.simulation.integrator = IntegratorKind::kAuto;
  const RunResult automatic = RunOnce(s);
  EXPECT_EQ(automatic.status, RunStatus::kDiverged);
  EXPECT_EQ(automatic.step, 0.0);
  EXPECT_NEAR(automatic.end_time, cvode.end_time, 0.01);
}

TEST(Divergence, ASolverThatGivesUpOnALeavingStateReportsDivergence) {
  Scenario s = Cvode(At(5.0, 120.0), 1e-8);
  s.follower.p_x = 50.0;  // horizontal admittance far too aggressive: the follower flips
  const RunResult run = RunOnce(s);
  EXPECT_NE(run.status, RunStatus::kOk);
  EXPECT_TRUE(std::isnan(run.metrics.peak_abs));
}

TEST(Failure, CvodeOutOfStepsIsAFailedRunNotACrash) {
  Scenario s = Cvode(At(5.0, 120.0), 1e-12);
  s.simulation.cvode_max_steps = 1;
  const RunResult run = RunOnce(s);
  EXPECT_EQ(run.status, RunStatus::kFailed);
  EXPECT_STREQ(run.reason, "CVODE: too many steps between two output samples (CV_TOO_MUCH_WORK)");
  EXPECT_TRUE(std::isnan(run.metrics.peak_abs));
}

// The fast path (RK4 with a larger step and Hermite dense output) keeps the peak
// within 1e-5 m of CVODE at rtol 1e-10, on a subset of the default grid (bench checks all of it).
TEST(FastPath, StaysWithinTenMicronsOfTheReferenceOnAGridSubset) {
  EXPECT_EQ(ResolveIntegrator(Scenario{}.simulation).integrator, IntegratorKind::kRk4Dense);
  double worst = 0.0;
  for (double mass : {0.0, 1.25, 2.5, 3.75, 5.0}) {
    for (double pz : {40.0, 85.0, 130.0, 175.0, 210.0}) {
      const RunResult fast = RunOnce(At(mass, pz, IntegratorKind::kRk4Dense));
      const RunResult reference = RunOnce(Cvode(At(mass, pz), 1e-10));
      ASSERT_EQ(fast.status, RunStatus::kOk);
      ASSERT_EQ(reference.status, RunStatus::kOk);
      EXPECT_EQ(fast.samples, 3751u);
      worst = std::max(worst, std::abs(fast.metrics.peak_abs - reference.metrics.peak_abs));
    }
  }
  std::printf("fast path: worst |peak - CVODE(1e-10) peak| over 25 points %.3e m\n", worst);
  EXPECT_LT(worst, 1e-5);
}

TEST(FastPath, InterpolatingOnlyTheHeightsGivesTheSameMetricsAsTheFullState) {
  // With an observer every component is interpolated; without one only z_L and z_F.
  const Scenario s = At(4.0, 150.0, IntegratorKind::kRk4Dense);
  ErrZTrace trace;
  const RunResult full = RunOnce(s, &trace);
  const RunResult lean = RunOnce(s);
  EXPECT_EQ(full.metrics.peak_abs, lean.metrics.peak_abs);
  EXPECT_EQ(full.metrics.iae, lean.metrics.iae);
  EXPECT_EQ(full.metrics.final_value, lean.metrics.final_value);
  ASSERT_EQ(trace.err.size(), 3751u);
  EXPECT_EQ(full.stats.rhs_evals, 4 * 500 + 1);  // f(x1) is the next step's first stage
}

TEST(FastPath, ConvergesAtFourthOrderAtTheSamples) {
  // Dense output at every 4 ms sample from steps of 40, 20 and 10 ms, against 1 ms RK4 steps.
  auto trace = [](IntegratorKind kind, double step) {
    Scenario s = At(5.0, 120.0, kind);
    s.simulation.dense_step = step;
    s.simulation.rk4_step = step;
    ErrZTrace e;
    EXPECT_EQ(RunOnce(s, &e).status, RunStatus::kOk);
    return e.err;
  };
  const std::vector<double> reference = trace(IntegratorKind::kRk4, 0.001);
  std::vector<double> errors;
  for (double step : {0.04, 0.02, 0.01}) {
    const std::vector<double> e = trace(IntegratorKind::kRk4Dense, step);
    ASSERT_EQ(e.size(), reference.size());
    double worst = 0.0;
    for (std::size_t k = 0; k < e.size(); ++k)
      worst = std::max(worst, std::abs(e[k] - reference[k]));
    errors.push_back(worst);
  }
  EXPECT_GE(errors[0] / errors[1], 8.0) << errors[0] << " " << errors[1];
  EXPECT_GE(errors[1] / errors[2], 8.0) << errors[1] << " " << errors[2];
}

TEST(Workspace, ReusedAcrossRunsGivesIdenticalResults) {
  Workspace workspace;
  for (IntegratorKind kind :
       {IntegratorKind::kRk4, IntegratorKind::kCvode, IntegratorKind::kRk4Dense}) {
    Scenario a = At(5.0, 90.0), b = At(1.0, 180.0);
    a.simulation.integrator = b.simulation.integrator = kind;
    const RunResult first = Simulate(BuildModel(a), a.simulation, workspace);
    Simulate(BuildModel(b), b.simulation, workspace);
    const RunResult again = Simulate(BuildModel(a), a.simulation, workspace);
    EXPECT_EQ(first.metrics.peak_abs, again.metrics.peak_abs) << ToString(kind);
    EXPECT_EQ(first.stats.rhs_evals, again.stats.rhs_evals) << ToString(kind);
  }
}

}  // namespace
}  // namespace tandemtune

namespace tandemtune {
namespace {

// CVODE's BDF with a Newton iteration, on either linear solver (the stiff coupling's), integrates
// the paper coupling to the same numbers as Adams.
TEST(Cvode, BdfWithNewtonAgreesWithAdams) {
  Scenario s;
  s.simulation.integrator = IntegratorKind::kCvode;
  s.simulation.rtol = 1e-10;
  s.simulation.atol = 1e-12;
  Workspace workspace;
  const RunResult adams = Simulate(BuildModel(s), s.simulation, workspace);
  ASSERT_EQ(adams.status, RunStatus::kOk);
  s.simulation.cvode_method = CvodeMethod::kBdf;
  for (LinearSolverKind linear : {LinearSolverKind::kSparse, LinearSolverKind::kDense}) {
    s.simulation.cvode_linear_solver = linear;
    const RunResult bdf = Simulate(BuildModel(s), s.simulation, workspace);
    ASSERT_EQ(bdf.status, RunStatus::kOk) << ToString(linear);
    EXPECT_GT(bdf.stats.linear_setups, 0) << ToString(linear);
    EXPECT_NEAR(bdf.metrics.peak_abs, adams.metrics.peak_abs, 1e-8) << ToString(linear);
    EXPECT_NEAR(bdf.metrics.rms, adams.metrics.rms, 1e-8) << ToString(linear);
  }
  // The same workspace switches back to Adams.
  s.simulation.cvode_method = CvodeMethod::kAdams;
  EXPECT_EQ(Simulate(BuildModel(s), s.simulation, workspace).metrics.peak_abs,
            adams.metrics.peak_abs);
}

// The layout names the blocks and signals; the signals are the state's where they are states.
TEST(StateLayoutOfThePaperLoop, NamesItsBlocksAndSignals) {
  const Model model = BuildModel(Scenario{});
  const StateLayout& layout = *model.layout;
  EXPECT_EQ(layout.size(), 50u);
  EXPECT_EQ(layout.Block("sensor").size, 3u);
  EXPECT_EQ(layout.Block("follower_law").size, 9u);
  EXPECT_EQ(layout.Block("coupling").size, 0u);
  EXPECT_EQ(layout.Block("no such block").size, 0u);
  const std::vector<double> x = StateAtSample(model, Scenario{}.simulation, 300);
  std::vector<double> signals(layout.signals().size());
  EvaluateSignals(model, x, signals);
  EXPECT_EQ(signals[layout.FindSignal("leader_z_m")], x[layout.leader_height()]);
  EXPECT_EQ(signals[layout.FindSignal("follower_z_m")], x[layout.follower_height()]);
  EXPECT_EQ(signals[layout.FindSignal("err_z_m")],
            x[layout.leader_height()] - x[layout.follower_height()]);
  EXPECT_EQ(layout.FindSignal("nothing"), layout.signals().size());
  EXPECT_EQ(layout.signals()[layout.FindSignal("contact_force_z_N")].unit, "N");
}

}  // namespace
}  // namespace tandemtune

namespace tandemtune {
namespace {

// The fewer-evaluations study's methods (docs/performance.md): each converges to the reference.
TEST(DormandPrince, TheFixedStepIsOfHighOrderAndTheAdaptivePairMeetsItsTolerance) {
  Scenario s;
  s.payload.mass = 5.0;
  s.follower.p_z = 200.0;
  Scenario ref = s;
  ref.simulation.integrator = IntegratorKind::kCvode;
  ref.simulation.rtol = 1e-11;
  ref.simulation.atol = 1e-13;
  Workspace w;
  const double exact = Simulate(BuildModel(ref), ref.simulation, w).metrics.peak_abs;
  const auto error = [&](IntegratorKind kind, double value) {
    Scenario t = s;
    t.simulation.integrator = kind;
    t.simulation.dense_step = value;
    t.simulation.rtol = value;
    t.simulation.atol = value * 1e-2;
    EXPECT_EQ(Validate(t).message(), "");
    const RunResult r = Simulate(BuildModel(t), t.simulation, w);
    EXPECT_EQ(r.status, RunStatus::kOk);
    return std::abs(r.metrics.peak_abs - exact);
  };
  // Fifth order at the steps, fourth in between: halving 12 ms takes the error down ≥ 16×.
  const double coarse = error(IntegratorKind::kDp5, 0.012),
               fine = error(IntegratorKind::kDp5, 0.006);
  EXPECT_GT(coarse / fine, 16.0) << coarse << " " << fine;
  EXPECT_LT(error(IntegratorKind::kDp5, 0.004), 1e-10);
  for (double rtol : {1e-5, 1e-7, 1e-9}) {
    EXPECT_LT(error(IntegratorKind::kDopri5, rtol), 100 * rtol) << rtol;
  }
}

TEST(Dirk, TheImplicitRungeKuttaMatchesBdfOnThePhysicalCoupling) {
  Scenario s;
  s.payload.mass = 3.0;
  s.simulation.coupling = Coupling::kPhysical;
  s.follower.law = FollowerLawKind::kFarEnd;
  s.simulation.horizon = 5.0;
  Scenario ref = s, dirk = s;
  ref.simulation.integrator = IntegratorKind::kCvode;
  ref.simulation.cvode_method = CvodeMethod::kBdf;
  ref.simulation.rtol = 1e-10;
  ref.simulation.atol = 1e-12;
  dirk.simulation.integrator = IntegratorKind::kDirk;
  dirk.simulation.rtol = 1e-6;
  dirk.simulation.atol = 1e-8;
  Workspace w;
  const RunResult a = Simulate(BuildModel(ref), ref.simulation, w);
  const RunResult b = Simulate(BuildModel(dirk), dirk.simulation, w);
  ASSERT_EQ(b.status, RunStatus::kOk) << b.reason;
  EXPECT_NEAR(a.metrics.peak_abs, b.metrics.peak_abs, 1e-6);
  EXPECT_GT(b.stats.jacobian_evals, 0);
  EXPECT_EQ(b.samples, a.samples);
}

TEST(Validate, HeldNoiseRefusesTheMethodsThatDoNotStepOnTheSamples) {
  Scenario s;
  s.disturbance.force_sensor.noise = 0.1;
  for (IntegratorKind kind :
       {IntegratorKind::kDp5, IntegratorKind::kDopri5, IntegratorKind::kDirk}) {
    s.simulation.integrator = kind;
    EXPECT_NE(Validate(s).message().find("cannot integrate noise held over each output sample"),
              std::string::npos)
        << ToString(kind);
  }
}

}  // namespace
}  // namespace tandemtune
