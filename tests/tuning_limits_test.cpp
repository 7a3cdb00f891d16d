// The acceptance limits as constraints of tuning (docs/optimize.md): a gain that breaks one is no
// optimum. Checked on made-up grids rule by rule, and on the realistic physical scenario at 5 kg,
// where the gains above about 930 rpm/N are unstable at hover yet fly the nominal run with a
// smaller peak (the rotors' limits bound the growing mode): the table's optimum is the best gain
// that `analyze` calls stable, which `sweep` and `analyze` confirm from their own files, and at
// 1 kg, where every gain is stable, it is the plain argmin.
#include "tandemtune/optimize/tuning_limits.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>

#include "cli_fixture.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/spectrum.hpp"
#include "tandemtune/optimize/table.hpp"

namespace tandemtune::testing_cli {
namespace {

PointResult Ok(double objective) {
  PointResult p;
  p.status = RunStatus::kOk;
  p.objective = p.error = objective;
  p.metrics.growth = 1.0;
  p.metrics.tail_peak = 0.01;
  return p;
}

TEST(TuningLimits, EachLimitDropsTheGainThatBreaksItAndOnlyThatOne) {
  const Scenario s;
  const std::vector<double> gains = {100, 110, 120, 130, 140};
  std::vector<PointResult> column = {Ok(0.05), Ok(0.01), Ok(0.02), Ok(0.03), Ok(0.04)};
  // Without limits, and with limits nothing breaks: the same argmin.
  EXPECT_EQ(FindGridOptimum(gains, column).gain_grid, 110);
  RowLimits limits;
  limits.base = &s;
  EXPECT_EQ(FindGridOptimum(gains, column, limits).gain_grid, 110);
  // A Monte Carlo sample that does not end ok, under a quantile it leaves finite.
  column[1].samples = 10;
  column[1].samples_ok = 9;
  EXPECT_EQ(ResultBreach(column[1], s), Breach::kSamples);
  EXPECT_EQ(FindGridOptimum(gains, column).gain_grid, 110);
  EXPECT_EQ(FindGridOptimum(gains, column, limits).gain_grid, 120);
  // A growing envelope, judged only above 1 % of max_error.
  column[2].metrics.growth = 1.3;
  EXPECT_EQ(ResultBreach(column[2], s), Breach::kGrowth);
  EXPECT_EQ(FindGridOptimum(gains, column, limits).gain_grid, 130);
  column[2].metrics.tail_peak = 0.0009;
  EXPECT_EQ(ResultBreach(column[2], s), Breach::kNone);
  EXPECT_EQ(FindGridOptimum(gains, column, limits).gain_grid, 120);
  column[2].metrics.tail_peak = 0.01;
  // Unstable at hover: asked of the candidates only, from the best up.
  std::vector<std::size_t> asked;
  limits.unstable_at_hover = [&](std::size_t i) {
    asked.push_back(i);
    return i == 3;
  };
  const GridOptimum g = FindGridOptimum(gains, column, limits);
  EXPECT_EQ(g.gain_grid, 140);
  EXPECT_EQ(g.status, RowStatus::kAtBound);
  EXPECT_EQ(g.lower, 130);  // the bracket is the grid's neighbours, whatever they broke
  EXPECT_EQ(asked, (std::vector<std::size_t>{3, 4}));
  // Every finite gain breaks a limit: infeasible, no optimum; a row without a finite one is not.
  limits.unstable_at_hover = [](std::size_t) { return true; };
  EXPECT_EQ(FindGridOptimum(gains, column, limits).status, RowStatus::kInfeasible);
  EXPECT_FALSE(HasOptimum(RowStatus::kInfeasible));
  EXPECT_STREQ(ToString(RowStatus::kInfeasible), "infeasible");
  for (PointResult& p : column) {
    p.status = RunStatus::kDiverged;
    p.objective = std::numeric_limits<double>::quiet_NaN();
  }
  EXPECT_EQ(FindGridOptimum(gains, column, limits).status, RowStatus::kDiverged);
}

Scenario RealisticPhysical() {
  Scenario s;
  EXPECT_EQ(
      ApplyScenarioYaml(
          Slurp(fs::path(TANDEMTUNE_SOURCE_DIR) / "data/scenarios/realistic_physical.yaml"), &s)
          .message(),
      "");
  return s;
}

// LimitsOfRow's hover check at a point of a row is LinearModes at that grid point, for one gain and
// for two (the block row-major, the last gain innermost).
TEST(TuningLimits, TheRowsHoverCheckIsTheLinearisationAtThatGridPoint) {
  const Scenario base = RealisticPhysical();
  const SweepAxis pz{FindParameter("follower.p_z"), {880, 920, 960, 1000}};
  const SweepAxis dz{FindParameter("follower.d_z"), {0, 40}};
  for (const std::vector<SweepAxis>& gains :
       {std::vector<SweepAxis>{pz}, std::vector<SweepAxis>{pz, dz},
        std::vector<SweepAxis>{dz, pz}}) {
    SweepGrid grid;
    ASSERT_EQ(MakeTableGrid(*FindParameter("payload.mass"), {1.0, 5.0}, gains, &grid).message(),
              "");
    const std::size_t block = grid.size() / 2;
    int unstable = 0;
    for (std::size_t row = 0; row < 2; ++row) {
      const double by = grid.axes()[0].values[row];
      const RowLimits limits = LimitsOfRow(base, grid, by);
      for (std::size_t i = 0; i < block; ++i) {
        const ModeSummary m = LinearModes(grid.ScenarioAt(base, row * block + i), kNeutralRate);
        ASSERT_TRUE(m.trusted);
        EXPECT_EQ(limits.unstable_at_hover(i), !m.stable) << by << " kg, point " << i;
        unstable += !m.stable;
      }
    }
    EXPECT_GT(unstable, 0);  // the check tells the two apart
  }
}

TEST_F(Cli, ATableNeverHandsOverAGainUnstableAtHoverAndIsThePlainArgminWhereAllAreStable) {
  const std::string grid = std::string(" --scenario ") + TANDEMTUNE_SOURCE_DIR +
                           "/data/scenarios/realistic_physical.yaml --masses 1,5 --pz 880:20:1000";
  ASSERT_EQ(Tool("table" + grid + " --samples 1 --out table.csv").code, 0);
  ASSERT_EQ(Tool("sweep" + grid + " --samples 1 --out sweep.csv").code, 0);
  ASSERT_EQ(Tool("analyze" + grid + " --out analyze.csv").code, 0);
  const std::vector<std::string> sweep = Split(Slurp(dir_ / "sweep.csv"), '\n');
  const std::vector<std::string> analyze = Split(Slurp(dir_ / "analyze.csv"), '\n');
  ASSERT_EQ(sweep.size(), analyze.size());
  // Per mass: the plain argmin of the swept error, and the argmin over the stable gains.
  std::map<std::string, std::pair<double, double>> plain, stable;  // mass -> (err, P_Z)
  for (std::size_t k = 1; k < sweep.size(); ++k) {
    const std::vector<std::string> sw = Split(sweep[k], ','), an = Split(analyze[k], ',');
    ASSERT_EQ(sw[0] + sw[1], an[0] + an[1]);
    ASSERT_EQ(sw[3], "ok");
    const std::pair<double, double> point{std::stod(sw[2]), std::stod(sw[1])};
    if (!plain.contains(sw[0]) || point < plain[sw[0]]) plain[sw[0]] = point;
    if (an[2] == "yes" && (!stable.contains(sw[0]) || point < stable[sw[0]])) {
      stable[sw[0]] = point;
    }
  }
  const std::vector<std::string> table = Split(Slurp(dir_ / "table.csv"), '\n');
  ASSERT_EQ(table.size(), 3u);
  const Scenario base = RealisticPhysical();
  for (std::size_t k = 1; k < table.size(); ++k) {
    const std::vector<std::string> row = Split(table[k], ',');
    EXPECT_EQ(std::stod(row[1]), stable[row[0]].second) << row[0] << " kg";
    EXPECT_EQ(std::stod(row[2]), stable[row[0]].first) << row[0] << " kg";
    // The refined gain is stable too.
    Scenario at = base;
    at.payload.mass = std::stod(row[0]);
    at.follower.p_z = std::stod(row[3]);
    EXPECT_FALSE(UnstableAtHover(at)) << row[0] << " kg";
  }
  // It binds at 5 kg (the plain argmin is unstable and flies the smaller peak) and not at 1 kg.
  EXPECT_EQ(plain["1"], stable["1"]);
  EXPECT_GT(plain["5"].second, stable["5"].second);
  EXPECT_LT(plain["5"].first, stable["5"].first);
}

}  // namespace
}  // namespace tandemtune::testing_cli
