// Tables of several gains (docs/optimize.md): the grid over every gain, then one NLopt refinement
// in all of them from the best grid point; checked against a fine scan of the same objective.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "cli_fixture.hpp"
#include "tandemtune/fit/model_json.hpp"
#include "tandemtune/optimize/sweep.hpp"
#include "tandemtune/optimize/table.hpp"

namespace tandemtune::testing_cli {
namespace {

TEST(JointGridOptimum, FindsTheArgminItsBracketsAndWhetherItIsAtAnEnd) {
  SweepAxis p{nullptr, {100, 110, 120, 130}}, d{nullptr, {0, 1, 2}};
  const std::vector<SweepAxis> axes = {p, d};
  std::vector<PointResult> block(12);
  for (std::size_t i = 0; i < 12; ++i) {
    block[i].status = RunStatus::kOk;
    // (p, d) row-major, d innermost: the smallest at p = 120, d = 1.
    const double pv = p.values[i / 3], dv = d.values[i % 3];
    block[i].objective = std::abs(pv - 120) + std::abs(dv - 1) + 0.5;
  }
  JointGridOptimum g = FindJointGridOptimum(axes, block);
  EXPECT_EQ(g.status, RowStatus::kOk);
  EXPECT_EQ(g.gains, (std::vector<double>{120, 1}));
  EXPECT_EQ(g.lower, (std::vector<double>{110, 0}));
  EXPECT_EQ(g.upper, (std::vector<double>{130, 2}));
  EXPECT_EQ(g.err_grid, 0.5);
  block[2].objective = 0.1;  // p = 100, d = 2: both at an end of their ranges
  g = FindJointGridOptimum(axes, block);
  EXPECT_EQ(g.status, RowStatus::kAtBound);
  EXPECT_EQ(g.gains, (std::vector<double>{100, 2}));
  EXPECT_EQ(g.lower, (std::vector<double>{100, 1}));
  EXPECT_EQ(g.upper, (std::vector<double>{110, 2}));
  for (PointResult& r : block) r.objective = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(FindJointGridOptimum(axes, block).status, RowStatus::kDiverged);
  // Without an ok run the row says why: a tipped beam everywhere is tilted, not diverged.
  for (PointResult& r : block) r.status = RunStatus::kTilted;
  EXPECT_EQ(FindJointGridOptimum(axes, block).status, RowStatus::kTilted);
  block[5].status = RunStatus::kDiverged;
  EXPECT_EQ(FindJointGridOptimum(axes, block).status, RowStatus::kDiverged);
}

TEST_F(Cli, ATwoGainTableFindsTheJointOptimumOfAFineScan) {
  // At 5 kg with the effort weighed, P_Z and D_Z have an interior joint optimum.
  const std::string effort = " --set tuning.effort_weight=2e-4";
  const Result table = Tool(
      "table --masses 5 --gain follower.p_z=100:5:130 "
      "--gain follower.d_z=0:0.5:3 --threads 2 --out t.csv" +
      effort);
  ASSERT_EQ(table.code, 0) << table.err;
  EXPECT_NE(table.out.find("table: 1 masses x 7 follower.p_z values x 7 follower.d_z values"),
            std::string::npos)
      << table.out;
  const std::vector<std::string> rows = Split(Slurp(dir_ / "t.csv"), '\n');
  ASSERT_EQ(rows.size(), 2u);
  // The effort weighed: the error in metres at both optima, the objective at the end.
  EXPECT_EQ(rows[0],
            "mass_kg,pz_grid_rpm_per_N,err_grid_m,pz_opt_rpm_per_N,err_opt_m,evals,status,"
            "nlopt_result,follower.d_z_grid_rpm_s_per_N,follower.d_z_opt_rpm_s_per_N,"
            "objective_grid,objective_opt");
  const std::vector<std::string> f = Split(rows[1], ',');
  ASSERT_EQ(f.size(), 12u);
  EXPECT_EQ(f[6], "ok");
  const double pz = std::stod(f[3]), dz = std::stod(f[9]), best = std::stod(f[11]);
  EXPECT_LT(std::stod(f[4]), best);  // the error alone, below the objective that adds the effort
  // The fine scan: P_Z every 0.5 rpm/N, D_Z every 0.1 rpm·s/N around the optimum.
  ASSERT_EQ(Tool("sweep --masses 5 --pz 108:0.5:122 --sweep follower.d_z=0:0.1:2 --threads 2 "
                 "--out fine.csv" +
                 effort)
                .code,
            0);
  double scan = std::numeric_limits<double>::infinity(), scan_pz = 0, scan_dz = 0;
  const std::vector<std::string> fine = Split(Slurp(dir_ / "fine.csv"), '\n');
  for (std::size_t i = 1; i < fine.size(); ++i) {
    const std::vector<std::string> c = Split(fine[i], ',');
    if (c[3] != "ok") continue;
    if (const double v = std::stod(c.back()); v < scan)  // the objective
      scan = v, scan_pz = std::stod(c[1]), scan_dz = std::stod(c[10]);
  }
  // The joint refinement is no worse than the fine scan and finds the same valley.
  EXPECT_LE(best, scan * (1.0 + 1e-9));
  EXPECT_NEAR(pz, scan_pz, 1.5);
  EXPECT_NEAR(dz, scan_dz, 0.3);
  // The grid half of the row is the coarse grid's argmin: P_Z 115, D_Z 0.5.
  EXPECT_EQ(f[1], "115");
  EXPECT_EQ(f[8], "0.5");
}

TEST_F(Cli, BadSeveralGainInputsAreRefusedWithExitTwo) {
  const std::pair<const char*, const char*> cases[] = {
      {"table --masses 5 --gain follower.p_z=100:10:130 --gain follower.p_z=100:20:140 --out x.csv",
       "tandemtune: error: --gain: follower.p_z is given twice\n"},
      {"table --masses 5 --gain follower.p_z=100:10:130 --gain simulation.integrator=rk4,cvode "
       "--out x.csv",
       "tandemtune: error: --gain simulation.integrator: simulation.integrator is a choice, not a "
       "gain to tune\n"},
      {"sweep --masses 5 --gain follower.p_z=100:10:130 --gain follower.d_z=0:1:2 --out x.csv",
       "tandemtune: error: --gain: only table takes several gains (sweep further parameters with "
       "--sweep)\n"},
  };
  ExpectRefused(cases);
  EXPECT_FALSE(fs::exists(dir_ / "x.csv"));
  // fit makes one schedule per gain; validate flies them all and wants each one's grid.
  ASSERT_EQ(Tool("table --masses 1:1:5 --gain follower.p_z=100:20:200 --gain follower.d_z=0,2 "
                 "--out two.csv")
                .code,
            0);
  ASSERT_EQ(Tool("fit --table two.csv --rules 2 --keep-at-bound --out m.json").code, 0);
  const std::string model = Slurp(dir_ / "m.json");
  EXPECT_NE(model.find("\"version\": 3"), std::string::npos);
  EXPECT_NE(model.find("\"key\": \"follower.d_z\""), std::string::npos);
  const std::vector<std::pair<const char*, const char*>> refused = {
      {"validate --model m.json --masses 1,2 --out v.csv",
       "tandemtune: error: --gain: give the grid of follower.d_z to search the per-value optimum "
       "over, as --gain follower.d_z=a:step:b (the table's); the model schedules 2 gains\n"},
      {"validate --model m.json --masses 1,2 --gain follower.d_z=0,2 --gain follower.p_x=1,2 "
       "--out v.csv",
       "tandemtune: error: --gain follower.p_x: the model does not schedule it\n"},
      {"validate --model m.json --masses 1,2 --gain follower.d_z=0,2 --gain follower.d_z=0,1 "
       "--out v.csv",
       "tandemtune: error: --gain follower.d_z: given twice\n"},

      {"fit --table two.csv --keep-at-bound --form analytic --scenario /dev/null --out a.json",
       "tandemtune: error: --form analytic: the law is one of follower.p_z over payload.mass; "
       "two.csv schedules 2 gains over payload.mass\n"},
      {"fit --table two.csv --form lut:0 --out a.json",
       "tandemtune: error: --form: lut:0 has zero parameters; a lookup table needs at least 2 "
       "knots\n"},
      {"fit --table two.csv --form poly:-1 --out a.json",
       "tandemtune: error: --form: poly:-1 has zero parameters; a polynomial has degree N >= 0\n"},
      {"fit --table two.csv --form lut:9 --keep-at-bound --out a.json",
       "tandemtune: error: two.csv: follower.p_z: lut:9 needs at least 9 points (the table has "
       "5)\n"},
  };
  ExpectRefused(refused);
  EXPECT_FALSE(fs::exists(dir_ / "a.json"));
  EXPECT_FALSE(fs::exists(dir_ / "v.csv"));
}

TEST_F(Cli, AScheduleOfTwoGainsValidatesWithEveryGainFlown) {
  ASSERT_EQ(Tool("table --masses 1:1:5 --gain follower.p_z=100:20:200 --gain follower.d_z=0:1:3 "
                 "--out two.csv")
                .code,
            0);
  ASSERT_EQ(Tool("fit --table two.csv --form lut:3 --keep-at-bound --out m.json").code, 0);
  const Result v = Tool(
      "validate --model m.json --masses 1.5,2.5,3.5 --gain follower.d_z=0:1:3 --pz 100:20:200 "
      "--out v.csv");
  ASSERT_EQ(v.code, 0) << v.err;
  EXPECT_NE(v.out.find("acceptance: passed at all 3 masses"), std::string::npos) << v.out;
  ScheduleSet set;
  ASSERT_EQ(SetFromJson(Slurp(dir_ / "m.json"), &set).message(), "");
  ASSERT_EQ(set.gains.size(), 2u);
  const std::vector<std::string> rows = Split(Slurp(dir_ / "v.csv"), '\n');
  ASSERT_EQ(rows.size(), 4u);
  const std::vector<std::string> header = Split(rows[0], ',');
  ASSERT_GE(header.size(), 3u);
  EXPECT_EQ(std::vector<std::string>(header.end() - 3, header.end()),
            (std::vector<std::string>{"follower.d_z_fixed_rpm_s_per_N",
                                      "follower.d_z_schedule_rpm_s_per_N",
                                      "follower.d_z_opt_rpm_s_per_N"}));
  const auto column = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  Workspace w;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const std::vector<std::string> f = Split(rows[i], ',');
    ASSERT_EQ(f.size(), header.size());
    const double mass = std::stod(f[0]);
    // Every gain at its schedule's value; the fixed case keeps D_Z at the scenario's 2 rpm·s/N.
    EXPECT_EQ(std::stod(f[column("pz_schedule_rpm_per_N")]), set.gains[0].Evaluate(mass));
    EXPECT_EQ(std::stod(f[column("follower.d_z_schedule_rpm_s_per_N")]),
              set.gains[1].Evaluate(mass));
    EXPECT_EQ(f[column("follower.d_z_fixed_rpm_s_per_N")], "2");
    // The schedule's error is that of one closed-loop run with both gains set by hand.
    Scenario s;
    s.payload.mass = mass;
    s.follower.p_z = set.gains[0].Evaluate(mass);
    s.follower.d_z = set.gains[1].Evaluate(mass);
    const PointResult by_hand = EvaluatePoint(s, w);
    EXPECT_DOUBLE_EQ(std::stod(f[column("err_schedule_m")]), by_hand.error) << rows[i];
    EXPECT_EQ(f[column("acceptance")], "pass");
  }
}

}  // namespace
}  // namespace tandemtune::testing_cli
