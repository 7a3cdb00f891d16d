// Grids, the sweep engine and the NLopt refinement (docs/optimize.md).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <tuple>
#include <vector>

#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/optimize/grid.hpp"
#include "tandemtune/optimize/refine.hpp"
#include "tandemtune/optimize/sweep.hpp"
#include "tandemtune/optimize/table.hpp"

namespace tandemtune {
namespace {

const ParameterInfo& Param(const char* key) {
  return *FindParameter(key);
}

std::vector<double> Values(const char* key, const char* text) {
  std::vector<double> v;
  EXPECT_EQ(ParseAxisValues(Param(key), text, &v).message(), "") << text;
  return v;
}

TEST(Grid, RangesIncludeTheEndWhenTheStepsFitAndNeverAccumulate) {
  const std::vector<double> masses = Values("payload.mass", "0:0.25:5");
  ASSERT_EQ(masses.size(), 21u);
  EXPECT_EQ(masses.back(), 5.0);
  const std::vector<double> gains = Values("follower.p_z", "40:5:210");
  ASSERT_EQ(gains.size(), 35u);
  const std::vector<double> tenths = Values("payload.mass", "0:0.1:1");
  ASSERT_EQ(tenths.size(), 11u);
  // a + i·step rounded to the range's decimals: the double the decimal text reads as, 0.7 and not
  // 0.7000000000000001 (which is what 7 · 0.1 gives).
  for (std::size_t i = 0; i < tenths.size(); ++i) {
    EXPECT_EQ(tenths[i], std::stod(fmt::format("{}.{}", i / 10, i % 10))) << i;
  }
  EXPECT_NE(7 * 0.1, 0.7);
  EXPECT_EQ(tenths[7], 0.7);
  EXPECT_EQ(Values("payload.mass", "0:0.3:1"), (std::vector<double>{0.0, 0.3, 0.6, 0.9}));
  EXPECT_EQ(Values("payload.mass", "0:1e-1:0.3"), (std::vector<double>{0.0, 0.1, 0.2, 0.3}));
  EXPECT_EQ(Values("follower.p_z", "40:2.5:50"), (std::vector<double>{40, 42.5, 45, 47.5, 50}));
  EXPECT_EQ(Values("payload.mass", "2:1:2"), std::vector<double>{2.0});
  EXPECT_EQ(Values("payload.mass", "5, 1,2.5"), (std::vector<double>{5.0, 1.0, 2.5}));
  EXPECT_EQ(Values("simulation.integrator", "cvode,rk4"), (std::vector<double>{1.0, 0.0}));
}

struct BadAxis {
  const char* key;
  const char* text;
  const char* message;
};
void PrintTo(const BadAxis& b, std::ostream* os) {
  *os << b.message;
}

class GridRejects : public ::testing::TestWithParam<BadAxis> {};

TEST_P(GridRejects, WithOneLineSayingWhatIsWrong) {
  std::vector<double> v;
  EXPECT_EQ(ParseAxisValues(Param(GetParam().key), GetParam().text, &v).message(),
            GetParam().message);
}

INSTANTIATE_TEST_SUITE_P(
    BadInputs, GridRejects,
    ::testing::Values(
        BadAxis{"follower.p_z", "", "empty list of values"},
        BadAxis{"follower.p_z", "40:0:210", "range step must be > 0 (got 0)"},
        BadAxis{"follower.p_z", "40:-5:210", "range step must be > 0 (got -5)"},
        BadAxis{"follower.p_z", "210:5:40", "range end 40 is below its start 210"},
        BadAxis{"follower.p_z", "40:5", "expected a range a:step:b, got '40:5'"},
        BadAxis{"follower.p_z", "40:x:210", "range step: expected a number, got 'x'"},
        BadAxis{"follower.p_z", "40:nan:210", "range step: must be a finite number (got nan)"},
        BadAxis{"follower.p_z", "0:5:20", "must be in (0, 1e9] (got 0)"},
        BadAxis{"payload.mass", "-1:1:2", "must be in [0, 200] (got -1)"},
        BadAxis{"payload.mass", "1,,2", "empty value in the list '1,,2'"},
        BadAxis{"payload.mass", "1,2,1", "value 1 is given twice"},
        BadAxis{"payload.mass", "0:1e-9:1", "range 0:1e-9:1 has more than 100000000 values"},
        BadAxis{"simulation.integrator", "rk4:1:2",
                "takes a list of names (rk4 | cvode | rk4_dense | auto | dp5 | dopri5 | dirk), not "
                "a range"},
        BadAxis{
            "simulation.integrator", "rk4,euler",
            "must be one of rk4 | cvode | rk4_dense | auto | dp5 | dopri5 | dirk (got 'euler')"}));

TEST(Grid, FirstAxisIsOutermost) {
  SweepGrid grid;
  ASSERT_EQ(grid.AddAxis({&Param("payload.mass"), {1.0, 2.0}}).message(), "");
  ASSERT_EQ(grid.AddAxis({&Param("follower.p_z"), {100.0, 150.0, 200.0}}).message(), "");
  EXPECT_EQ(grid.AddAxis({&Param("payload.mass"), {3.0}}).message(), "payload.mass: swept twice");
  ASSERT_EQ(grid.size(), 6u);
  const Scenario base;
  EXPECT_EQ(grid.ScenarioAt(base, 0).payload.mass, 1.0);
  EXPECT_EQ(grid.ScenarioAt(base, 2).follower.p_z, 200.0);
  EXPECT_EQ(grid.ScenarioAt(base, 3).payload.mass, 2.0);
  EXPECT_EQ(grid.ScenarioAt(base, 3).follower.p_z, 100.0);
  std::size_t at[2];
  grid.Coordinates(5, at);
  EXPECT_EQ(at[0], 1u);
  EXPECT_EQ(at[1], 2u);
}

TEST(Grid, ChecksCrossFieldRulesAtEveryPoint) {
  SweepGrid grid;
  ASSERT_EQ(grid.AddAxis({&Param("simulation.horizon"), {15.0, 0.002}}).message(), "");
  EXPECT_EQ(grid.ValidatePoints(Scenario{}).message(),
            "grid point 1: simulation.output_step: must be smaller than simulation.horizon = "
            "0.002 (got 0.004)");
}

bool SameBits(const PointResult& a, const PointResult& b) {
  const Metrics& x = a.metrics;
  const Metrics& y = b.metrics;
  return a.status == b.status && std::memcmp(&x, &y, sizeof(Metrics)) == 0 &&
         a.stats.rhs_evals == b.stats.rhs_evals;
}

SweepGrid SmallGrid() {
  SweepGrid grid;
  EXPECT_EQ(grid.AddAxis({&Param("payload.mass"), {0.0, 2.5, 5.0}}).message(), "");
  EXPECT_EQ(grid.AddAxis({&Param("follower.p_z"), {60.0, 120.0, 180.0}}).message(), "");
  return grid;
}

TEST(Sweep, ResultsAreIdenticalWhateverTheThreadCount) {
  const SweepGrid grid = SmallGrid();
  std::vector<PointResult> one(grid.size()), two(grid.size());
  SweepOptions options;
  options.threads = 1;
  EXPECT_EQ(RunSweep(Scenario{}, grid, one, options).computed, grid.size());
  options.threads = 2;
  EXPECT_EQ(RunSweep(Scenario{}, grid, two, options).computed, grid.size());
  Workspace workspace;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    EXPECT_TRUE(SameBits(one[i], two[i])) << i;
    // ... and equal to a lone run of the same scenario.
    EXPECT_TRUE(SameBits(one[i], EvaluatePoint(grid.ScenarioAt(Scenario{}, i), workspace))) << i;
  }
}

// A chunk's Monte Carlo samples run sample by sample across its points (their lanes share the
// held noise): each point is its lone evaluation's, batched or not, with points of different
// sample counts and one without samples in the chunk.
TEST(Sweep, MonteCarloPointsRunTogetherAreEachTheirLoneEvaluation) {
  std::vector<Scenario> scenarios;
  std::vector<int> counts;
  for (auto [mass, pz, samples] : {std::tuple{3.0, 100.0, 4},
                                   {1.0, 140.0, 2},
                                   {4.0, 120.0, 0},
                                   {2.0, 160.0, 5},
                                   {0.5, 90.0, 3}}) {
    Scenario s;
    s.payload.mass = mass;
    s.follower.p_z = pz;
    s.simulation.horizon = 3.0;
    if (samples > 0) {
      for (auto [key, value] : {std::pair{"uncertainty.thrust_constant", "0.05"},
                                {"disturbance.force_sensor.noise", "0.2"},
                                {"disturbance.wind.turbulence", "0.5"},
                                {"tuning.objective", "quantile"}}) {
        EXPECT_EQ(ApplyOverride(key, value, &s).message(), "") << key;
      }
      s.monte_carlo.samples = samples;
    }
    scenarios.push_back(s);
    counts.push_back(samples);
  }
  const auto same = [](const PointResult& a, const PointResult& b) {
    const auto bits = [](double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; };
    return SameBits(a, b) && bits(a.objective, b.objective) && bits(a.error, b.error) &&
           a.samples == b.samples && a.samples_ok == b.samples_ok &&
           bits(a.sample_mean, b.sample_mean) && bits(a.sample_median, b.sample_median) &&
           bits(a.sample_p95, b.sample_p95) && bits(a.sample_worst, b.sample_worst) &&
           a.first_failed_sample == b.first_failed_sample;
  };
  std::vector<PointResult> batched(scenarios.size()), scalar(scenarios.size());
  SweepOptions options;
  EXPECT_EQ(RunScenarios(scenarios, batched, options).computed, scenarios.size());
  options.batch = false;
  EXPECT_EQ(RunScenarios(scenarios, scalar, options).computed, scenarios.size());
  Workspace workspace;
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    EXPECT_EQ(batched[i].samples, counts[i]) << i;
    EXPECT_TRUE(same(batched[i], scalar[i])) << i;
    EXPECT_TRUE(same(batched[i], EvaluatePoint(scenarios[i], workspace))) << i;
  }
}

// A chunk of more samples than it runs interleaved (4,096) runs each point's alone: the same bits.
TEST(Sweep, AChunkOfManySamplesRunsEachPointsAloneInTheSameBits) {
  std::vector<Scenario> scenarios;
  for (double pz : {100.0, 140.0}) {
    Scenario s;
    s.payload.mass = 2.0;
    s.follower.p_z = pz;
    s.simulation.horizon = 0.1;
    EXPECT_EQ(ApplyOverride("disturbance.force_sensor.noise", "0.2", &s).message(), "");
    s.monte_carlo.samples = 2100;
    scenarios.push_back(s);
  }
  std::vector<PointResult> results(scenarios.size());
  EXPECT_EQ(RunScenarios(scenarios, results, SweepOptions{}).computed, scenarios.size());
  Workspace workspace;
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    const PointResult alone = EvaluatePoint(scenarios[i], workspace);
    EXPECT_EQ(results[i].samples, 2100) << i;
    EXPECT_TRUE(SameBits(results[i], alone)) << i;
    EXPECT_EQ(std::memcmp(&results[i].sample_p95, &alone.sample_p95, sizeof(double)), 0) << i;
  }
}

TEST(Sweep, SkipsKnownPointsAndStopsWhenCancelled) {
  const SweepGrid grid = SmallGrid();
  std::vector<PointResult> results(grid.size());
  std::vector<std::uint8_t> skip(grid.size(), 0);
  skip[0] = skip[4] = 1;
  std::vector<std::size_t> seen;
  SweepOptions options;
  options.skip = skip;
  options.on_point = [&](std::size_t i, const PointResult&) { seen.push_back(i); };
  const SweepSummary summary = RunSweep(Scenario{}, grid, results, options);
  EXPECT_EQ(summary.computed, 7u);
  EXPECT_EQ(summary.skipped, 2u);
  EXPECT_EQ(seen.size(), 7u);
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 4u), 0);
  std::atomic<bool> cancel{true};
  options.stop = tandemtune::StopToken(&cancel);
  options.skip = {};
  const SweepSummary none = RunSweep(Scenario{}, grid, results, options);
  EXPECT_EQ(none.computed, 0u);
  EXPECT_TRUE(none.cancelled);
}

// Library entry points check their arguments: a misspelt key, inverted or non-finite
// bounds, a choice parameter or bad options come back as an error, and nothing runs.
TEST(Refine, MinimizeRefusesBadArgumentsWithAMessageNotACrash) {
  Workspace workspace;
  const Scenario s;
  const auto refused = [&](RefineBound b, RefineOptions o = {}) {
    const RefineResult r = Minimize(s, std::span(&b, 1), o, workspace);
    EXPECT_EQ(r.evals, 0);
    return r.status.message();
  };
  EXPECT_EQ(refused({FindParameter("follower.pz"), 110, 120, 115, 0}),
            "bounds[0]: no parameter (a misspelt key?)");
  EXPECT_EQ(refused({FindParameter("follower.p_z"), 120, 110, 115, 0}),
            "bounds[0]: lower 120 is above upper 110");
  EXPECT_EQ(refused({FindParameter("follower.p_z"), 110, std::nan(""), 115, 0}),
            "bounds[0]: bounds, start and step must be finite numbers");
  EXPECT_EQ(refused({FindParameter("follower.p_z"), -10, 120, 115, 0}),
            "bounds[0]: lower: follower.p_z: must be in (0, 1e9] (got -10)");
  EXPECT_EQ(refused({FindParameter("simulation.integrator"), 0, 1, 0, 0}),
            "bounds[0]: simulation.integrator is a choice, not a number");
  RefineOptions bad;
  bad.max_evals = 0;
  EXPECT_EQ(Spellings{}.Spell(refused({FindParameter("follower.p_z"), 110, 120, 115, 0}, bad)),
            "options: max_evals: must be >= 1 (got 0)");
  Scenario invalid;
  invalid.simulation.horizon = 0.001;
  const RefineBound b{FindParameter("follower.p_z"), 110, 120, 115, 0};
  EXPECT_EQ(Minimize(invalid, std::span(&b, 1), RefineOptions{}, workspace).status.message(),
            "scenario: simulation.output_step: must be smaller than simulation.horizon = 0.001 "
            "(got 0.004)");
  EXPECT_EQ(Minimize(s, std::span(&b, 1), RefineOptions{}, workspace).status.message(), "");
}

TEST(Table, GridArgminTakesTheLowerGainOnTiesAndIgnoresNonNumbers) {
  const double nan = std::nan("");
  EXPECT_EQ(GridArgmin(std::vector<double>{3, 1, 1, 2}), 1u);
  EXPECT_EQ(GridArgmin(std::vector<double>{nan, 2, nan, 1}), 3u);
  EXPECT_EQ(GridArgmin(std::vector<double>{nan, nan}), 2u);
}

// The default table (docs/optimize.md's grid), computed once for the tests below.
struct DefaultTable {
  SweepGrid grid;
  std::vector<PointResult> sweep;
  std::vector<TableRow> rows;
  DefaultTable() {
    std::vector<double> m, g;
    EXPECT_EQ(ParseAxisValues(Param("payload.mass"), "0:0.25:5", &m).message(), "");
    EXPECT_EQ(ParseAxisValues(Param("follower.p_z"), "40:5:210", &g).message(), "");
    EXPECT_EQ(MakeTableGrid(m, g, &grid).message(), "");
    sweep.resize(grid.size());
    SweepOptions so;
    so.threads = 2;
    RunSweep(Scenario{}, grid, sweep, so);
    rows.resize(m.size());
    TableOptions to;
    to.threads = 2;
    EXPECT_TRUE(RefineTable(Scenario{}, grid, sweep, rows, to));
  }
  static const DefaultTable& Get() {
    static const DefaultTable table;
    return table;
  }
};

TEST(Table, RefinedOptimumLiesInItsBracketAndIsNeverWorseThanTheGrid) {
  const DefaultTable& t = DefaultTable::Get();
  const std::vector<double>& gains = t.grid.axes()[1].values;
  for (const TableRow& r : t.rows) {
    ASSERT_TRUE(r.status == RowStatus::kOk || r.status == RowStatus::kAtBound) << r.by;
    const auto at = std::find(gains.begin(), gains.end(), r.gain_grid) - gains.begin();
    const double lo = gains[at == 0 ? 0 : at - 1];
    const double hi = gains[std::min<std::size_t>(at + 1, gains.size() - 1)];
    EXPECT_GE(r.gain_opt, lo) << r.by;
    EXPECT_LE(r.gain_opt, hi) << r.by;
    EXPECT_LE(r.err_opt, r.err_grid) << r.by;
    EXPECT_GT(r.evals, 0);
    // The grid value is the sweep's own minimum over the column.
    const auto row = static_cast<std::size_t>(&r - t.rows.data());
    double column_min = INFINITY;
    for (std::size_t j = 0; j < gains.size(); ++j) {
      column_min = std::min(column_min, t.sweep[row * gains.size() + j].objective);
    }
    EXPECT_EQ(r.err_grid, column_min);
  }
}

TEST(Table, MasslessBeamOptimumIsAtTheTopOfTheRange) {
  const TableRow& r = DefaultTable::Get().rows.front();
  EXPECT_EQ(r.by, 0.0);
  EXPECT_EQ(r.status, RowStatus::kAtBound);  // P* ≈ 213 > 210 (docs/optimize.md)
  EXPECT_EQ(r.gain_grid, 210.0);
  EXPECT_LE(r.gain_opt, 210.0);
}

TEST(Table, OptimalGainFallsWithMassAndSitsNearTheMatchedAccelerationGain) {
  const DefaultTable& t = DefaultTable::Get();
  const Scenario s;
  double previous = INFINITY;
  for (const TableRow& r : t.rows) {
    if (r.by < 0.25) continue;
    EXPECT_EQ(r.status, RowStatus::kOk) << r.by;
    EXPECT_LE(r.gain_opt, previous) << r.by;
    previous = r.gain_opt;
    // docs/model.md §5: P* = 1/(4 √(kF g m)), m = mQ + mP/2 [rpm/N].
    const double m = s.vehicle.mass + 0.5 * r.by;
    const double p_star = 1.0 / (4.0 * std::sqrt(s.vehicle.thrust_constant * s.gravity * m));
    EXPECT_NEAR(r.gain_opt / p_star, 1.0, 0.03) << r.by;
  }
}

TEST(Refine, SeveralGainsAtOnceWithinUserBoundsNeverWorseThanTheStart) {
  const TableRow& five = DefaultTable::Get().rows.back();
  Scenario s;
  s.payload.mass = 5.0;
  const RefineBound bounds[] = {{&Param("follower.p_z"), 100.0, 130.0, five.gain_opt, 5.0},
                                {&Param("follower.d_z"), 0.5, 4.0, 2.0, 0.5}};
  RefineOptions options;
  options.max_evals = 150;
  Workspace workspace;
  const RefineResult r = Minimize(s, bounds, options, workspace);
  ASSERT_EQ(r.x.size(), 2u);
  EXPECT_GE(r.x[0], 100.0);
  EXPECT_LE(r.x[0], 130.0);
  EXPECT_GE(r.x[1], 0.5);
  EXPECT_LE(r.x[1], 4.0);
  EXPECT_LE(r.value, five.err_opt);  // the start is the 1-D optimum at D_Z = 2
  EXPECT_LE(r.evals, 150);
  // The reported value is the metric at the reported point.
  s.follower.p_z = r.x[0];
  s.follower.d_z = r.x[1];
  EXPECT_EQ(EvaluatePoint(s, workspace).objective, r.value);
}

TEST(Refine, RunsThatDivergeCountAsWorseThanAnyFiniteOne) {
  // The follower's horizontal loop rolls over at high P_x; the first simplex step from 1 lands on
  // the diverging upper bound 5, and the search must turn back towards finite runs.
  Scenario s;
  Workspace workspace;
  s.follower.p_x = 5.0;
  ASSERT_EQ(EvaluatePoint(s, workspace).status, RunStatus::kDiverged);
  s.follower.p_x = 0.1;
  const double start = EvaluatePoint(s, workspace).objective;
  ASSERT_TRUE(std::isfinite(start));
  const RefineBound bound{&Param("follower.p_x"), 0.05, 5.0, 0.1, 4.9};
  const RefineResult r = Minimize(s, std::span(&bound, 1), RefineOptions{}, workspace);
  ASSERT_TRUE(std::isfinite(r.value));
  EXPECT_LT(r.value, start);
  s.follower.p_x = r.x[0];
  EXPECT_EQ(EvaluatePoint(s, workspace).status, RunStatus::kOk);
}

}  // namespace
}  // namespace tandemtune
