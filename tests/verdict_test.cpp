// Verdicts that physics signs (docs/model.md §12, docs/performance.md "The verdict guard"): the
// default path's status is the accurate reference's over the schema's ranges, rotors never turn
// backwards, a tipped beam and a leader that never climbs are not results, and the envelope's
// growth is what the samples say.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "tandemtune/core/batch.hpp"
#include "tandemtune/core/internal/integrators.hpp"
#include "tandemtune/core/model.hpp"
#include "tandemtune/core/simulator.hpp"
#include "tandemtune/core/spectrum.hpp"

namespace tandemtune {
namespace {

RunResult RunWith(const Scenario& s, const SimulationParams& numerics,
                  SampleObserver* observer = {}) {
  Workspace workspace;
  return Simulate(BuildModel(s), numerics, workspace, observer);
}

RunResult ReferenceRun(const Scenario& s) {
  const Model m = BuildModel(s);
  Workspace workspace;
  return Simulate(m, ReferenceNumerics(m, s.simulation), workspace);
}

// A point drawn across the schema: either coupling, every law it composes, both grips, grip
// stiffness and damping over 1e2–1e5 and 0–1e5, masses, the vertical gains, the follower's
// admittance spring, the attitude bandwidth, rotor bounds on and off.
Scenario Draw(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto log_uniform = [&](double lo, double hi) { return lo * std::pow(hi / lo, u(rng)); };
  Scenario s;
  const bool physical = u(rng) < 0.5;
  const double law = u(rng);
  s.simulation.coupling = physical ? Coupling::kPhysical : Coupling::kPaper;
  s.follower.law = physical ? (law < 1.0 / 3   ? FollowerLawKind::kForce
                               : law < 2.0 / 3 ? FollowerLawKind::kFarEnd
                                               : FollowerLawKind::kPosition)
                            : (law < 0.5 ? FollowerLawKind::kForce : FollowerLawKind::kPosition);
  s.grip.kind = u(rng) < 0.5 ? GripKind::kRigid : GripKind::kPin;
  s.grip.stiffness = log_uniform(1e2, 1e5);
  s.grip.damping = u(rng) < 0.1 ? 0.0 : log_uniform(0.1, 1e5);
  s.payload.mass = 0.25 + 4.75 * u(rng);
  s.follower.p_z = log_uniform(10.0, 2000.0);
  s.follower.d_z = u(rng) < 0.2 ? 0.0 : log_uniform(0.01, 20.0);
  s.follower.stiffness[2] = u(rng) < 0.5 ? 1.0 : log_uniform(0.1, 100.0);
  s.attitude.omega_roll_pitch = log_uniform(3.0, 30.0);
  const bool bounded = u(rng) < 0.5;
  s.vehicle.rotor_max = bounded ? 12000.0 : physical ? 1e6 : 0.0;  // 0: unbounded on paper
  return s;
}

// The default path against the reference (CVODE BDF at rtol 1e-9) at 300 valid points: the
// status of every one, and with it why a run is not ok, is the reference's.
TEST(Verdict, TheDefaultPathsStatusIsTheReferencesAtThreeHundredPointsAcrossTheSchema) {
  std::mt19937_64 rng(20261220);
  int valid = 0, agree = 0, unstable = 0, drawn = 0;
  std::map<std::string, int> statuses, paths;
  while (valid < 300) {
    ASSERT_LT(++drawn, 3000) << "too few valid points";
    const Scenario s = Draw(rng);
    if (!Validate(s).ok()) continue;  // e.g. a grip so soft its static stretch diverges
    ++valid;
    const Model m = BuildModel(s);
    unstable += HasGrowingMode(HoverSpectrum(m)) ? 1 : 0;
    ++paths[ToString(ResolveRun(m, s.simulation).integrator)];
    const RunResult fast = RunWith(s, s.simulation), reference = ReferenceRun(s);
    ++statuses[ToString(reference.status)];
    const bool same = fast.status == reference.status;
    agree += same ? 1 : 0;
    EXPECT_TRUE(same) << ToString(s.simulation.coupling) << " " << ToString(s.follower.law) << " "
                      << ToString(s.grip.kind) << " k_g " << s.grip.stiffness << " c_g "
                      << s.grip.damping << " m " << s.payload.mass << " P_Z " << s.follower.p_z
                      << ": default " << ToString(fast.status) << " (" << fast.reason << " at "
                      << fast.end_time << " s), reference " << ToString(reference.status) << " ("
                      << reference.reason << " at " << reference.end_time << " s)";
  }
  std::printf("%d of %d agree; %d unstable at hover; reference statuses:", agree, valid, unstable);
  for (const auto& [status, n] : statuses) std::printf(" %s %d", status.c_str(), n);
  std::printf("; default paths:");
  for (const auto& [path, n] : paths) std::printf(" %s %d", path.c_str(), n);
  std::printf("\n");
  // The draw reaches every kind of ending, and every path of auto.
  EXPECT_GE(statuses["ok"], 50);
  EXPECT_GE(statuses["diverged"], 5);
  EXPECT_GE(statuses["tilted"], 20);
  EXPECT_GE(statuses["stalled"], 1);
  EXPECT_GE(unstable, 20);
  EXPECT_GE(paths["rk4_dense"], 50);
  EXPECT_GE(paths["rk4"], 50);
  EXPECT_GE(paths["cvode"], 50);
}

// The physical coupling with soft grip damping: a 28 Hz grip mode grows at +2.6 1/s. RK4 at the
// spectral radius' step damps it by 11 1/s, more than it grows: that path called the run ok with a
// 1.5 m peak. The default path integrates it with the reference: the article's law tips the beam.
// With unbounded rotors and no tilt limit, the default path and an explicit RK4 far below the
// fastest mode diverge together.
TEST(Verdict, AGrowingGripModeIsNotHiddenByTheDefaultPath) {
  Scenario s;
  s.simulation.coupling = Coupling::kPhysical;
  s.grip.damping = 10.0;
  const Spectrum hover = HoverSpectrum(BuildModel(s));
  ASSERT_TRUE(hover.trusted);
  ASSERT_TRUE(HasGrowingMode(hover));
  const auto growing = std::max_element(
      hover.values().begin(), hover.values().end(),
      [](std::complex<double> a, std::complex<double> b) { return a.real() < b.real(); });
  EXPECT_NEAR(growing->real(), 2.58, 0.01);
  EXPECT_NEAR(std::abs(growing->imag()) / (2 * M_PI), 28.3, 0.1);
  // The step the old explicit path took: 2/ρ from a power-iteration estimate of ρ, its count
  // rounded up to a multiple of 16 over the horizon (it printed 0.009282178217821782 s).
  const double h = 15.0 / 1616.0;
  EXPECT_NEAR(Rk4NumericalDamping(*growing, h), 11.0, 0.5);
  EXPECT_GT(Rk4NumericalDamping(*growing, h), growing->real());
  const RunResult fast = RunWith(s, s.simulation), reference = ReferenceRun(s);
  EXPECT_EQ(reference.status, RunStatus::kTilted);
  EXPECT_EQ(fast.status, RunStatus::kTilted);
  s.vehicle.rotor_max = 1e6;
  s.acceptance.max_tilt = 1.5;
  const RunResult unbounded = RunWith(s, s.simulation);
  EXPECT_EQ(unbounded.status, RunStatus::kDiverged);
  SimulationParams fine = s.simulation;
  fine.integrator = IntegratorKind::kRk4;
  fine.stiff_rk4_step = 5e-5;
  const RunResult rk4 = RunWith(s, fine);
  EXPECT_EQ(rk4.status, RunStatus::kDiverged);
  EXPECT_NEAR(unbounded.end_time, rk4.end_time, 0.02);
  EXPECT_STREQ(unbounded.reason, rk4.reason);
}

// A stiff attitude loop (ω_a = 27.7 rad/s) floors its rotor commands at 0 in the climb, stable at
// hover: the kinks of the floor are what the 30 ms dense step does not resolve (it said ok, peak
// 1.05 m). A saturated command at a step end sends the run to the reference, which diverges at
// 1.076 s with every accurate integrator; so does the batched path.
TEST(Verdict, ASaturatedRotorCommandSendsTheDensePathToTheReference) {
  Scenario s;
  s.payload.mass = 1.9697605458543241;
  s.follower.p_z = 100.21105585063947;
  s.follower.d_z = 0.042348341731111162;
  s.follower.stiffness[2] = 1.9141745422982923;
  s.attitude.omega_roll_pitch = 27.687626717768204;
  const Model m = BuildModel(s);
  ASSERT_FALSE(HasGrowingMode(HoverSpectrum(m)));
  ASSERT_EQ(ResolveRun(m, s.simulation).integrator, IntegratorKind::kRk4Dense);
  std::vector<double> x(m.layout->size()), dx(x.size());
  InitialState(m, x);
  EvaluateDerivatives(m, x.data(), dx.data());
  EXPECT_FALSE(RotorSaturated(m, x.data(), dx.data()));  // hover: every command at ω_h
  const RunResult fast = RunWith(s, s.simulation), reference = ReferenceRun(s);
  EXPECT_EQ(reference.status, RunStatus::kDiverged);
  EXPECT_EQ(fast.status, RunStatus::kDiverged);
  EXPECT_TRUE(fast.saturated);
  EXPECT_NEAR(fast.end_time, 1.076, 0.005);
  SimulationParams fine = s.simulation;
  fine.integrator = IntegratorKind::kRk4;
  fine.rk4_step = 5e-4;
  EXPECT_NEAR(RunWith(s, fine).end_time, 1.076, 0.005);
  // In a batch the lane is marked and run again alone: the same status.
  Workspace workspace;
  const std::vector<Model> models(3, m);
  std::vector<RunRequest> requests;
  for (const Model& model : models) requests.push_back({&model, &s.simulation});
  std::vector<RunResult> results(requests.size());
  SimulateEach(requests, workspace, results);
  for (const RunResult& r : results) EXPECT_EQ(r.status, RunStatus::kDiverged);
}

// RK4's numerical damping against the closed form on the imaginary axis:
// |R(iy)|² = 1 − y⁶/72 + y⁸/576.
TEST(Verdict, Rk4sNumericalDampingIsTheClosedForm) {
  for (double y : {0.1, 0.5, 1.0, 1.65, 2.5}) {
    const double h = 0.01, omega = y / h;
    const double closed = -0.5 * std::log(1 - std::pow(y, 6) / 72 + std::pow(y, 8) / 576) / h;
    EXPECT_NEAR(Rk4NumericalDamping({0.0, omega}, h), closed, 1e-9 * std::max(1.0, closed)) << y;
  }
  // On the negative real axis R(z) is the Taylor polynomial of e^z, below it in damping.
  EXPECT_LT(Rk4NumericalDamping({-100.0, 0.0}, 0.02), 0.0);
}

// The strongly connected blocks give the eigenvalues of the whole matrix: against Eigen's
// decomposition of the full Jacobian (the right-most mode) and the traces tr(A^k) = Σ λ^k.
TEST(Verdict, TheBlockSpectrumIsTheWholeMatricesSpectrum) {
  for (const auto& [coupling, mass] :
       {std::pair{Coupling::kPaper, 5.0}, std::pair{Coupling::kPhysical, 5.0},
        std::pair{Coupling::kPhysical, 0.25}}) {
    Scenario s;
    s.simulation.coupling = coupling;
    s.payload.mass = mass;
    s.follower.law =
        coupling == Coupling::kPhysical ? FollowerLawKind::kFarEnd : FollowerLawKind::kForce;
    const Model m = BuildModel(s);
    const Spectrum blocks = HoverSpectrum(m);
    ASSERT_TRUE(blocks.trusted);
    const auto n = static_cast<Eigen::Index>(m.layout->size());
    ASSERT_EQ(blocks.size, static_cast<std::size_t>(n));
    std::vector<double> x(static_cast<std::size_t>(n)), dx(x.size());
    InitialState(m, x);
    Eigen::MatrixXd a(n, n);
    EvaluateJacobian(m, x.data(), dx.data(), a.data());
    const Eigen::VectorXcd whole = Eigen::EigenSolver<Eigen::MatrixXd>(a, false).eigenvalues();
    const auto rightmost = [](auto&& values) {
      double r = -HUGE_VAL;
      for (const std::complex<double>& l : values) {
        if (std::abs(l) >= kNeutralRate) r = std::max(r, l.real());
      }
      return r;
    };
    // Both are the eigenvalues of a non-normal matrix to its conditioning, ~1e-8 here [1/s].
    EXPECT_NEAR(rightmost(blocks.values()), rightmost(whole), 1e-6) << ToString(coupling);
    // The same neutral modes at every mass: the positions nothing holds, the quaternion's norm
    // (a light beam's small true entries are not round-off to drop).
    const auto neutral = [](auto&& values) {
      int k = 0;
      for (const std::complex<double>& l : values) k += std::abs(l) < kNeutralRate;
      return k;
    };
    EXPECT_EQ(neutral(blocks.values()), 6) << ToString(coupling) << " " << mass;
    Eigen::MatrixXd power = Eigen::MatrixXd::Identity(n, n);
    for (int k = 1; k <= 3; ++k) {
      power = power * a;
      std::complex<double> sum = 0.0;
      for (const std::complex<double>& l : blocks.values()) sum += std::pow(l, k);
      const double trace = power.trace(), scale = std::pow(blocks.Radius(), k) * n;
      EXPECT_NEAR(sum.real(), trace, 1e-8 * scale) << ToString(coupling) << " k " << k;
      EXPECT_NEAR(sum.imag(), 0.0, 1e-8 * scale) << ToString(coupling) << " k " << k;
    }
  }
}

// A rotor never turns backwards: a follower told to fall (a huge P_Z without the vertical
// admittance's mass and damping) commands far below zero, and its rotors stop at zero. With the
// article's unbounded rotors they went negative and still pushed up.
TEST(Rotors, ACommandBelowZeroStopsTheRotorNeverTurnsItBackwards) {
  Scenario s;
  s.follower.p_z = 2000.0;
  s.follower.virtual_mass[2] = 0.0;
  s.follower.damping[2] = 0.0;
  const Model m = BuildModel(s);
  struct Lowest final : SampleObserver {
    const Model* m;
    double lowest = HUGE_VAL;
    void OnSample(std::size_t, double, std::span<const double> x) override {
      for (std::size_t vehicle : {m->layout->leader(), m->layout->follower()}) {
        for (std::size_t i = 0; i < 4; ++i) {
          lowest = std::min(lowest, x[vehicle + vehicle_state::kRotor + i]);
        }
      }
    }
  } lowest;
  lowest.m = &m;
  SimulationParams rk4 = s.simulation;
  rk4.integrator = IntegratorKind::kRk4;
  Workspace workspace;
  Simulate(m, rk4, workspace, &lowest);
  EXPECT_GE(lowest.lowest, 0.0);
  EXPECT_LT(lowest.lowest, 1.0);  // it did stop
}

TEST(Rotors, ARotorBelowZeroMakesNoThrust) {
  Scenario s;
  const Model m = BuildModel(s);
  std::vector<double> x(m.layout->size()), dx(x.size());
  InitialState(m, x);
  for (std::size_t i = 0; i < 4; ++i) x[m.layout->follower() + vehicle_state::kRotor + i] = -3000;
  EvaluateDerivatives(m, x.data(), dx.data());
  // No thrust, no torque: the follower falls at g and does not turn.
  EXPECT_DOUBLE_EQ(dx[m.layout->follower() + vehicle_state::kVel + 2], -s.gravity);
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_EQ(dx[m.layout->follower() + vehicle_state::kRate + i], 0.0);
}

TEST(Rotors, ThePhysicalCouplingBoundsItsRotorsByDefaultAndThePaperCouplingDoesNot) {
  Scenario s;
  EXPECT_FALSE(BuildModel(s).leader.rotor_limits);
  s.simulation.coupling = Coupling::kPhysical;
  const Model m = BuildModel(s);
  EXPECT_TRUE(m.leader.rotor_limits && m.follower.rotor_limits);
  EXPECT_EQ(m.follower.rotor_min, 0.0);
  EXPECT_EQ(m.follower.rotor_max, kPhysicalRotorMax);
  s.vehicle.rotor_max = 9000.0;
  EXPECT_EQ(BuildModel(s).follower.rotor_max, 9000.0);
  // A payload whose hover speed the default bound cannot reach is refused, naming the default.
  s.vehicle.rotor_max = 0.0;
  s.payload.mass = 10.0;
  EXPECT_EQ(
      Validate(s).message(),
      "vehicle.rotor_max: the hover speed 10252.2 rpm at payload.mass = 10 kg must lie inside "
      "[vehicle.rotor_min, vehicle.rotor_max] = [0, 10000] (the physical coupling's "
      "default)");
}

// The article's law at a pin does not carry the beam: it tips past 15° in the climb. That run
// used to end ok with the beam at 48.6°.
TEST(Verdict, ATippedBeamIsTiltedNotOk) {
  Scenario s;
  s.simulation.coupling = Coupling::kPhysical;
  s.payload.mass = 2.5;
  s.follower.p_z = 140.0;
  const RunResult run = RunWith(s, s.simulation);
  EXPECT_EQ(run.status, RunStatus::kTilted);
  EXPECT_STREQ(run.reason, "the beam's tilt exceeded acceptance.max_tilt");
  EXPECT_LT(run.end_time, 5.0);
  EXPECT_TRUE(std::isnan(run.metrics.peak_abs));
  // At a tilt limit beyond its 48°, the same run ends ok.
  s.acceptance.max_tilt = 1.2;
  EXPECT_EQ(RunWith(s, s.simulation).status, RunStatus::kOk);
}

// A leader without a vertical loop never climbs: nothing moves, and a zero error is no result.
TEST(Verdict, ALeaderThatNeverClimbsIsStalledNotOk) {
  Scenario s;
  s.leader.kp[2] = 0.0;
  s.leader.kd[2] = 0.0;
  for (const IntegratorKind kind :
       {IntegratorKind::kAuto, IntegratorKind::kRk4, IntegratorKind::kCvode}) {
    s.simulation.integrator = kind;
    const RunResult run = RunWith(s, s.simulation);
    EXPECT_EQ(run.status, RunStatus::kStalled) << ToString(kind);
    EXPECT_TRUE(std::isnan(run.metrics.peak_abs));
  }
  // A short horizon in which the reference moves less than 10 cm is not judged.
  s.simulation.integrator = IntegratorKind::kAuto;
  s.simulation.horizon = 0.3;
  s.simulation.dense_step = 0.03;
  EXPECT_EQ(RunWith(s, s.simulation).status, RunStatus::kOk);
}

// The envelope's growth (M59) is the ratio of the last two quarters' peaks of the samples: the
// metric sink's against the samples themselves, on a settling run and a growing one.
TEST(Verdict, TheEnvelopesGrowthIsTheRatioOfTheLastTwoQuartersPeaks) {
  struct Errors final : SampleObserver {
    const Model* m;
    std::vector<double> err;
    void OnSample(std::size_t, double, std::span<const double> x) override {
      err.push_back(x[m->layout->leader_height()] - x[m->layout->follower_height()]);
    }
    void Restart() override { err.clear(); }
  };
  Scenario settling;
  Scenario growing;  // the follower's slow vertical loop without virtual mass: an oscillation
  growing.follower.p_z = 2000.0;
  growing.follower.virtual_mass[2] = 0.0;
  growing.follower.damping[2] = 0.0;
  for (const Scenario* s : {&settling, &growing}) {
    const Model m = BuildModel(*s);
    Errors e;
    e.m = &m;
    Workspace workspace;
    const RunResult run = Simulate(m, s->simulation, workspace, &e);
    ASSERT_EQ(run.status, RunStatus::kOk);
    const std::size_t n = e.err.size() - 1;
    double q3 = 0.0, q4 = 0.0;
    for (std::size_t k = 1; k <= n; ++k) {
      if (4 * k > 3 * n) {
        q4 = std::max(q4, std::abs(e.err[k]));
      } else if (2 * k > n) {
        q3 = std::max(q3, std::abs(e.err[k]));
      }
    }
    EXPECT_EQ(run.metrics.tail_peak, q4);
    EXPECT_EQ(run.metrics.growth, q4 / q3);
  }
  Workspace workspace;
  EXPECT_LT(Simulate(BuildModel(settling), settling.simulation, workspace).metrics.growth, 1.0);
}

}  // namespace
}  // namespace tandemtune
