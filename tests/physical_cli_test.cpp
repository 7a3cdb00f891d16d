// The physical coupling from the command line: the time series' own columns, `analyze` on both
// couplings (against the library's own linearisation), the study of `run --laws` and
// `bench --coupling physical`.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"
#include "tandemtune/engine/analyze.hpp"

namespace tandemtune::testing_cli {
namespace {

std::vector<std::string> Lines(const std::string& text) {
  return Split(text, '\n');
}

TEST_F(Cli, ThePhysicalTimeSeriesHasTheTiltBothGripForcesAndTheSensorsReading) {
  const Result r =
      Tool("simulate --set simulation.coupling=physical --set follower.law=far_end --out run.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  // The explicit stiff path at 5 kg: rk4_dense at 2 over the fastest mode's rate (about 207 /s).
  EXPECT_NE(r.out.find("integrator rk4_dense (step 0.009"), std::string::npos) << r.out;
  const Result bdf = Tool(
      "simulate --set simulation.coupling=physical --set follower.law=far_end "
      "--set simulation.stiff_method=bdf");
  EXPECT_NE(bdf.out.find("cvode (BDF, autodiff Jacobian, sparse LU, rtol 1e-05, atol 1e-07)"),
            std::string::npos)
      << bdf.out;
  const std::vector<std::string> rows = Lines(Slurp(dir_ / "run.csv"));
  ASSERT_EQ(rows.size(), 3752u);  // header, t = 0 … 15 s
  const std::vector<std::string> head = Split(rows[0], ',');
  for (const char* c : {"beam_tilt_rad", "grip_leader_force_z_N", "grip_follower_force_z_N",
                        "sensor_force_z_N", "sensor_torque_y_Nm", "err_z_m"}) {
    EXPECT_NE(std::find(head.begin(), head.end(), c), head.end()) << c;
  }
  // At t = 0 each grip holds half the 5 kg beam's weight; the sensor reads it in the body frame.
  const std::vector<std::string> first = Split(rows[1], ',');
  const auto at = [&](const char* c) {
    return std::stod(first[std::find(head.begin(), head.end(), c) - head.begin()]);
  };
  EXPECT_NEAR(at("grip_follower_force_z_N"), -0.5 * 5.0 * 9.81, 1e-9);
  EXPECT_NEAR(at("sensor_force_z_N"), -0.5 * 5.0 * 9.81, 1e-9);
  EXPECT_EQ(at("beam_tilt_rad"), 0.0);
  // The paper coupling's series keeps its columns.
  ASSERT_EQ(Tool("simulate --out paper.csv").code, 0);
  EXPECT_EQ(Split(Lines(Slurp(dir_ / "paper.csv"))[0], ',').size(), 31u);
}

TEST_F(Cli, AnalyzeWritesTheLibrarysSpectrumForBothCouplings) {
  for (const char* coupling : {"paper", "physical"}) {
    const Result r = Tool(std::string("analyze --set simulation.coupling=") + coupling +
                          " --masses 1,5 --pz 100,200 --out a.csv");
    ASSERT_EQ(r.code, 0) << r.err;
    const std::vector<std::string> rows = Lines(Slurp(dir_ / "a.csv"));
    ASSERT_EQ(rows.size(), 5u);
    EXPECT_EQ(rows[0],
              "mass_kg,pz_rpm_per_N,stable,rightmost_real_per_s,rightmost_hz,rightmost_damping,"
              "fastest_per_s,neutral_modes,states");
    Scenario s;
    s.simulation.coupling =
        std::string(coupling) == "paper" ? Coupling::kPaper : Coupling::kPhysical;
    s.payload.mass = 5.0;
    s.follower.p_z = 200.0;
    const ModeSummary m = LinearModes(s, 1e-4);
    const std::vector<std::string> last = Split(rows[4], ',');
    EXPECT_EQ(last[0], "5");
    EXPECT_EQ(last[2], m.stable ? "yes" : "no");
    EXPECT_NEAR(std::stod(last[3]), m.rightmost_real, 1e-9 * std::abs(m.rightmost_real));
    // Paper: two vehicles (16 each), the reference (6), sensor (3) and law (9). Physical with the
    // force law: the beam's 13 in place of the paper coupling's 0, and no far-end filter.
    EXPECT_EQ(std::stoi(last[8]), std::string(coupling) == "paper" ? 50 : 63);
    // The physical coupling's grips are the stiff part: two orders above the paper coupling's.
    if (std::string(coupling) == "physical") {
      EXPECT_GT(std::stod(last[6]), 150.0);
    } else {
      EXPECT_LT(std::stod(last[6]), 100.0);
    }
  }
  const Result bad = Tool("analyze --tolerance 0 --out a.csv");
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(bad.err, "tandemtune: error: --tolerance: must be a positive number (got 0)\n");
}

// A linearisation whose modes vanish at the tolerance cannot say "stable": an IMU filter of 1e-3
// 1/s under a tolerance of 1e-2 adds three neutral modes to the composition's own six. It used to
// count as stable.
TEST_F(Cli, AnalyzeCallsADegenerateLinearisationUntrustedNeverStable) {
  const Result r = Tool(
      "analyze --set follower.accel_filter_rate=1e-3 --tolerance 1e-2 --masses 5 --pz 200 --out "
      "a.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("0 stable, 1 untrusted (a degenerate linearisation: see the csv)"),
            std::string::npos)
      << r.out;
  const std::vector<std::string> rows = Lines(Slurp(dir_ / "a.csv"));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].substr(0, rows[1].find(",,,,")), "5,200,untrusted");
  Scenario s;
  s.follower.accel_filter_rate = 1e-3;
  const ModeSummary m = LinearModes(s, 1e-2);
  EXPECT_FALSE(m.trusted);
  EXPECT_FALSE(m.stable);
  EXPECT_EQ(m.untrusted, "9 neutral modes where the composition has 6");
  // At the default tolerance the same loop is judged.
  EXPECT_TRUE(LinearModes(s, 1e-4).trusted);
}

TEST_F(Cli, TheStudyRunsEveryLawAndGripAndComparesThemInOneTable) {
  const Result r = Tool(
      "run --laws far_end,position --grips pin --masses 1,2,2.5,4,5 --pz 80:60:200 --rules 2 "
      "--validate-masses 1,5 --out study");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"study/study.md", "study/study.json", "study/paper_force/table.csv",
                        "study/far_end_pin/analyze.csv", "study/far_end_pin/model.json",
                        "study/position_pin/waveform.csv"}) {
    EXPECT_TRUE(fs::exists(dir_ / f)) << f;
  }
  const std::string md = Slurp(dir_ / "study" / "study.md");
  EXPECT_NE(md.find("| far_end | pin | carries the beam"), std::string::npos) << md;
  EXPECT_NE(md.find("| force | paper coupling |"), std::string::npos) << md;
  const nlohmann::json j = nlohmann::json::parse(Slurp(dir_ / "study" / "study.json"));
  ASSERT_EQ(j.size(), 3u);
  // The study's optimum at 2.5 kg is its case's own table row.
  const std::vector<std::string> table = Lines(Slurp(dir_ / "study" / "far_end_pin" / "table.csv"));
  const std::vector<std::string> row = Split(table[3], ',');
  EXPECT_EQ(row[0], "2.5");  // the third mass
  EXPECT_DOUBLE_EQ(j[1]["optimum"][1]["pz_opt"].get<double>(), std::stod(row[3]));
  // A bad law is refused before anything is written.
  const Result bad = Tool("run --laws magnet --out other");
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(bad.err,
            "tandemtune: error: --laws: must be one of force | far_end | position | "
            "far_end_integral | force_washout (got 'magnet')\n");
  EXPECT_FALSE(fs::exists(dir_ / "other"));
}

TEST_F(Cli, ThePhysicalBenchReportsEveryIntegratorAgainstTheTightReference) {
  const Result r = Tool("bench --coupling physical --repeats 1 --json b.json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(Slurp(dir_ / "b.json"));
  ASSERT_EQ(j["runs"].size(), 6u * 10u);  // 3 laws x 2 grips x 10 settings (auto the last)
  int defaults = 0;
  for (const auto& row : j["runs"]) {
    if (row["is_default"].get<bool>()) {
      ++defaults;
      if (row["status"] == "ok") {
        // The defaults' promise at 5 kg: within 1e-5 m of CVODE BDF at rtol 1e-10.
        EXPECT_LT(row["err_vs_reference_m"].get<double>(), 1e-5) << row.dump();
      }
    }
  }
  EXPECT_EQ(defaults, 6);
  EXPECT_GT(j["sweep_runs_per_s"].get<double>(), 0.0);
  const Result bad = Tool("bench --coupling beam");
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(bad.err, "tandemtune: error: --coupling: must be paper or physical (got 'beam')\n");
}

}  // namespace
}  // namespace tandemtune::testing_cli

namespace tandemtune::testing_cli {
namespace {

// A beam of its own refuses m_P < 0.1 kg, so without --masses the grid starts at 0.25 kg there.
TEST_F(Cli, ThePhysicalCouplingsDefaultMassesStartAtAQuarterKilogram) {
  ASSERT_EQ(Tool("sweep --set simulation.coupling=physical --pz 140 --out s.csv").code, 0);
  const std::vector<std::string> rows = Split(Slurp(dir_ / "s.csv"), '\n');
  ASSERT_EQ(rows.size(), 21u);
  EXPECT_EQ(Split(rows[1], ',')[0], "0.25");
  EXPECT_EQ(Split(rows[20], ',')[0], "5");
  ASSERT_EQ(Tool("sweep --pz 140 --out p.csv").code, 0);  // the paper coupling's from 0
  EXPECT_EQ(Split(Split(Slurp(dir_ / "p.csv"), '\n')[1], ',')[0], "0");
}

}  // namespace
}  // namespace tandemtune::testing_cli
