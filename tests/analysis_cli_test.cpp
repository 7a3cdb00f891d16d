// `analyze --margins`, `--bode` and `--linear-out` from the command line: their columns, what the
// figures are drawn from, and every bad input refused with one line, exit 2 and nothing written.
// (Their numbers against Octave's control package: octave_test.cpp; against hand calculations
// and the eigenvalues: linear_analysis_test.cpp.)
#include <cmath>
#include <numbers>

#include "cli_fixture.hpp"

namespace {

using namespace tandemtune::testing_cli;

TEST_F(Cli, AnalyzeRefusesUnknownLoopsSignalsAndFrequencies) {
  const std::pair<const char*, const char*> cases[] = {
      {"analyze --margins follower_q",
       "tandemtune: error: --margins: no loop named 'follower_q' (the loops: follower_z, "
       "follower_x, follower_y, leader_z)\n"},
      {"analyze --bode reference_q:err_z",
       "tandemtune: error: --bode: no input named 'reference_q' (the inputs: follower_collective, "
       "follower_pitch, follower_roll, leader_collective, reference_z, force_x, force_y, force_z, "
       "wind_x, wind_y, wind_z)\n"},
      {"analyze --bode reference_z:tilt",
       "tandemtune: error: --bode: no output named 'tilt' (the outputs: follower_collective_cmd, "
       "follower_pitch_cmd, follower_roll_cmd, leader_collective_cmd, err_z, leader_z, "
       "follower_z)\n"},
      {"analyze --bode reference_z",
       "tandemtune: error: --bode: must be INPUT:OUTPUT or open:LOOP (got 'reference_z')\n"},
      {"analyze --bode open:leader_x",
       "tandemtune: error: --bode: no loop named 'leader_x' (the loops: follower_z, follower_x, "
       "follower_y, leader_z)\n"},
      {"analyze --bode reference_z:err_z --frequencies 0:10:20",
       "tandemtune: error: --frequencies: must be W_MIN:W_MAX:POINTS with 0 < W_MIN < W_MAX "
       "[rad/s] and 2 <= POINTS <= 100000 (got '0:10:20')\n"},
      {"analyze --bode reference_z:err_z --frequencies=",
       "tandemtune: error: --frequencies: 1 required TEXT missing (see tandemtune --help)\n"},
      {"analyze --bode reference_z:err_z --frequencies -1:10:20",
       "tandemtune: error: --frequencies: must be W_MIN:W_MAX:POINTS with 0 < W_MIN < W_MAX "
       "[rad/s] and 2 <= POINTS <= 100000 (got '-1:10:20')\n"},
      {"analyze --bode reference_z:err_z --frequencies 1:10:1",
       "tandemtune: error: --frequencies: must be W_MIN:W_MAX:POINTS with 0 < W_MIN < W_MAX "
       "[rad/s] and 2 <= POINTS <= 100000 (got '1:10:1')\n"},
      {"analyze --bode wind_x:err_z",
       "tandemtune: error: --bode: wind_x acts through disturbance.wind.drag, which is 0 in this "
       "scenario: set it > 0\n"},
      {"analyze --bode-figure b.png",
       "tandemtune: error: --bode-figure: needs --bode (the response to draw)\n"},
      {"analyze --linear-out loops.txt",
       "tandemtune: error: --linear-out: must end in .m (got 'loops.txt')\n"},
      {"analyze --bode reference_z:err_z --bode-out analyze.csv",
       "tandemtune: error: --bode-out: analyze.csv is also the output --out\n"},
  };
  ExpectRefused(cases);
  EXPECT_TRUE(Files().empty());
}

// The margins' columns beside the spectrum's, the delay margin the phase margin over its
// crossover, the disk's gains from its α, and the frequency response's rows per point.
TEST_F(Cli, AnalyzeMarginsAndBodeWriteTheirColumns) {
  const Result r = Tool(
      "analyze --masses 1,5 --pz 100,150 --margins follower_x --bode force_x:err_z "
      "--frequencies 0.1:10:5 --linear-out loops.m --out m.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("analyze: 5 frequencies from 0.1 to 10 rad/s at 4 points; wrote bode.csv"),
            std::string::npos)
      << r.out;
  const auto rows = CsvRows(Slurp(dir_ / "m.csv"));
  ASSERT_EQ(rows.size(), 5u);
  const auto& h = rows[0];
  const auto col = [&](const char* name) { return ColumnIndex(h, name); };
  for (const char* c :
       {"loop", "gm_up", "gm_up_db", "w_gm_up_rad_s", "gm_down", "pm_deg", "w_pm_rad_s",
        "delay_margin_s", "disk_alpha", "disk_gm_low", "disk_gm_high", "disk_pm_deg", "ms", "mt"}) {
    EXPECT_LT(col(c), h.size()) << c;
  }
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto at = [&](const char* c) { return std::stod(rows[i][col(c)]); };
    EXPECT_EQ(rows[i][col("loop")], "follower_x");
    EXPECT_NEAR(at("delay_margin_s"), at("pm_deg") * std::numbers::pi / 180 / at("w_pm_rad_s"),
                1e-12);
    EXPECT_NEAR(at("gm_up_db"), 20 * std::log10(at("gm_up")), 1e-12);
    const double a = at("disk_alpha");
    EXPECT_NEAR(at("disk_gm_high"), (2 + a) / (2 - a), 1e-12);
    EXPECT_NEAR(at("disk_pm_deg"), 2 * std::atan(a / 2) * 180 / std::numbers::pi, 1e-12);
    EXPECT_LT(at("disk_gm_high"), at("gm_up"));  // the disk is the more cautious
    // |S| at the phase crossover is GM/(GM − 1), and at the gain crossover 1/(2 sin(PM/2)).
    const double gm = at("gm_up"), pm = at("pm_deg") * std::numbers::pi / 180;
    EXPECT_GE(at("ms"), gm / (gm - 1) - 1e-9);
    EXPECT_GE(at("ms"), 1 / (2 * std::sin(pm / 2)) - 1e-9);
  }
  const auto bode = CsvRows(Slurp(dir_ / "bode.csv"));
  ASSERT_EQ(bode.size(), 1u + 4u * 5u);
  EXPECT_EQ(bode[0],
            (std::vector<std::string>{"mass_kg", "pz_rpm_per_N", "from", "to", "unit", "w_rad_s",
                                      "magnitude", "magnitude_db", "phase_deg"}));
  EXPECT_EQ(bode[1][2] + " " + bode[1][3] + " " + bode[1][4], "force_x err_z m/N");
  const std::string m = Slurp(dir_ / "loops.m");
  EXPECT_NE(m.find("loops{4}.sys = ss("), std::string::npos);
  EXPECT_EQ(m.find("loops{5}"), std::string::npos);
}

// A constraint moves the optimum exactly where it binds: at 2 kg the follower's vertical phase
// margin at the best gain is above 80°, so the row is the unconstrained row to the last digit; at
// 4.5 kg it is below, so the optimum moves to a higher gain whose margin is 80° (within 0.1 %), at
// a larger error, and `analyze --margins` finds the same margin there.
TEST_F(Cli, AConstraintMovesTheOptimumExactlyWhereItBinds) {
  const std::string grid = "table --masses 2,4.5 --pz 100:10:200 ";
  ASSERT_EQ(Tool(grid + "--out free.csv").code, 0);
  const Result bound = Tool(grid + "--set tuning.constraint.min_phase_margin=80 --out pm.csv");
  ASSERT_EQ(bound.code, 0) << bound.err;
  const auto free = CsvRows(Slurp(dir_ / "free.csv")), pm = CsvRows(Slurp(dir_ / "pm.csv"));
  ASSERT_EQ(free.size(), 3u);
  ASSERT_EQ(pm.size(), 3u);
  const std::size_t plain = free[0].size();
  EXPECT_EQ(pm[0], [&] {
    std::vector<std::string> h = free[0];
    h.push_back("active_constraint");
    h.push_back("phase_margin_opt_deg");
    return h;
  }());
  // 2 kg: not binding, the same row.
  EXPECT_EQ(std::vector<std::string>(pm[1].begin(), pm[1].begin() + plain), free[1]);
  EXPECT_EQ(pm[1][plain], "none");
  EXPECT_GT(std::stod(pm[1][plain + 1]), 80.0);
  // 4.5 kg: binding.
  EXPECT_EQ(pm[2][plain], "min_phase_margin");
  const double margin = std::stod(pm[2][plain + 1]);
  EXPECT_GE(margin, 80.0);
  EXPECT_LE(margin, 80.08);
  EXPECT_EQ(pm[2][6], "ok");
  EXPECT_GT(std::stod(pm[2][3]), std::stod(free[2][3]));  // a higher gain
  EXPECT_GT(std::stod(pm[2][4]), std::stod(free[2][4]));  // a larger error
  // The margin at that gain by analyze's own (finer) search.
  ASSERT_EQ(
      Tool("analyze --masses 4.5 --pz " + pm[2][3] + " --margins follower_z --out a.csv").code, 0);
  const auto a = CsvRows(Slurp(dir_ / "a.csv"));
  const std::size_t col = ColumnIndex(a[0], "pm_deg");
  EXPECT_NEAR(std::stod(a[1][col]), margin, 1e-9 * margin);
}

// A constraint no grid point meets is the row's own status, with no optimum; a constraint on a
// quantity the coupling does not have is refused.
TEST_F(Cli, AnInfeasibleMassIsNoOptimumAndAConstraintNeedsItsQuantity) {
  ASSERT_EQ(
      Tool("table --masses 1,2 --set tuning.constraint.min_phase_margin=179 --out t.csv").code, 0);
  const auto rows = CsvRows(Slurp(dir_ / "t.csv"));
  ASSERT_EQ(rows.size(), 3u);
  for (std::size_t i = 1; i < 3; ++i) {
    EXPECT_EQ(rows[i][6], "infeasible");
    EXPECT_EQ(rows[i][3], "");  // no optimum
    EXPECT_EQ(rows[i][8], "");  // no active constraint
  }
  const std::pair<const char*, const char*> cases[] = {
      {"table --set tuning.constraint.max_tilt=0.1 --out x.csv",
       "tandemtune: error: scenario: tuning.constraint.max_tilt: the paper coupling has no beam "
       "of its own to tilt; set simulation.coupling = physical\n"},
      {"table --set tuning.constraint.min_phase_margin=-5 --out x.csv",
       "tandemtune: error: --set tuning.constraint.min_phase_margin: must be in [0, 180) (got "
       "-5)\n"},
  };
  for (const auto& [args, message] : cases) {
    const Result r = Tool(args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_EQ(r.err, message) << args;
  }
  EXPECT_FALSE(fs::exists(dir_ / "x.csv"));
}

// A constrained table interrupted after some of its rows were refined and resumed is the
// uninterrupted table, byte for byte: the checkpoint's row records carry the active constraint
// and the constraints' values.
TEST_F(Cli, AConstrainedTableResumesToTheSameBytes) {
  const std::string table =
      "table --masses 3:1:5 --pz 100:10:160 --threads 1 "
      "--set tuning.constraint.min_phase_margin=80 ";
  ASSERT_EQ(Tool(table + "--out full.csv").code, 0);
  // 21 grid points, then the rows: stopped after the second row.
  ASSERT_EQ(HookedTool(table + "--out t.csv", "TANDEMTUNE_FAULT_STOP_AFTER=23").code, 130);
  const std::string checkpoint = Slurp(dir_ / "t.csv.checkpoint");
  EXPECT_NE(checkpoint.find(" C 3 "), std::string::npos) << checkpoint;  // 4 kg: binding
  ASSERT_EQ(Tool(table + "--out t.csv").code, 0);
  EXPECT_EQ(Slurp(dir_ / "t.csv"), Slurp(dir_ / "full.csv"));
}

// A joint table of P_Z and D_Z takes the same path: at 2 kg the unconstrained row, at 4.5 kg the
// optimum moved to the margin's boundary in both gains.
TEST_F(Cli, AConstraintBindsAJointTableWhereItBinds) {
  const std::string grid =
      "table --masses 2,4.5 --gain follower.p_z=100:10:200 "
      "--gain follower.d_z=0:1:3 ";
  ASSERT_EQ(Tool(grid + "--out free.csv").code, 0);
  ASSERT_EQ(Tool(grid + "--set tuning.constraint.min_phase_margin=80 --out pm.csv").code, 0);
  const auto free = CsvRows(Slurp(dir_ / "free.csv")), pm = CsvRows(Slurp(dir_ / "pm.csv"));
  ASSERT_EQ(pm.size(), 3u);
  const std::size_t plain = free[0].size();
  EXPECT_EQ(std::vector<std::string>(pm[1].begin(), pm[1].begin() + plain), free[1]);
  EXPECT_EQ(pm[1][plain], "none");
  EXPECT_EQ(pm[2][plain], "min_phase_margin");
  EXPECT_NEAR(std::stod(pm[2][plain + 1]), 80.0, 0.08);
  EXPECT_GE(std::stod(pm[2][plain + 1]), 80.0);
  EXPECT_GT(std::stod(pm[2][4]), std::stod(free[2][4]));  // the constraint costs error
}

// The margins' map and the Bode plot are drawn, each as a PNG and its SVG.
TEST_F(Cli, AnalyzeDrawsTheMarginsMapAndTheBodePlot) {
  const Result r = Tool(
      "analyze --masses 1,3,5 --pz 100,150 --margins follower_z --figure m.png "
      "--bode reference_z:err_z --frequencies 0.1:10:20 --bode-figure b.png --out m.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("analyze: drew m.png"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("analyze: drew b.png"), std::string::npos) << r.out;
  for (const char* f : {"m.png", "b.png"}) {
    EXPECT_EQ(Slurp(dir_ / f).substr(0, 8), "\x89PNG\r\n\x1a\n") << f;
    EXPECT_NE(Slurp(dir_ / (std::string(f, 1) + ".svg")).find("<svg"), std::string::npos) << f;
  }
}

}  // namespace
