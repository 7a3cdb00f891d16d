// The physical coupling (docs/model.md §9): physics, not magic numbers. Rest at hover, free fall,
// energy conservation without damping, the static grip force, the sign of the first load at the
// follower's pin, a restoring rigid grip, the exact Jacobian, RK4 against CVODE BDF, and the
// position benchmark carrying the beam at every mass.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "jacobian_check.hpp"
#include "tandemtune/core/internal/dynamics.hpp"
#include "tandemtune/core/model.hpp"
#include "tandemtune/core/simulator.hpp"

namespace tandemtune {
namespace {

namespace vs = vehicle_state;
namespace bs = dynamics::beam_state;
using Loop = dynamics::PhysicalForceLoop;

Scenario Physical(GripKind grip, FollowerLawKind law = FollowerLawKind::kForce, double mass = 5.0) {
  Scenario s;
  s.simulation.coupling = Coupling::kPhysical;
  s.grip.kind = grip;
  s.follower.law = law;
  s.payload.mass = mass;
  s.follower.p_z = 140.0;
  return s;
}

std::vector<double> Initial(const Model& m) {
  std::vector<double> x(m.layout->size());
  InitialState(m, x);
  return x;
}

double Signal(const Model& m, const std::vector<double>& x, const char* name) {
  std::vector<double> out(m.layout->signals().size());
  EvaluateSignals(m, x, out);
  const std::size_t i = m.layout->FindSignal(name);
  EXPECT_LT(i, out.size()) << name;
  return i < out.size() ? out[i] : NAN;
}

// Classical RK4 on the model's right-hand side, for tests that change the model's constants.
void Integrate(const Model& m, std::vector<double>& x, double step, int steps) {
  const std::size_t n = x.size();
  std::vector<double> k1(n), k2(n), k3(n), k4(n), t(n);
  for (int s = 0; s < steps; ++s) {
    EvaluateDerivatives(m, x.data(), k1.data());
    for (std::size_t i = 0; i < n; ++i) t[i] = x[i] + 0.5 * step * k1[i];
    EvaluateDerivatives(m, t.data(), k2.data());
    for (std::size_t i = 0; i < n; ++i) t[i] = x[i] + 0.5 * step * k2[i];
    EvaluateDerivatives(m, t.data(), k3.data());
    for (std::size_t i = 0; i < n; ++i) t[i] = x[i] + step * k3[i];
    EvaluateDerivatives(m, t.data(), k4.data());
    for (std::size_t i = 0; i < n; ++i) x[i] += step / 6 * (k1[i] + 2 * (k2[i] + k3[i]) + k4[i]);
  }
}

// All rotors stopped and held: no thrust, no rotor torque; the vehicles are free rigid bodies on
// their grips.
void ThrustOff(Model& m, std::vector<double>& x) {
  for (VehicleModel* v : {&m.leader, &m.follower}) v->rotor_rate = 0.0;
  for (std::size_t at : {Loop::kLeader, Loop::kFollower}) {
    for (std::size_t i = 0; i < 4; ++i) x[at + vs::kRotor + i] = 0.0;
  }
}

// The rotation R_b R_iᵀ's trace: 1 + 2 cos ϑ, ϑ the vehicle's angle relative to the beam.
double RelativeTrace(const double* vehicle, const double* beam) {
  const auto ri = dynamics::EulerRotation(dynamics::EulerTrig<double>(vehicle));
  const auto rb = dynamics::QuaternionRotation(beam + bs::kQuat);
  double trace = 0.0;
  for (int j = 0; j < 3; ++j) {
    for (int c = 0; c < 3; ++c) trace += rb.m[j][c] * ri.m[j][c];
  }
  return trace;
}

// Kinetic, gravitational and elastic energy of the three bodies and the grips [J].
double Energy(const Model& m, const std::vector<double>& x) {
  const double g = m.gravity;
  double e = 0.0;
  const double* beam = x.data() + Loop::kCoupling;
  for (std::size_t at : {Loop::kLeader, Loop::kFollower}) {
    const double* v = x.data() + at;
    const VehicleModel& vm = at == Loop::kLeader ? m.leader : m.follower;
    for (int i = 0; i < 3; ++i) {
      e += 0.5 * vm.mass * v[vs::kVel + i] * v[vs::kVel + i];
      e += 0.5 * vm.inertia[i] * v[vs::kRate + i] * v[vs::kRate + i];
    }
    e += vm.mass * g * v[vs::kPos + 2];
    // The grip's spring: ½ k_g |e_i − p_i|², and the rigid grip's k_r (1 − cos ϑ).
    const auto rb = dynamics::QuaternionRotation(beam + bs::kQuat);
    const double side = at == Loop::kLeader ? m.beam.half_length : -m.beam.half_length;
    for (int i = 0; i < 3; ++i) {
      const double s = beam[bs::kPos + i] + side * rb.m[i][0] - v[vs::kPos + i];
      e += 0.5 * m.beam.stiffness * s * s;
    }
    if (m.beam.rigid) e += m.beam.rot_stiffness * (3.0 - RelativeTrace(v, beam)) / 2.0;
  }
  const double inertia[3] = {m.beam.inertia_axial, m.beam.inertia_transverse,
                             m.beam.inertia_transverse};
  for (int i = 0; i < 3; ++i) {
    e += 0.5 * m.beam.mass * beam[bs::kVel + i] * beam[bs::kVel + i];
    e += 0.5 * inertia[i] * beam[bs::kRate + i] * beam[bs::kRate + i];
  }
  e += m.beam.mass * g * beam[bs::kPos + 2];
  return e;
}

class EachGrip : public testing::TestWithParam<GripKind> {};
INSTANTIATE_TEST_SUITE_P(Physical, EachGrip, testing::Values(GripKind::kPin, GripKind::kRigid),
                         [](const auto& info) { return std::string(ToString(info.param)); });

TEST_P(EachGrip, HoverWithAZeroCommandStaysAtRestToRoundOff) {
  for (FollowerLawKind law :
       {FollowerLawKind::kForce, FollowerLawKind::kFarEnd, FollowerLawKind::kPosition}) {
    for (double mass : {0.1, 1.0, 5.0}) {
      Scenario s = Physical(GetParam(), law, mass);
      s.manoeuvre.target = {0.0, 0.0, 0.0};
      const Model m = BuildModel(s);
      std::vector<double> x = Initial(m), dx(x.size());
      EvaluateDerivatives(m, x.data(), dx.data());
      for (std::size_t i = 0; i < x.size(); ++i) {
        // Rotor speeds are ~5000 rpm: round-off there is ~1e-12 of them.
        EXPECT_NEAR(dx[i], 0.0, 1e-9) << ToString(law) << " " << mass << " kg, state " << i;
      }
      const std::vector<double> start = x;
      Integrate(m, x, 0.0005, 2000);  // 1 s
      for (std::size_t i = 0; i < x.size(); ++i) {
        EXPECT_NEAR(x[i], start[i], 1e-8 * std::max(1.0, std::abs(start[i])))
            << ToString(law) << " " << mass << " kg, state " << i;
      }
    }
  }
}

TEST_P(EachGrip, TheStaticGripForceIsHalfThePayloadsWeightPerEnd) {
  for (double mass : {0.1, 2.0, 5.0}) {
    const Model m = BuildModel(Physical(GetParam(), FollowerLawKind::kForce, mass));
    const std::vector<double> x = Initial(m);
    for (const char* name : {"grip_leader_force_z_N", "grip_follower_force_z_N"}) {
      // The grip pulls each vehicle down by m_P g / 2.
      EXPECT_NEAR(Signal(m, x, name), -0.5 * mass * m.gravity, 1e-12 * mass * m.gravity) << name;
    }
    for (const char* name : {"grip_leader_force_x_N", "grip_follower_force_y_N", "beam_tilt_rad"}) {
      EXPECT_EQ(Signal(m, x, name), 0.0) << name;
    }
    // What the follower law reads has the static share removed: zero at hover.
    EXPECT_NEAR(Signal(m, x, "contact_force_z_N"), 0.0, 1e-12 * mass * m.gravity);
  }
}

TEST_P(EachGrip, WithThrustOffEveryBodyFallsAtGAndUnloadedGripsStayUnloaded) {
  Model m = BuildModel(Physical(GetParam()));
  m.beam.static_deflection = 0.0;  // grips start unloaded
  std::vector<double> x = Initial(m), dx(x.size());
  ThrustOff(m, x);
  EvaluateDerivatives(m, x.data(), dx.data());
  for (std::size_t v :
       {Loop::kLeader + vs::kVel, Loop::kFollower + vs::kVel, Loop::kCoupling + bs::kVel}) {
    EXPECT_NEAR(dx[v + 0], 0.0, 1e-12);
    EXPECT_NEAR(dx[v + 1], 0.0, 1e-12);
    EXPECT_NEAR(dx[v + 2], -m.gravity, 1e-12);
  }
  Integrate(m, x, 0.0005, 1000);  // 0.5 s of free fall
  for (const char* name : {"grip_leader_force_z_N", "grip_follower_force_z_N"}) {
    EXPECT_NEAR(Signal(m, x, name), 0.0, 1e-6) << name;
  }
  EXPECT_NEAR(x[Loop::kCoupling + bs::kVel + 2], -m.gravity * 0.5, 1e-9);
}

TEST_P(EachGrip, WithThrustOffTheCentreOfMassFallsAtGFromTheStaticDeflection) {
  // From the loaded grips the bodies oscillate against each other, but the total momentum obeys
  // gravity alone: M v̇_cm = −M g e3.
  Model m = BuildModel(Physical(GetParam()));
  std::vector<double> x = Initial(m), dx(x.size());
  ThrustOff(m, x);
  const double total = m.leader.mass + m.follower.mass + m.beam.mass;
  for (int step = 0; step < 4; ++step) {
    EvaluateDerivatives(m, x.data(), dx.data());
    double force_z = 0.0;
    force_z += m.leader.mass * dx[Loop::kLeader + vs::kVel + 2];
    force_z += m.follower.mass * dx[Loop::kFollower + vs::kVel + 2];
    force_z += m.beam.mass * dx[Loop::kCoupling + bs::kVel + 2];
    EXPECT_NEAR(force_z / total, -m.gravity, 1e-11);
    Integrate(m, x, 0.0005, 200);
  }
}

TEST_P(EachGrip, WithDampingAndThrustOffTheTotalEnergyIsConserved) {
  Scenario s = Physical(GetParam());
  s.grip.damping = 0.0;
  s.grip.twist_damping = 0.0;
  s.grip.rot_damping = 0.0;
  Model m = BuildModel(s);
  std::vector<double> x = Initial(m);
  ThrustOff(m, x);
  // An initial twist of the beam and a tumble of each vehicle.
  double* beam = x.data() + Loop::kCoupling;
  beam[bs::kRate + 0] = 2.0;
  beam[bs::kRate + 1] = 0.3;
  beam[bs::kRate + 2] = -0.2;
  x[Loop::kLeader + vs::kRate + 0] = 0.4;
  x[Loop::kFollower + vs::kRate + 1] = -0.3;
  x[Loop::kFollower + vs::kVel + 0] = 0.2;
  const double e0 = Energy(m, x);
  double worst = 0.0;
  // A rigid grip twists the thin beam about its axis at √(2 k_r / I_axial) ≈ 1600 rad/s: the step
  // resolves it.
  for (int chunk = 0; chunk < 10; ++chunk) {
    Integrate(m, x, 0.00005, 2000);  // 1 s in all
    worst = std::max(worst, std::abs(Energy(m, x) - e0));
  }
  // The kinetic energy is a tenth of a joule; RK4 keeps the total to a micro-joule.
  EXPECT_LT(worst, 1e-6) << "energy " << e0 << " J drifted by " << worst << " J";
  EXPECT_GT(std::abs(x[Loop::kCoupling + bs::kRate]), 0.1);  // the twist is still there
}

TEST(Physical, ARigidGripsMomentOpposesARelativeRotation) {
  const Model m = BuildModel(Physical(GripKind::kRigid));
  std::vector<double> x = Initial(m), dx(x.size());
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> y = x;
    y[Loop::kFollower + vs::kEuler + axis] = 0.01;  // the follower turned by +0.01 rad
    EvaluateDerivatives(m, y.data(), dx.data());
    const double torque = Signal(m, y,
                                 axis == 0   ? "sensor_torque_x_Nm"
                                 : axis == 1 ? "sensor_torque_y_Nm"
                                             : "sensor_torque_z_Nm");
    EXPECT_NEAR(torque, -m.beam.rot_stiffness * std::sin(0.01), 1e-3 * m.beam.rot_stiffness)
        << "axis " << axis;
  }
}

TEST(Physical, TheLeadersFirstClimbLoadsTheFollowersPinDownwards) {
  // The leader's end rises; the beam turns about a point near its far end, whose end drops first:
  // the follower's grip is pulled down before any climb reaches it through the beam.
  const Scenario s = Physical(GripKind::kPin);
  const Model m = BuildModel(s);
  struct Record final : SampleObserver {
    const Model* m;
    std::vector<double> dynamic;
    void OnSample(std::size_t, double, std::span<const double> x) override {
      std::vector<double> out(m->layout->signals().size());
      EvaluateSignals(*m, x, out);
      dynamic.push_back(out[m->layout->FindSignal("contact_force_z_N")]);
    }
  } record;
  record.m = &m;
  SimulationParams numerics = s.simulation;
  numerics.horizon = 0.2;
  Workspace workspace;
  ASSERT_EQ(Simulate(m, numerics, workspace, &record).status, RunStatus::kOk);
  ASSERT_GT(record.dynamic.size(), 10u);
  EXPECT_EQ(record.dynamic[0], 0.0);
  const auto first = std::find_if(record.dynamic.begin() + 1, record.dynamic.end(),
                                  [](double f) { return std::abs(f) > 1e-6; });
  ASSERT_NE(first, record.dynamic.end());
  EXPECT_LT(*first, 0.0) << "the first load on the follower's pin points up";
  EXPECT_LT(record.dynamic[5], 0.0);  // still down at 20 ms
}

TEST(Physical, TheJacobianIsExact) {
  for (FollowerLawKind law :
       {FollowerLawKind::kForce, FollowerLawKind::kFarEnd, FollowerLawKind::kPosition}) {
    for (GripKind grip : {GripKind::kPin, GripKind::kRigid}) {
      Scenario s = Physical(grip, law, 2.5);
      const Model m = BuildModel(s);
      s.simulation.horizon = 2.0;
      const std::vector<double> x = StateAtSample(m, s.simulation, 300);  // 1.2 s, mid-climb
      const std::size_t n = x.size();
      std::vector<double> jac(n * n), dx(n), exact_dx(n);
      EvaluateJacobian(m, x.data(), dx.data(), jac.data());
      EvaluateDerivatives(m, x.data(), exact_dx.data());
      for (std::size_t i = 0; i < n; ++i) {
        // To round-off: a dual number divides through a reciprocal, and a rotor's derivative is
        // the difference of terms ~1e5 times larger than itself.
        EXPECT_NEAR(dx[i], exact_dx[i],
                    1e-10 * std::max({1.0, std::abs(exact_dx[i]), 1e2 * std::abs(x[i])}))
            << i;
      }
      // Central differences err by h^2 f''' (1e-4 relative at the stiff entries) and by
      // round-off, f's own size times 1e-16 over h; a wrong entry is off by its own size.
      const std::size_t nonzero = test_support::ExpectCentralDifferences(
          m, x, jac, 1e-4, 1e-9, std::string(ToString(law)) + " " + ToString(grip));
      EXPECT_GT(nonzero, 300u);
    }
  }
}

TEST(Physical, Rk4AtHalfAMillisecondAndCvodeBdfAgree) {
  for (FollowerLawKind law : {FollowerLawKind::kForce, FollowerLawKind::kFarEnd}) {
    Scenario s = Physical(GripKind::kPin, law);
    s.simulation.horizon = 6.0;
    s.acceptance.max_tilt = 1.5;  // the force law tips the beam to 48°: compared all the same
    const Model m = BuildModel(s);
    Workspace workspace;
    SimulationParams rk4 = s.simulation, bdf = s.simulation;
    rk4.integrator = IntegratorKind::kRk4;
    rk4.stiff_rk4_step = 0.0005;
    bdf.integrator = IntegratorKind::kCvode;
    bdf.cvode_method = CvodeMethod::kBdf;
    bdf.rtol = 1e-9;
    bdf.atol = 1e-11;
    const RunResult a = Simulate(m, rk4, workspace), b = Simulate(m, bdf, workspace);
    ASSERT_EQ(a.status, RunStatus::kOk) << ToString(law);
    ASSERT_EQ(b.status, RunStatus::kOk) << ToString(law);
    EXPECT_NEAR(a.metrics.peak_abs, b.metrics.peak_abs, 1e-7) << ToString(law);
    // Two linear solvers at rtol 1e-5: the Newton iterates differ in their last digits.
    EXPECT_NEAR(a.metrics.iae, b.metrics.iae, 1e-5) << ToString(law);
  }
}

// The sparse path's pattern, taken at the initial state, holds every nonzero of the Jacobian at
// the states the run goes through (RK4 at 1 ms, checked every 0.5 s; the rigid runs until they
// leave their valid region).
TEST(Physical, TheJacobianPatternFromTheInitialStateHoldsEveryNonzeroAlongARun) {
  for (FollowerLawKind law :
       {FollowerLawKind::kForce, FollowerLawKind::kFarEnd, FollowerLawKind::kPosition}) {
    for (GripKind grip : {GripKind::kPin, GripKind::kRigid}) {
      const Model m = BuildModel(Physical(grip, law));
      std::vector<double> x = Initial(m);
      const std::size_t n = x.size();
      std::vector<double> scratch(n * n), jacobian(n * n), dx(n);
      std::vector<char> pattern(n * n);
      JacobianPattern(m, x, scratch.data(), pattern.data());
      std::size_t entries = 0;
      for (char p : pattern) entries += p != 0 ? 1 : 0;
      EXPECT_LT(entries, n * n / 4) << ToString(law) << " " << ToString(grip);  // sparse
      int checked = 0;
      for (int half_seconds = 1; half_seconds <= 30; ++half_seconds) {
        Integrate(m, x, 0.001, 500);
        if (CouplingDivergence(m, x).status == RunStatus::kDiverged) break;
        EvaluateJacobian(m, x.data(), dx.data(), jacobian.data());
        // An entry outside the pattern may only be the round-off of terms that cancel exactly
        // (a pin's force has no moment about the beam's axis; a force is rotated into the
        // sensor's frame and back): below 1e-12 of the largest entry, the grips' stiffness.
        double largest = 0.0;
        for (double v : jacobian) largest = std::max(largest, std::abs(v));
        for (std::size_t k = 0; k < n * n; ++k) {
          if (std::abs(jacobian[k]) > 1e-12 * largest) {
            ASSERT_EQ(pattern[k], 1)
                << ToString(law) << " " << ToString(grip) << " at " << 0.5 * half_seconds
                << " s: d f" << k % n << " / d x" << k / n << " = " << jacobian[k];
          }
        }
        ++checked;
      }
      EXPECT_GE(checked, 4) << ToString(law) << " " << ToString(grip);
    }
  }
}

// KLU on the pattern and Eigen's dense LU solve the same Newton systems: the same run to
// round-off in the iterates, far inside the tolerance.
TEST(Physical, TheSparseAndTheDenseLinearSolverGiveTheSameRun) {
  Workspace workspace;
  for (FollowerLawKind law :
       {FollowerLawKind::kForce, FollowerLawKind::kFarEnd, FollowerLawKind::kPosition}) {
    Scenario s = Physical(GripKind::kPin, law);
    s.simulation.stiff_method = StiffMethod::kBdf;  // auto's explicit path has no linear solver
    s.acceptance.max_tilt = 1.5;  // the force law tips the beam to 48°: compared all the same
    const Model m = BuildModel(s);
    SimulationParams sparse = s.simulation, dense = s.simulation;
    sparse.cvode_linear_solver = LinearSolverKind::kSparse;
    dense.cvode_linear_solver = LinearSolverKind::kDense;
    const RunResult a = Simulate(m, sparse, workspace), b = Simulate(m, dense, workspace);
    ASSERT_EQ(a.status, RunStatus::kOk) << ToString(law);
    ASSERT_EQ(b.status, RunStatus::kOk) << ToString(law);
    EXPECT_GT(a.stats.linear_setups, 0);
    EXPECT_NEAR(a.metrics.peak_abs, b.metrics.peak_abs, 1e-8) << ToString(law);
    // Two linear solvers at rtol 1e-5: the Newton iterates differ in their last digits.
    EXPECT_NEAR(a.metrics.iae, b.metrics.iae, 1e-5) << ToString(law);
  }
}

// At the pin grips; with rigid grips the light beams are lost (docs/physical.md says which mode).
TEST(Physical, ThePositionBenchmarkCarriesTheBeamAtEveryMass) {
  for (GripKind grip : {GripKind::kPin}) {
    for (double mass = 0.25; mass <= 5.0 + 1e-9; mass += 0.25) {
      const Scenario s = Physical(grip, FollowerLawKind::kPosition, mass);
      const Model m = BuildModel(s);
      struct Tilt final : SampleObserver {
        const Model* m;
        double worst = 0.0;
        void OnSample(std::size_t, double, std::span<const double> x) override {
          std::vector<double> out(m->layout->signals().size());
          EvaluateSignals(*m, x, out);
          worst = std::max(worst, std::abs(out[m->layout->FindSignal("beam_tilt_rad")]));
        }
      } tilt;
      tilt.m = &m;
      Workspace workspace;
      const RunResult r = Simulate(m, s.simulation, workspace, &tilt);
      ASSERT_EQ(r.status, RunStatus::kOk) << ToString(grip) << " " << mass << " kg: " << r.reason;
      // Level within a few degrees all the way up.
      EXPECT_LT(tilt.worst, 0.1) << ToString(grip) << " " << mass << " kg";
    }
  }
}

}  // namespace
}  // namespace tandemtune

namespace tandemtune {
namespace {

// The light beam's fastest mode (≈ 2 c_g / m_P) outruns RK4 at 1 ms: the step is halved, said so in
// the result, and the run agrees with the stiff path; it never ends silently unstable.
TEST(Physical, RK4AtOneMillisecondIsRetriedAtTheLightestBeamAndAgreesWithBdf) {
  Scenario s = Physical(GripKind::kPin, FollowerLawKind::kFarEnd, 0.1);
  s.simulation.horizon = 4.0;
  const Model m = BuildModel(s);
  Workspace workspace;
  SimulationParams rk4 = s.simulation;
  rk4.integrator = IntegratorKind::kRk4;
  rk4.stiff_rk4_step = 0.001;
  const RunResult fixed = Simulate(m, rk4, workspace);
  const RunResult stiff = Simulate(m, s.simulation, workspace);  // auto: BDF
  ASSERT_EQ(fixed.status, RunStatus::kOk) << fixed.reason;
  ASSERT_EQ(stiff.status, RunStatus::kOk) << stiff.reason;
  EXPECT_GE(fixed.halvings, 1);
  EXPECT_LT(fixed.step, 0.001);
  EXPECT_NEAR(fixed.metrics.peak_abs, stiff.metrics.peak_abs, 1e-5);
}

}  // namespace
}  // namespace tandemtune
