// Monte Carlo from the command line (docs/robust.md): the same seed gives the same bytes on any
// thread count, another seed other bytes; the table optimises the robust objective; bad Monte
// Carlo inputs are refused; checkpoint records keep the samples' summary.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "cli_fixture.hpp"
#include "tandemtune/engine/records.hpp"

namespace tandemtune::testing_cli {
namespace {

const char* kUncertain =
    " --masses 1,3 --pz 100:50:200 --set uncertainty.thrust_constant=0.05"
    " --set uncertainty.inertia=0.1 --set disturbance.mass_estimate=0.1";

TEST_F(Cli, AMonteCarloSweepIsTheSameBytesOnAnyThreadCountAndSeedDependent) {
  const std::string sweep =
      std::string("sweep --samples 6 --seed 3") + kUncertain + " --set tuning.objective=cvar";
  ASSERT_EQ(Tool(sweep + " --threads 1 --out one.csv").code, 0);
  ASSERT_EQ(Tool(sweep + " --threads 2 --out two.csv").code, 0);
  const std::string one = Slurp(dir_ / "one.csv");
  EXPECT_EQ(one, Slurp(dir_ / "two.csv"));
  const std::vector<std::string> rows = Split(one, '\n');
  ASSERT_EQ(rows.size(), 7u);  // header and 2 x 3 points
  EXPECT_EQ(rows[0],
            "mass_kg,pz_rpm_per_N,err_m,status,peak_abs_m,max_m,min_m,rms_m,iae_m_s,final_m,"
            "samples,samples_ok,err_mean_m,err_median_m,err_p95_m,err_worst_m");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const std::vector<std::string> f = Split(rows[i], ',');
    ASSERT_EQ(f.size(), 16u);
    EXPECT_EQ(f[10], "6");
    // cvar at 0.9 of 6 samples is the worst one; the nominal peak is another column.
    EXPECT_EQ(f[2], f[15]);
    EXPECT_NE(f[2], f[4]);
  }
  ASSERT_EQ(Tool(std::string("sweep --samples 6 --seed 4") + kUncertain +
                 " --set tuning.objective=cvar --out other.csv")
                .code,
            0);
  EXPECT_NE(Slurp(dir_ / "other.csv"), one);
}

TEST_F(Cli, HeldNoiseAndWindAreTheSameBytesOnAnyThreadCountAndAcrossSeedsDiffer) {
  const std::string sweep =
      "sweep --samples 4 --masses 1,3 --pz 100:50:200"
      " --set disturbance.force_sensor.noise=0.2 --set disturbance.force_sensor.bandwidth=50"
      " --set disturbance.imu.accel_noise=0.05 --set disturbance.leader_position_noise=0.01"
      " --set disturbance.wind.turbulence=0.5 --set disturbance.wind.mean.x=2"
      " --set disturbance.wind.drag=0.2 --set tuning.objective=mean";
  ASSERT_EQ(Tool(sweep + " --seed 3 --threads 1 --out one.csv").code, 0);
  ASSERT_EQ(Tool(sweep + " --seed 3 --threads 2 --out two.csv").code, 0);
  const std::string one = Slurp(dir_ / "one.csv");
  EXPECT_EQ(one, Slurp(dir_ / "two.csv"));
  const std::vector<std::string> rows = Split(one, '\n');
  ASSERT_EQ(rows.size(), 7u);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const std::vector<std::string> f = Split(rows[i], ',');
    ASSERT_EQ(f.size(), 16u);
    EXPECT_EQ(f[11], "4");  // every sample ok
    EXPECT_NE(f[2], f[4]);  // the samples' mean is not the quiet nominal run
  }
  ASSERT_EQ(Tool(sweep + " --seed 4 --out other.csv").code, 0);
  EXPECT_NE(Slurp(dir_ / "other.csv"), one);
}

TEST_F(Cli, TheTableOptimisesTheRobustObjective) {
  const std::string table = std::string("table --samples 8") + kUncertain;
  ASSERT_EQ(Tool(table + " --out nominal.csv").code, 0);
  ASSERT_EQ(Tool(table + " --set tuning.objective=worst --out worst.csv").code, 0);
  const std::vector<std::string> nominal = Split(Slurp(dir_ / "nominal.csv"), '\n');
  const std::vector<std::string> worst = Split(Slurp(dir_ / "worst.csv"), '\n');
  ASSERT_EQ(nominal.size(), 3u);
  ASSERT_EQ(worst.size(), 3u);
  for (std::size_t i = 1; i < 3; ++i) {
    const std::vector<std::string> n = Split(nominal[i], ','), w = Split(worst[i], ',');
    // The worst sample's error at its own optimum exceeds the nominal model's at its optimum.
    EXPECT_GT(std::stod(w[4]), std::stod(n[4])) << worst[i];
    EXPECT_NE(w[3], n[3]) << "the robust optimum is another gain";
  }
  // A 2-thread run gives the same table.
  ASSERT_EQ(Tool(table + " --set tuning.objective=worst --threads 2 --out worst2.csv").code, 0);
  EXPECT_EQ(Slurp(dir_ / "worst2.csv"), Slurp(dir_ / "worst.csv"));
}

// validate (here inside run) reports each case's samples: median ≤ 95th percentile ≤ worst, for
// the fixed gain, the schedule and the per-mass optimum.
TEST_F(Cli, ValidateReportsTheSamplesSpreadForEveryCase) {
  const Result r = Tool(
      "run --masses 1:1:5 --pz 100:20:200 --validate-masses 2,4 --rules 2 --samples 5 "
      "--set uncertainty.inertia=0.2 --set uncertainty.rotor_time_constant=0.2 --out r");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<std::string> rows = Split(Slurp(dir_ / "r" / "validate.csv"), '\n');
  ASSERT_EQ(rows.size(), 3u);
  const std::vector<std::string> head = Split(rows[0], ',');
  ASSERT_EQ(head.size(), 23u);  // the acceptance's six after the samples'
  EXPECT_EQ(head[8], "err_fixed_median_m");
  EXPECT_EQ(head[12], "err_schedule_p95_m");
  EXPECT_EQ(head[16], "err_opt_worst_m");
  EXPECT_EQ(head[21], "acceptance");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const std::vector<std::string> f = Split(rows[i], ',');
    ASSERT_GE(f.size(), 22u) << rows[i];  // an empty reason (a pass) ends the line
    for (std::size_t c = 8; c < 17; c += 3) {
      EXPECT_LE(std::stod(f[c]), std::stod(f[c + 1])) << head[c];
      EXPECT_LE(std::stod(f[c + 1]), std::stod(f[c + 2])) << head[c + 1];
    }
  }
  EXPECT_NE(r.out.find("at 4 kg over 5 samples, 95th percentile: fixed "), std::string::npos)
      << r.out;
  // The fan chart's data: at 5 kg with the schedule, the nominal column is the schedule's time
  // series (one run through the CSV writer, one through an observer), and the bands are ordered.
  const std::vector<std::string> fan = Split(Slurp(dir_ / "r" / "robust_fan.csv"), '\n');
  const std::vector<std::string> series =
      Split(Slurp(dir_ / "r" / "timeseries_5kg_schedule.csv"), '\n');
  ASSERT_EQ(fan[0],
            "t_s,err_z_nominal_m,err_z_p05_m,err_z_p25_m,err_z_p50_m,err_z_p75_m,err_z_p95_m");
  ASSERT_EQ(fan.size(), series.size());
  const std::vector<std::string> columns = Split(series[0], ',');
  const auto err = static_cast<std::size_t>(std::find(columns.begin(), columns.end(), "err_z_m") -
                                            columns.begin());
  ASSERT_LT(err, columns.size());
  for (std::size_t i = 1; i < fan.size(); i += 50) {
    const std::vector<std::string> f = Split(fan[i], ',');
    ASSERT_EQ(f.size(), 7u);
    EXPECT_NEAR(std::stod(f[1]), std::stod(Split(series[i], ',')[err]), 1e-12) << i;
    for (std::size_t c = 2; c < 6; ++c) EXPECT_LE(std::stod(f[c]), std::stod(f[c + 1])) << i;
  }
  // The report's robustness section names the samples and the spreads.
  const std::string report = Slurp(dir_ / "r" / "report.md");
  EXPECT_NE(report.find("## Robustness\n\nEvery point ran the nominal model and 5 Monte Carlo "
                        "samples of the truth (seed 1; docs/robust.md), differing in "
                        "`uncertainty.inertia`, `uncertainty.rotor_time_constant`."),
            std::string::npos);
  EXPECT_NE(report.find("| 4 | "), std::string::npos);
}

// The shipped realistic scenario loads as it is, and simulate names why a sample failed: in the
// physical coupling a thrust and mass error the far-end law cannot hold tilts the beam beyond the
// acceptance's 15°, which ends the sample.
TEST_F(Cli, TheRealisticScenarioRunsAndSimulateSaysWhyASampleFailed) {
  const std::string realistic =
      std::string(" --scenario ") + TANDEMTUNE_SOURCE_DIR + "/data/scenarios/realistic.yaml";
  const Result paper = Tool("simulate" + realistic + " --samples 3 --out paper.csv");
  ASSERT_EQ(paper.code, 0) << paper.err;
  EXPECT_NE(paper.out.find("integrator rk4 (step 0.004 s)"), std::string::npos) << paper.out;
  EXPECT_NE(paper.out.find("monte carlo     3 samples, 3 ok;"), std::string::npos) << paper.out;
  const Result physical = Tool("simulate" + realistic +
                               " --set simulation.coupling=physical --set follower.law=far_end"
                               " --mass 2.5 --pz 144.5 --samples 5 --out physical.csv");
  ASSERT_EQ(physical.code, 0) << physical.err;
  EXPECT_NE(physical.out.find("monte carlo     5 samples, 3 ok;"), std::string::npos)
      << physical.out;
  EXPECT_NE(
      physical.out.find("first failed    sample 0: the beam's tilt exceeded acceptance.max_tilt\n"),
      std::string::npos)
      << physical.out;
}

// The shipped realistic physical scenario (the integral law, K_z = 50 and the pre-flight routine)
// carries the beam at 2.5 kg: 10 of 10 samples ok, the worst under 3 cm; the same world without
// the routine errs several times more.
TEST_F(Cli, TheRealisticPhysicalScenarioCarriesTheBeamAndTheRoutineIsWhy) {
  const std::string scenario = std::string(" --scenario ") + TANDEMTUNE_SOURCE_DIR +
                               "/data/scenarios/realistic_physical.yaml --mass 2.5 --pz 140"
                               " --samples 10";
  const auto worst = [](const std::string& out) {
    const std::size_t at = out.find("worst ");
    return at == std::string::npos ? -1.0 : std::stod(out.substr(at + 6));
  };
  const Result with = Tool("simulate" + scenario + " --out with.csv");
  ASSERT_EQ(with.code, 0) << with.err;
  EXPECT_NE(with.out.find("monte carlo     10 samples, 10 ok;"), std::string::npos) << with.out;
  EXPECT_GT(worst(with.out), 0.0);
  EXPECT_LT(worst(with.out), 0.03);
  const Result without = Tool("simulate" + scenario + " --set preflight.hover=0 --out without.csv");
  ASSERT_EQ(without.code, 0) << without.err;
  EXPECT_GT(worst(without.out), 2.0 * worst(with.out)) << without.out;
}

// Rotor bounds: the mixer saturates the commands, so the lagged speeds stay inside them; bounds
// that are never reached change nothing.
// report.md's "What to fly": the schedule against the gain tuned on the nominal world and the
// article's law, both flown in the run's world. Each number is checked against its own command:
// the nominal tuning is `table` without the model error and noise, its error in the world is
// `sweep` at that gain with the samples; on the paper coupling with the force law the article's
// law is this run's law, so its columns equal the nominal tuning's.
TEST_F(Cli, TheReportSaysWhatToFlyAgainstTheNominalTuningAndTheArticlesLaw) {
  const std::string world =
      " --set uncertainty.thrust_constant=0.05 --set disturbance.force_sensor.noise=0.1"
      " --set tuning.objective=quantile --set tuning.objective_level=0.95 --samples 5 --threads 2";
  const Result run = Tool(
      "run --masses 1:1:5 --pz 100:40:220 --validate-masses 1.5,2.5,3.5 "
      "--rules 2 --keep-at-bound --out r" +
      world);
  ASSERT_TRUE(run.code == 0 || run.code == 4) << run.err;
  const std::string report = Slurp(dir_ / "r" / "report.md");
  const std::size_t at =
      report.find("## What to fly\n\n- **The law**: `force` on the paper coupling");
  ASSERT_NE(at, std::string::npos) << report.substr(0, 1500);
  const std::size_t table = report.find("| 1.5 |", at);
  ASSERT_NE(table, std::string::npos);
  const std::vector<std::string> lines = Split(report.substr(table), '\n');
  ASSERT_GE(lines.size(), 3u);
  const auto cells = [](const std::string& line) {
    std::vector<std::string> out;
    for (const std::string& c : Split(line, '|')) {
      const std::size_t a = c.find_first_not_of(' '), b = c.find_last_not_of(' ');
      if (a != std::string::npos) out.push_back(c.substr(a, b - a + 1));
    }
    return out;
  };
  for (std::size_t i : {std::size_t{0}, std::size_t{2}}) {  // the lightest and the heaviest
    const std::vector<std::string> c = cells(lines[i]);
    ASSERT_EQ(c.size(), 8u) << lines[i];
    const std::string mass = c[0];
    ASSERT_EQ(Tool("table --masses " + mass + " --pz 100:40:220 --out n.csv").code, 0);
    const std::vector<std::string> f = Split(Split(Slurp(dir_ / "n.csv"), '\n')[1], ',');
    EXPECT_EQ(c[4], fmt::format("{:.2f}", std::stod(f[3]))) << lines[i];
    ASSERT_EQ(Tool("sweep --masses " + mass + " --pz " + f[3] + " --out s.csv" + world).code, 0);
    const std::vector<std::string> g = Split(Split(Slurp(dir_ / "s.csv"), '\n')[1], ',');
    EXPECT_EQ(c[5], fmt::format("{:.2f}", 100 * std::stod(g[2]))) << lines[i];
    EXPECT_EQ(c[6], c[4]);  // the article's law is this run's
    EXPECT_EQ(c[7], c[5]);
  }
}

TEST_F(Cli, SaturationHoldsTheRotorSpeedsInBounds) {
  const Result r =
      Tool("simulate --set vehicle.rotor_min=7700 --set vehicle.rotor_max=8000 --out sat.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("integrator rk4 (step 0.004 s)"), std::string::npos) << r.out;
  const std::vector<std::string> rows = Split(Slurp(dir_ / "sat.csv"), '\n');
  const std::vector<std::string> head = Split(rows[0], ',');
  double low = 1e9, high = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const std::vector<std::string> f = Split(rows[i], ',');
    for (std::size_t c = 0; c < head.size(); ++c) {
      if (head[c].find("rotor") == std::string::npos) continue;
      low = std::min(low, std::stod(f[c]));
      high = std::max(high, std::stod(f[c]));
    }
  }
  EXPECT_LE(high, 8000.0 + 1e-6);
  EXPECT_GE(low, 7700.0 - 1e-6);
  EXPECT_GT(high, 7999.0);  // the bound is reached: the climb asks for more
  const Result free = Tool("simulate --integrator rk4 --out free.csv");
  const Result wide = Tool("simulate --set vehicle.rotor_max=1e6 --out wide.csv");
  ASSERT_EQ(free.code, 0);
  ASSERT_EQ(wide.code, 0);
  EXPECT_EQ(Slurp(dir_ / "free.csv"), Slurp(dir_ / "wide.csv"));
  EXPECT_NE(Slurp(dir_ / "free.csv"), Slurp(dir_ / "sat.csv"));
}

// simulate prints the nominal run and the samples' summary; its time series is the nominal run's.
TEST_F(Cli, SimulateSummarisesTheSamplesBesideTheNominalRun) {
  const Result mc = Tool(
      "simulate --mass 3 --samples 6 --set uncertainty.thrust_constant=0.05 "
      "--set tuning.objective=cvar --out mc.csv");
  const Result nominal = Tool("simulate --mass 3 --out nominal.csv");
  ASSERT_EQ(mc.code, 0) << mc.err;
  ASSERT_EQ(nominal.code, 0) << nominal.err;
  EXPECT_EQ(Slurp(dir_ / "mc.csv"), Slurp(dir_ / "nominal.csv"));
  const std::size_t at = mc.out.find("monte carlo     6 samples, 6 ok; peak |Err_z| [m]: median ");
  ASSERT_NE(at, std::string::npos) << mc.out;
  // cvar at 0.9 of 6 samples is the worst one.
  const std::string line = mc.out.substr(at, mc.out.find('\n', at) - at);
  const std::string worst = line.substr(line.find("worst ") + 6, 11);
  EXPECT_NE(line.find("objective cvar " + worst), std::string::npos) << line;
  EXPECT_EQ(nominal.out.find("monte carlo"), std::string::npos);
}

// The effort term: the follower's RMS rotor-speed rate, as the time series shows it, weighted into
// the objective; with it a damping gain that otherwise wins without limit has an interior optimum.
TEST_F(Cli, TheEffortTermIsTheRotorRateAndStopsAGainWinningWithoutLimit) {
  ASSERT_EQ(Tool("sweep --masses 5 --pz 200 --set tuning.effort_weight=2e-4 --out e.csv").code, 0);
  ASSERT_EQ(Tool("simulate --mass 5 --pz 200 --out series.csv").code, 0);
  const std::vector<std::string> sweep = Split(Slurp(dir_ / "e.csv"), '\n');
  const std::vector<std::string> head = Split(sweep[0], ',');
  // The error in metres and the objective (J + w E) in columns of their own: the err column held
  // the objective, and no column the error.
  ASSERT_EQ(head[head.size() - 2], "effort_rpm_per_s");
  ASSERT_EQ(head.back(), "objective");
  const std::vector<std::string> row = Split(sweep[1], ',');
  const double effort = std::stod(row[row.size() - 2]), peak = std::stod(row[4]),
               err = std::stod(row[2]), objective = std::stod(row.back());
  EXPECT_EQ(err, peak);
  EXPECT_DOUBLE_EQ(objective, peak + 2e-4 * effort);
  // The same from the time series: the four follower rotors between consecutive samples.
  const std::vector<std::string> series = Split(Slurp(dir_ / "series.csv"), '\n');
  const std::vector<std::string> columns = Split(series[0], ',');
  std::vector<std::size_t> rotors;
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (columns[c].starts_with("follower_rotor")) rotors.push_back(c);
  }
  ASSERT_EQ(rotors.size(), 4u);
  double sum = 0.0;
  std::size_t count = 0;
  std::vector<std::string> previous = Split(series[1], ',');
  for (std::size_t k = 2; k < series.size(); ++k) {
    const std::vector<std::string> f = Split(series[k], ',');
    for (std::size_t c : rotors) {
      const double rate = (std::stod(f[c]) - std::stod(previous[c])) / 0.004;
      sum += rate * rate;
    }
    ++count;
    previous = f;
  }
  EXPECT_NEAR(effort, std::sqrt(sum / (4.0 * count)), 1e-9 * effort);
  // D_Z at 5 kg: without the term the optimum runs to the end of the range, with it it does not.
  const std::string table = "table --masses 5 --gain follower.d_z=0:0.5:10";
  ASSERT_EQ(Tool(table + " --out free.csv").code, 0);
  ASSERT_EQ(Tool(table + " --set tuning.effort_weight=2e-4 --out costly.csv").code, 0);
  const std::vector<std::string> free = Split(Split(Slurp(dir_ / "free.csv"), '\n')[1], ',');
  const std::vector<std::string> costly = Split(Split(Slurp(dir_ / "costly.csv"), '\n')[1], ',');
  EXPECT_EQ(free[6], "at_bound");
  EXPECT_EQ(free[3], "10");
  EXPECT_EQ(costly[6], "ok");
  EXPECT_LT(std::stod(costly[3]), 8.0);
}

TEST_F(Cli, BadMonteCarloInputsAreRefusedWithExitTwoAndNothingWritten) {
  const std::pair<const char*, const char*> cases[] = {
      {"sweep --samples 0 --out x.csv",
       "tandemtune: error: --samples: must be in [1, 100000] (got 0)\n"},
      {"sweep --seed -1 --out x.csv",
       "tandemtune: error: --seed: must be in [0, 2147483647] (got -1)\n"},
      {"sweep --set disturbance.force_sensor.noise=-0.1 --out x.csv",
       "tandemtune: error: --set disturbance.force_sensor.noise: must be in [0, 100] (got -0.1)\n"},
      {"table --set disturbance.wind.turbulence=1 --out x.csv",
       "tandemtune: error: scenario: disturbance.wind.drag: a wind acts only through a drag "
       "coefficient; set it > 0 (got 0)\n"},
      {"sweep --set disturbance.imu.accel_noise=0.1 --set simulation.integrator=rk4_dense "
       "--out x.csv",
       "tandemtune: error: scenario: simulation.integrator: rk4_dense cannot integrate noise held "
       "over each output sample (the disturbance block's noise or turbulence); use rk4 or auto\n"},
      {"table --set tuning.objective_level=1 --out x.csv",
       "tandemtune: error: --set tuning.objective_level: must be in (0, 1) (got 1)\n"},
      {"run --set uncertainty.thrust_constant=-0.05 --out x",
       "tandemtune: error: --set uncertainty.thrust_constant: must be in [0, 0.25] (got -0.05)\n"},
      {"simulate --set vehicle.rotor_max=7000 --out x.csv",
       "tandemtune: error: scenario: vehicle.rotor_max: the hover speed 7830.2 rpm at "
       "payload.mass = 5 kg must lie inside [vehicle.rotor_min, vehicle.rotor_max] = [0, 7000]\n"},
      {"simulate --set vehicle.rotor_min=9500 --set vehicle.rotor_max=9000 --out x.csv",
       "tandemtune: error: scenario: vehicle.rotor_min: must be below vehicle.rotor_max = 9000 "
       "(got 9500)\n"},
      {"sweep --set tuning.objective=median --out x.csv",
       "tandemtune: error: --set tuning.objective: must be one of nominal | mean | quantile | "
       "worst "
       "| cvar (got 'median')\n"},
  };
  ExpectRefused(cases);
  EXPECT_FALSE(fs::exists(dir_ / "x.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "x"));
}

TEST(Records, AMonteCarloPointKeepsItsSamplesSummaryThroughTheCheckpoint) {
  PointResult p;
  p.status = RunStatus::kOk;
  p.metrics.peak_abs = p.metrics.max = 0.02;
  p.metrics.min = -0.01;
  p.metrics.rms = 0.005;
  p.metrics.iae = 0.03;
  p.metrics.final_value = 0.001;
  p.stats.steps = 500;
  p.stats.rhs_evals = 2000;
  p.samples = 10;
  p.samples_ok = 9;
  p.objective = 0.3;
  p.error = 0.3;  // no weights: the objective is the error
  p.sample_mean = 0.2;
  p.sample_median = 0.18;
  p.sample_p95 = std::nan("");  // a tenth of the samples failed
  p.sample_worst = std::nan("");
  // With a weighted effort the record keeps it, and the objective is recomputed with it.
  TuningParams tuning;
  tuning.effort_weight = 1e-3;
  PointResult e = p;
  e.samples = 0;
  e.metrics.effort = 40.0;
  PointResult back;
  std::size_t at = 0;
  ASSERT_EQ(DecodePoint('P', EncodePoint('P', 2, e, tuning), tuning, 10, &at, &back).message(), "");
  EXPECT_EQ(back.metrics.effort, 40.0);
  EXPECT_DOUBLE_EQ(back.objective, 0.02 + 1e-3 * 40.0);
  EXPECT_EQ(DecodePoint('P', EncodePoint('P', 2, e), tuning, 10, &at, &back).message(),
            "not a point record");
  // A finished run without an effort, or a failed one with one, is no run this tuning wrote.
  PointResult no_effort = e;
  no_effort.metrics.effort = std::nan("");
  EXPECT_EQ(
      DecodePoint('P', EncodePoint('P', 2, no_effort, tuning), tuning, 10, &at, &back).message(),
      "an effort no run gives");
  PointResult failed = e;
  failed.status = RunStatus::kDiverged;
  const double nan = std::nan("");
  failed.metrics = Metrics{nan, nan, nan, nan, nan, nan};
  failed.metrics.effort = 3.0;
  EXPECT_EQ(DecodePoint('P', EncodePoint('P', 2, failed, tuning), tuning, 10, &at, &back).message(),
            "an effort no run gives");
  failed.metrics.effort = std::nan("");
  EXPECT_EQ(DecodePoint('P', EncodePoint('P', 2, failed, tuning), tuning, 10, &at, &back).message(),
            "");
  const std::string record = EncodePoint('P', 4, p);
  std::size_t index = 0;
  PointResult q;
  // Written under a robust objective, the record's objective is not the nominal run's metric:
  // read under the nominal objective it is refused, not silently replaced or believed.
  EXPECT_EQ(DecodePoint('P', record, MetricKind::kPeakAbs, 10, &index, &q).message(),
            "an objective that is not the run's");
  TuningParams robust;
  robust.objective = ObjectiveKind::kQuantile;
  robust.objective_level = 0.9;
  ASSERT_EQ(DecodePoint('P', record, robust, 10, &index, &q).message(), "");
  EXPECT_EQ(index, 4u);
  EXPECT_EQ(q.samples, 10);
  EXPECT_EQ(q.samples_ok, 9);
  EXPECT_EQ(q.objective, 0.3);  // the record's, not the nominal run's metric
  EXPECT_EQ(q.sample_median, 0.18);
  EXPECT_TRUE(std::isnan(q.sample_worst));
  // A forged summary is no result.
  const std::string forged =
      record.substr(0, record.find(" 10 9 ")) + " 10 11" + record.substr(record.find(" 10 9 ") + 5);
  EXPECT_EQ(DecodePoint('P', forged, robust, 10, &index, &q).message(),
            "sample counts that no run gives");
  // Without weights an error other than the objective was not written by this tuning.
  PointResult other = p;
  other.error = 0.25;
  EXPECT_EQ(DecodePoint('P', EncodePoint('P', 4, other), robust, 10, &index, &q).message(),
            "an error that is not the run's");
  // Under the nominal objective a record whose objective is the nominal run's reads back.
  PointResult n = p;
  n.objective = n.error = p.metrics.peak_abs;
  ASSERT_EQ(
      DecodePoint('P', EncodePoint('P', 4, n), MetricKind::kPeakAbs, 10, &index, &q).message(), "");
  EXPECT_EQ(q.objective, 0.02);
  EXPECT_EQ(q.sample_mean, 0.2);
}

TEST(Records, ATiltKeepsItsFieldAfterTheEffort) {
  PointResult p;
  p.status = RunStatus::kOk;
  p.metrics = {0.02, 0.02, -0.01, 0.005, 0.03, 0.001};
  p.metrics.effort = 40.0;
  p.metrics.tilt = 0.01;
  TuningParams tuning;
  tuning.effort_weight = 1e-4;
  tuning.tilt_weight = 0.5;
  PointResult back;
  std::size_t at = 0;
  ASSERT_EQ(DecodePoint('P', EncodePoint('P', 3, p, tuning), tuning, 10, &at, &back).message(), "");
  EXPECT_EQ(back.metrics.effort, 40.0);
  EXPECT_EQ(back.metrics.tilt, 0.01);
  EXPECT_DOUBLE_EQ(back.objective, 0.02 + 1e-4 * 40.0 + 0.5 * 0.01);
  p.metrics.tilt = 2.0;  // steeper than vertical
  EXPECT_EQ(DecodePoint('P', EncodePoint('P', 3, p, tuning), tuning, 10, &at, &back).message(),
            "a tilt no run gives");
  TuningParams effort_only = tuning;
  effort_only.tilt_weight = 0.0;
  EXPECT_EQ(DecodePoint('P', EncodePoint('P', 3, p, tuning), effort_only, 10, &at, &back).message(),
            "not a point record");
}

TEST_F(Cli, ATiltWeightAddsItsColumnAndEntersTheObjective) {
  ASSERT_EQ(Tool("sweep --masses 2.5 --pz 140,200 --set tuning.tilt_weight=0.5 --out t.csv").code,
            0);
  const std::vector<std::string> rows = Split(Slurp(dir_ / "t.csv"), '\n');
  ASSERT_EQ(rows.size(), 3u);
  const std::vector<std::string> head = Split(rows[0], ',');
  EXPECT_EQ(head[head.size() - 2], "tilt_peak_rad");
  EXPECT_EQ(head.back(), "objective");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const std::vector<std::string> f = Split(rows[i], ',');
    const double err = std::stod(f[2]), peak = std::stod(f[4]), tilt = std::stod(f[f.size() - 2]);
    EXPECT_GT(tilt, 0.0);
    EXPECT_EQ(err, peak);
    EXPECT_NEAR(std::stod(f.back()), peak + 0.5 * tilt, 1e-15);
  }
  const std::pair<const char*, const char*> bad[] = {
      {"sweep --set tuning.metric_weight=0 --out x.csv",
       "tandemtune: error: scenario: tuning.metric_weight: the objective's weights "
       "(tuning.metric_weight, tuning.effort_weight, tuning.tilt_weight) are all 0, so every gain "
       "would tie\n"},
  };
  ExpectRefused(bad);
  EXPECT_FALSE(fs::exists(dir_ / "x.csv"));
}

}  // namespace
}  // namespace tandemtune::testing_cli
