// A logged manoeuvre (docs/model.md §3): its interpolation against the functions it must be exact
// on, a log of the step's own reference flying the step, the CSV's refusals, and the scenario's
// rules and YAML.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/simulator.hpp"
#include "tandemtune/engine/manoeuvre_log.hpp"
#include "tandemtune/engine/timeseries.hpp"

namespace tandemtune {
namespace {

// The shaping filter's reference of the default step (ζ = 1): r = r_T (1 − (1 + ω t) e^{−ω t}),
// ṙ = r_T ω² t e^{−ω t}, sampled every `step` over [0, horizon], with its velocity or without.
std::string StepReferenceCsv(const Scenario& s, double step, double horizon, bool velocity) {
  const double w = s.manoeuvre.shaping_omega;
  std::string text = velocity ? "t_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps\n" : "t_s,x_m,y_m,z_m\n";
  const auto n = static_cast<int>(std::lround(horizon / step));
  for (int k = 0; k <= n; ++k) {
    const double t = k * step, e = std::exp(-w * t);
    text += fmt::format("{}", t);
    for (int i = 0; i < 3; ++i)
      text += fmt::format(",{}", s.manoeuvre.target[i] * (1 - (1 + w * t) * e));
    if (velocity) {
      for (int i = 0; i < 3; ++i) text += fmt::format(",{}", s.manoeuvre.target[i] * w * w * t * e);
    }
    text += "\n";
  }
  return text;
}

ManoeuvreLog Parsed(const std::string& text) {
  ManoeuvreLog log;
  const Status s = ParseManoeuvreLog("m.csv", text, &log);
  EXPECT_TRUE(s.ok()) << s.message();
  return log;
}

std::vector<double> Series(const Scenario& s, const char* signal) {
  const Model model = BuildModel(s);
  TimeSeriesRecorder recorder(model, s.simulation);
  Workspace workspace;
  EXPECT_EQ(Simulate(model, s.simulation, workspace, &recorder).status, RunStatus::kOk);
  const std::size_t c = model.layout->FindSignal(signal);
  std::vector<double> out;
  for (std::size_t k = 0; k < recorder.rows(); ++k) {
    out.push_back(recorder.values()[k * recorder.signals() + c]);
  }
  return out;
}

TEST(ManoeuvreLog, InterpolatesLinesLinearlyAndCubicsByHermiteExactly) {
  // A cubic with its derivative: Hermite reproduces it between samples; positions alone give the
  // chord.
  const auto p = [](double t) { return 0.3 * t * t * t - t * t + 2 * t - 1; };
  const auto dp = [](double t) { return 0.9 * t * t - 2 * t + 2; };
  std::string with = "t_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps\n", without = "t_s,x_m,y_m,z_m\n";
  for (const double t : {0.0, 0.5, 1.25, 2.0}) {
    with += fmt::format("{},{},{},{},{},{},{}\n", t, p(t), 2 * t, -p(t), dp(t), 2.0, -dp(t));
    without += fmt::format("{},{},{},{}\n", t, p(t), 2 * t, -p(t));
  }
  const ManoeuvreLog hermite = Parsed(with), linear = Parsed(without);
  for (double t = 0.0; t <= 2.0; t += 0.01) {
    double r[3], v[3];
    hermite.At(t, r, v);
    EXPECT_NEAR(r[0], p(t), 1e-13) << t;
    EXPECT_NEAR(v[0], dp(t), 1e-12) << t;
    EXPECT_NEAR(r[1], 2 * t, 1e-13);
    EXPECT_NEAR(r[2], -p(t), 1e-13);
    linear.At(t, r, v);
    EXPECT_NEAR(r[1], 2 * t, 1e-13);  // a line, exactly
    EXPECT_NEAR(v[1], 2.0, 1e-12);
  }
  double r[3], v[3];
  linear.At(0.75, r, v);  // the chord between 0.5 and 1.25
  EXPECT_NEAR(r[0], p(0.5) + (0.75 - 0.5) / 0.75 * (p(1.25) - p(0.5)), 1e-14);
  EXPECT_NEAR(v[0], (p(1.25) - p(0.5)) / 0.75, 1e-13);
}

// The step's own reference, logged at the output samples, flies the step: the logged reference is
// the shaping filter's at every sample and linear between, so Err_z agrees to the reference's
// curvature over one 4 ms sample (a few µm of a 9 mm peak).
TEST(LoggedManoeuvre, TheStepsOwnReferenceFliesTheStep) {
  Scenario step;
  step.payload.mass = 2.5;
  step.follower.p_z = 150;
  for (const bool velocity : {true, false}) {
    SCOPED_TRACE(velocity ? "with velocity" : "positions only");
    Scenario logged = step;
    logged.manoeuvre.kind = ManoeuvreKind::kLogged;
    logged.manoeuvre.log = "step.csv";
    logged.manoeuvre.log_data = std::make_shared<ManoeuvreLog>(Parsed(
        StepReferenceCsv(step, step.simulation.output_step, step.simulation.horizon, velocity)));
    ASSERT_TRUE(Validate(logged).ok()) << Validate(logged).message();
    for (const char* signal : {"err_z_m", "leader_z_m", "follower_y_m"}) {
      const std::vector<double> a = Series(step, signal), b = Series(logged, signal);
      ASSERT_EQ(a.size(), b.size());
      double worst = 0.0, peak = 0.0;
      for (std::size_t k = 0; k < a.size(); ++k) {
        worst = std::max(worst, std::abs(a[k] - b[k]));
        peak = std::max(peak, std::abs(a[k]));
      }
      // From positions alone the run starts at the first chord's velocity, 2 mm/s where the step
      // starts at rest: an offset of under a millimetre that the positions cannot tell apart.
      EXPECT_LT(worst, velocity ? 5e-6 : 1e-3) << signal;
      EXPECT_GT(peak, 1e-3) << signal;
      std::printf("%s %s: worst %.3g of peak %.3g\n", velocity ? "hermite" : "linear", signal,
                  worst, peak);
    }
  }
  // The same log at 50 Hz with its velocities, interpolated by Hermite to the 4 ms samples.
  Scenario logged = step;
  logged.manoeuvre.kind = ManoeuvreKind::kLogged;
  logged.manoeuvre.log = "step.csv";
  logged.manoeuvre.log_data =
      std::make_shared<ManoeuvreLog>(Parsed(StepReferenceCsv(step, 0.02, 15.0, true)));
  const std::vector<double> a = Series(step, "err_z_m"), b = Series(logged, "err_z_m");
  double worst = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) worst = std::max(worst, std::abs(a[k] - b[k]));
  EXPECT_LT(worst, 5e-6);
}

// The held reference is exact at every output sample whatever the step: a logged run at an eighth
// of the RK4 step (the tighter integrator) agrees with the default one to its integration error.
TEST(LoggedManoeuvre, AgreesWithItselfAtAnEighthOfTheStep) {
  Scenario s;
  s.payload.mass = 2.5;
  s.simulation.horizon = 12.0;
  s.manoeuvre.kind = ManoeuvreKind::kLogged;
  s.manoeuvre.log = "m.csv";
  // A climb of 1.5 m and a sideways metre, positions only, every 0.1 s.
  std::string text = "t_s,x_m,y_m,z_m\n";
  for (int k = 0; k <= 120; ++k) {
    const double t = 0.1 * k, u = std::clamp((t - 2.0) / 4.0, 0.0, 1.0);
    text += fmt::format("{},{},{},{}\n", t, 0.0, std::sin(3.14159 * u), 1.5 * u * u * (3 - 2 * u));
  }
  s.manoeuvre.log_data = std::make_shared<ManoeuvreLog>(Parsed(text));
  ASSERT_TRUE(Validate(s).ok()) << Validate(s).message();
  Scenario fine = s;
  fine.simulation.rk4_step = s.simulation.rk4_step / 8.0;
  const std::vector<double> a = Series(s, "err_z_m"), b = Series(fine, "err_z_m");
  ASSERT_EQ(a.size(), b.size());
  double worst = 0.0, peak = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    worst = std::max(worst, std::abs(a[k] - b[k]));
    peak = std::max(peak, std::abs(a[k]));
  }
  EXPECT_GT(peak, 0.01);
  EXPECT_LT(worst, 1e-7);  // measured: 6e-9 m of an 85 mm peak
  std::printf("peak %.6g m, worst difference %.3g m\n", peak, worst);
}

// From log_start on: the run starts from the log's state there, in the trim of its uniform motion:
// where the logged leader hovers, all at rest; where it flies steadily, all moving with it, so that
// nothing moves against anything else, on either coupling.
TEST(LoggedManoeuvre, StartsFromTheLogsStateAtItsStart) {
  for (const Coupling coupling : {Coupling::kPaper, Coupling::kPhysical}) {
    SCOPED_TRACE(coupling == Coupling::kPaper ? "paper" : "physical");
    Scenario s;
    s.simulation.coupling = coupling;
    s.manoeuvre.kind = ManoeuvreKind::kLogged;
    s.manoeuvre.log = "m.csv";
    // A climb to (2, 1, 3) by 5 s, a hover to 25 s, then 1 m/s along x.
    s.manoeuvre.log_data = std::make_shared<ManoeuvreLog>(
        Parsed("t_s,x_m,y_m,z_m\n0,0,0,0\n5,2,1,3\n25,2,1,3\n55,32,1,3\n"));
    s.manoeuvre.log_start = 5.0;
    ASSERT_TRUE(Validate(s).ok()) << Validate(s).message();
    Model model = BuildModel(s);
    std::vector<double> x(model.layout->size());
    InitialState(model, x);
    const std::size_t leader = model.layout->leader(), follower = model.layout->follower();
    EXPECT_EQ(x[leader + vehicle_state::kPos + 2], 3.0);
    EXPECT_EQ(x[leader + vehicle_state::kPos + 0], 2.0);
    EXPECT_EQ(x[follower + vehicle_state::kPos + 0], 2.0 - s.payload.beam_length);
    EXPECT_EQ(x[follower + vehicle_state::kPos + 2], 3.0);
    for (const double e : Series(s, "err_z_m")) EXPECT_NEAR(e, 0.0, 1e-9);  // a hover
    s.manoeuvre.log_start = 27.0;  // in steady flight at 1 m/s
    model = BuildModel(s);
    InitialState(model, x);
    EXPECT_EQ(x[leader + vehicle_state::kVel + 0], 1.0);
    EXPECT_EQ(x[follower + vehicle_state::kVel + 0], 1.0);
    const std::vector<double> err = Series(s, "err_z_m"), lx = Series(s, "leader_x_m"),
                              fx = Series(s, "follower_x_m");
    for (std::size_t k = 0; k < err.size(); ++k) {
      EXPECT_NEAR(err[k], 0.0, 1e-6) << k;
      EXPECT_NEAR(lx[k] - fx[k], s.payload.beam_length, 1e-6) << k;
      EXPECT_NEAR(lx[k], 4.0 + 0.004 * static_cast<double>(k), 1e-6) << k;
    }
    s.manoeuvre.log_start = 45.0;
    EXPECT_EQ(Validate(s).message(),
              "manoeuvre.log: m.csv covers 0 to 55 s, not manoeuvre.log_start = 45 s to log_start "
              "+ simulation.horizon = 60 s");
  }
}

TEST(LoggedManoeuvre, TheScenarioNamesItsLogAndWritesItBack) {
  Scenario s;
  ASSERT_TRUE(ApplyOverride("manoeuvre.log", "it's.csv", &s).ok());
  EXPECT_EQ(Validate(s).message(),
            "manoeuvre.log: names it's.csv, but manoeuvre.kind is step; set manoeuvre.kind = "
            "logged to fly it");
  ASSERT_TRUE(ApplyOverride("manoeuvre.kind", "logged", &s).ok());
  EXPECT_TRUE(Validate(s).ok());  // not read yet: the front end reads it
  EXPECT_THROW(BuildModel(s), std::invalid_argument);
  s.manoeuvre.log_data =
      std::make_shared<ManoeuvreLog>(Parsed("t_s,x_m,y_m,z_m\n0,0,0,0\n20,1,1,1\n"));
  const std::string yaml = ScenarioToYaml(s);
  EXPECT_NE(yaml.find("  log: 'it''s.csv'  # the CSV kind logged flies (2 samples, digest "),
            std::string::npos)
      << yaml;
  Scenario back;
  ASSERT_TRUE(ApplyScenarioYaml(yaml, &back).ok());
  EXPECT_EQ(back.manoeuvre.log, "it's.csv");
  EXPECT_EQ(back.manoeuvre.kind, ManoeuvreKind::kLogged);
  EXPECT_EQ(back.manoeuvre.log_data, nullptr);  // read again by the front end
  // The samples are the hash's: another log under the same name hashes differently.
  Scenario other = s;
  other.manoeuvre.log_data =
      std::make_shared<ManoeuvreLog>(Parsed("t_s,x_m,y_m,z_m\n0,0,0,0\n20,1,1,2\n"));
  EXPECT_NE(ScenarioHash(s), ScenarioHash(other));
  EXPECT_FALSE(s == other);
  Scenario none;
  none.manoeuvre.kind = ManoeuvreKind::kLogged;
  EXPECT_EQ(Validate(none).message(),
            "manoeuvre.log: manoeuvre.kind = logged needs the CSV of the leader's reference (t_s, "
            "x_m, y_m, z_m)");
  s.simulation.integrator = IntegratorKind::kCvode;
  EXPECT_EQ(Validate(s).message(),
            "simulation.integrator: cvode cannot integrate a logged manoeuvre, whose reference is "
            "held over each output sample; use rk4 or auto");
  EXPECT_EQ(ApplyOverride("manoeuvre.log", "a\nb", &s).message(),
            "manoeuvre.log: a path without control characters (got 'a\\nb')");
}

TEST(ManoeuvreLog, RefusesEveryMalformedLogWithOneLine) {
  const std::pair<const char*, const char*> cases[] = {
      {"", "m.csv: line 1: expected a header row"},
      {"t_s,x_m,y_m\n0,0,0\n",
       "m.csv: line 1: expected the columns t_s, x_m, y_m, z_m (or leader_x_m, leader_y_m, "
       "leader_z_m), optionally vx_mps, vy_mps, vz_mps"},
      {"t_s,x_m,y_m,z_m,vx_mps\n0,0,0,0,0\n",
       "m.csv: line 1: has 1 of the three velocity columns vx_mps, vy_mps, vz_mps: give all or "
       "none"},
      {"t_s,x_m,y_m,z_m\n0,0,0,0\n1,0,0\n", "m.csv: line 3: has 3 cells, the header 4"},
      {"t_s,x_m,y_m,z_m\n0,0,0,0\n1,0,0,0\n1,0,0,0\n",
       "m.csv: line 4: t_s must be strictly ascending (1 after 1)"},
      {"t_s,x_m,y_m,z_m\n0,0,0,0\n2,0,0,0\n1,0,0,0\n",
       "m.csv: line 4: t_s must be strictly ascending (1 after 2)"},
      {"t_s,x_m,y_m,z_m\n0,0,0,0\n1,0,x,0\n", "m.csv: line 3: y_m: expected a number, got 'x'"},
      {"t_s,x_m,y_m,z_m\n0,0,0,0\n1,0,0,500\n",
       "m.csv: line 3: z_m: must be at most 400 m in magnitude (got 500)"},
      {"t_s,x_m,y_m,z_m\n0,0,0,0\n", "m.csv: has 1 sample, a manoeuvre needs at least two"},
  };
  for (const auto& [text, message] : cases) {
    ManoeuvreLog log;
    log.t = {42.0};
    EXPECT_EQ(ParseManoeuvreLog("m.csv", text, &log).message(), message) << text;
    EXPECT_EQ(log.t, std::vector<double>{42.0});  // nothing of a refused log is kept
  }
  // simulate's own columns are a log too: the leader's measured position and velocity.
  const ManoeuvreLog log = Parsed(
      "t_s,leader_x_m,leader_y_m,leader_z_m,leader_vx_mps,"
      "leader_vy_mps,leader_vz_mps,err_z_m\n0,1,2,3,0,0,0,9\n"
      "1,1,2,4,0,0,1,9\n");
  EXPECT_EQ(log.pos[2], (std::vector<double>{3.0, 4.0}));
  EXPECT_EQ(log.vel[2], (std::vector<double>{0.0, 1.0}));
}

}  // namespace
}  // namespace tandemtune
