// End-to-end schedule optimisation and the form comparison (docs/optimize.md, "Tuning the schedule
// itself"): never worse than its start, its reported objective the one the schedule gives, the
// command's files deterministic, and bad input refused with one line.
#include "tandemtune/studies/tune_schedule.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/fit/form_fit.hpp"

namespace tandemtune::testing_cli {
namespace {

double Sum(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s;
}

ScheduleModel Lut(std::vector<double> values) {
  ScheduleModel m;
  m.domain_min = 0.5;
  m.domain_max = 4.5;
  m.form = ScheduleForm::kLut;
  m.coefficients = std::move(values);
  return m;
}

// Constrained (tuning.constraint.min_phase_margin = 80°, which the best lookup table breaks at
// the heavy masses, tuning_limits.hpp): the schedule tuned by COBYLA meets the constraint at every
// design mass, by the margin of its own gain there computed again, and it pays for it in its
// summed objective; a start that breaks it is no result.
TEST(DirectTune, MeetsItsConstraintsAtEveryDesignMass) {
  ScheduleObjective design{Scenario{}, FindParameter("follower.p_z"), {0.5, 2.0, 3.5, 4.5}};
  DirectTuneOptions options;
  options.max_evals = 60;
  options.scale = 170.0;
  options.threads = 2;
  const ScheduleModel start = Lut({197.0, 140.0, 114.0});
  const DirectTuneResult free = TuneScheduleDirect(design, start, options);
  design.base.tuning.constraint_min_phase_margin = 80.0;
  const DirectTuneResult bound = TuneScheduleDirect(design, start, options);
  ASSERT_TRUE(bound.status.ok());
  EXPECT_EQ(ConstraintStanding(design.base.tuning, bound.start_constraints),
            "broken: min_phase_margin");
  EXPECT_EQ(ConstraintStanding(TuningParams{}, free.constraints), "");  // none set
  ASSERT_TRUE(std::isfinite(bound.best));
  EXPECT_NE(ConstraintStanding(design.base.tuning, bound.constraints).find("min_phase_margin"),
            std::string::npos);  // active at its boundary
  EXPECT_GT(bound.best, free.best);
  for (double mass : design.masses) {
    Scenario s = design.base;
    s.payload.mass = mass;
    s.follower.p_z = bound.model.Evaluate(mass);
    EXPECT_GE(FollowerPhaseMargin(s), 80.0) << mass;
  }
}

// From a poor start (a lookup table 40 rpm/N off the optimum curve) and from a good one, the result
// is never worse than the start, strictly better from the poor one, and its reported objective is
// the objective its schedule gives when flown again.
TEST(DirectTune, IsNeverWorseThanItsStartAndReportsTheObjectiveItsScheduleGives) {
  const ScheduleObjective design{Scenario{}, FindParameter("follower.p_z"), {0.5, 2.0, 3.5, 4.5}};
  DirectTuneOptions options;
  options.max_evals = 40;
  options.scale = 170.0;
  options.threads = 2;
  for (const ScheduleModel& start : {Lut({140.0, 110.0, 80.0}), Lut({197.0, 140.0, 114.0})}) {
    const DirectTuneResult r = TuneScheduleDirect(design, start, options);
    ASSERT_TRUE(r.status.ok());
    EXPECT_TRUE(std::isfinite(r.start));
    EXPECT_LE(r.best, r.start);
    EXPECT_LE(r.evals, options.max_evals);
    bool stopped = false;
    EXPECT_EQ(Sum(EvaluateSchedule(design, r.model, 1, {}, &stopped)), r.best);
    EXPECT_EQ(Sum(r.start_per_mass), r.start);
    EXPECT_EQ(r.model.Spec(), start.Spec());
    if (start.coefficients[0] == 140.0) {
      EXPECT_LT(r.best, 0.5 * r.start);
    }
  }
  // The parameters of every form go to the optimiser and back unchanged.
  ScheduleModel ts;
  ts.domain_min = 0.0;
  ts.domain_max = 5.0;
  ts.rules = {{"R1", {MembershipFunction::Shape::kLeftShoulder, 0, 0, 2.5}, -20, 210},
              {"R2", {MembershipFunction::Shape::kTriangle, 0, 2.5, 5}, -12, 170},
              {"R3", {MembershipFunction::Shape::kRightShoulder, 2.5, 5, 5}, -6, 140}};
  ScheduleModel law;
  law.domain_min = 0.0;
  law.domain_max = 5.0;
  law.form = ScheduleForm::kAnalytic;
  law.law = {0.97, 1.4e-7, 9.81, 1.0, 0.5};
  for (const ScheduleModel& m : {ts, law, Lut({1, 2, 3})}) {
    ScheduleModel back = m;
    SetFormParameters(FormParameters(m), &back);
    for (double x : {0.0, 1.3, 2.5, 4.9}) EXPECT_NEAR(back.Evaluate(x), m.Evaluate(x), 1e-12);
  }
  // A gain the schedule gives that is no valid gain is +inf, not a run.
  bool stopped = false;
  const std::vector<double> v =
      EvaluateSchedule(design, Lut({-5.0, 100.0, 100.0}), 1, {}, &stopped);
  EXPECT_EQ(v[0], std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isfinite(v[3]));
}

FormComparisonRow Row(const char* form, int parameters, double worst_ratio,
                      std::vector<double> validation) {
  FormComparisonRow r;
  r.form = form;
  r.stage = "direct";
  r.parameters = parameters;
  r.worst_ratio = worst_ratio;
  r.median_ratio = 1.0;
  r.worst_at = 1.0;
  r.validation = std::move(validation);
  return r;
}

// The rule: the smallest worst ratio among the forms within the acceptance limit at every held-out
// mass; fewer parameters within 2 % of it; a form beyond the limit only when no form is within.
TEST(RecommendForm, TakesTheWorstRatioThenFewerParametersInsideTheLimit) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<FormComparisonRow> rows = {
      Row("ts", 12, 1.10, {0.004, 0.005}), Row("poly:2", 3, 1.115, {0.004, 0.006}),
      Row("lut:3", 3, 1.30, {0.004, 0.005}), Row("analytic", 1, 1.05, {0.004, inf})};
  FormRecommendation r = RecommendForm(rows, 0.1, MetricKind::kPeakAbs);
  EXPECT_EQ(r.row, 1u);  // poly:2: within 2 % of ts's 1.10 with 3 parameters, not 12
  EXPECT_TRUE(r.within_max_error);
  EXPECT_EQ(r.worst, 0.006);
  EXPECT_EQ(r.why,
            "poly:2 (direct, 3 parameters): at worst 1.115 times the per-mass optimum (at 1 kg), "
            "1.000 at the median; within acceptance.max_error, at most 6.00 mm at every held-out "
            "mass; chosen over ts (direct), whose worst ratio 1.100 is within 2 % with more "
            "parameters");
  rows[1].worst_ratio = 1.13;  // beyond 2 %: the better ratio wins
  EXPECT_EQ(RecommendForm(rows, 0.1, MetricKind::kPeakAbs).row, 0u);
  // Only lut:3 is within 4.5 mm at both masses.
  rows[0].validation[1] = 0.0046;
  rows[2].validation[1] = 0.0045;
  EXPECT_EQ(RecommendForm(rows, 0.0045, MetricKind::kPeakAbs).row, 2u);
  // None within 3 mm: the best of all, said to fail the limit.
  r = RecommendForm(rows, 0.003, MetricKind::kPeakAbs);
  EXPECT_EQ(r.row, 0u);
  EXPECT_FALSE(r.within_max_error);
  EXPECT_NE(r.why.find("NOT within acceptance.max_error"), std::string::npos);
  for (FormComparisonRow& row : rows) row.validation[0] = inf;
  r = RecommendForm(rows, 0.1, MetricKind::kPeakAbs);
  EXPECT_EQ(r.row, rows.size());
  EXPECT_EQ(r.why, "no form has a finite objective at every held-out mass");
}

// The command's job in one call, on a table of four masses: the request checked by field before
// any run, then per form its two-stage and direct rows, the form to fly, the folder's files and the
// lines said on the way.
TEST(TuneScheduleJob, ChecksItsFieldsThenComparesTheFormsAndRecommendsOne) {
  TuneScheduleJob job;
  job.table_file = "t.csv";
  job.table_text = "mass_kg,pz_opt_rpm_per_N\n1,170\n2,150\n3,135\n4,125\n";
  job.max_evals = 0;
  Status s = job.Validate();
  EXPECT_EQ(s.code(), Status::Code::kInvalid);
  EXPECT_EQ(s.field(), "max_evals");
  EXPECT_EQ(Spellings{}.Spell(s.message()), "max_evals: must be >= 1 (got 0)");
  job.max_evals = 5;
  EXPECT_EQ(ParseFormList("ts,poly:1,ts", &job.forms).field(), "forms");
  ASSERT_TRUE(ParseFormList("poly:1", &job.forms).ok());
  job.validate_masses = std::vector<double>{};
  EXPECT_EQ(job.Validate().field(), "validate_masses");
  job.validate_masses.reset();  // midway between the table's masses: 1.5, 2.5, 3.5
  job.gains = "60";
  EXPECT_EQ(Spellings{}.Spell(job.Validate().message()), "gains: needs at least two gains");
  job.gains = "60:30:210";
  ASSERT_TRUE(job.Validate().ok());
  EXPECT_EQ(TuneScheduleFiles(job.forms),
            (std::vector<std::string>{"comparison.csv", "report.md", "validation.csv", "plot.json",
                                      "recommended.json", "recommended.hpp", "poly1.two_stage.json",
                                      "poly1.direct.json"}));

  job.context.threads = 2;
  std::vector<std::string> said;
  job.on_progress = [&said](const std::string& line) { said.push_back(line); };
  const TuneScheduleJobResult r = RunTuneScheduleJob(job);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  ASSERT_EQ(r.rows.size(), 2u);
  EXPECT_EQ(r.rows[0].form, "poly:1");
  EXPECT_EQ(r.rows[0].stage, "two-stage");
  EXPECT_EQ(r.rows[1].stage, "direct");
  EXPECT_LE(r.rows[1].design_sum, r.rows[0].design_sum);
  EXPECT_LE(r.rows[1].evals, 5);
  EXPECT_EQ(r.rows[0].validation.size(), 3u);
  ASSERT_LT(r.recommendation.row, r.rows.size());
  ASSERT_EQ(said.size(), 2u);
  EXPECT_EQ(said[0], "per-mass optimum at 3 held-out masses");
  EXPECT_TRUE(said[1].starts_with("poly:1: summed objective ")) << said[1];
  std::vector<std::string> names;
  for (const auto& [name, text] : r.files) names.push_back(name);
  EXPECT_EQ(names, (std::vector<std::string>{"poly1.two_stage.json", "poly1.direct.json",
                                             "recommended.json", "recommended.hpp",
                                             "comparison.csv", "validation.csv", "plot.json"}));
  EXPECT_EQ(r.files[4].second, ComparisonCsv(r.rows));
  const std::string report = r.Report("");
  EXPECT_TRUE(report.starts_with("# Schedule forms: two-stage against end-to-end\n")) << report;
  EXPECT_NE(report.find("the embedded scenario"), std::string::npos);
  EXPECT_NE(report.find("\n## What to fly\n\nFly poly:1 ("), std::string::npos) << report;
  EXPECT_TRUE(r.Report("no matplotlib").ends_with("\nNo figures were drawn: no matplotlib\n"));
  EXPECT_EQ(r.Summary(""), "\n" + r.markdown + r.what_to_fly.substr(1));
}

// The command: every form's two-stage and direct schedule, the direct one never worse on the
// design masses, the same bytes on 1 and 2 threads.
TEST_F(Cli, TuneScheduleComparesTheFormsAndGivesTheSameBytesOnAnyThreadCount) {
  ASSERT_EQ(Tool("table --masses 0.5:0.5:4.5 --pz 60:15:210 --out t.csv").code, 0);
  const std::string args =
      "tune-schedule --table t.csv --forms ts,analytic,poly:1,lut:3 --rules 3 --max-evals 25 "
      "--gains 60:15:210 ";
  const Result one = Tool(args + "--threads 1 --out a");
  ASSERT_EQ(one.code, 0) << one.err;
  ASSERT_EQ(Tool(args + "--threads 2 --no-figures --out b").code, 0);
  for (const char* f : {"comparison.csv", "ts.direct.json", "analytic.two_stage.json",
                        "poly1.direct.json", "lut3.two_stage.json", "validation.csv",
                        "recommended.json", "recommended.hpp", "plot.json"}) {
    EXPECT_EQ(Slurp(dir_ / "a" / f), Slurp(dir_ / "b" / f)) << f;
  }
  const std::vector<std::string> lines = Split(Slurp(dir_ / "a" / "comparison.csv"), '\n');
  EXPECT_EQ(lines[0],
            "form,stage,parameters,design_sum_m,validation_median_m,median_ratio,worst_ratio,"
            "worst_at_kg,evals");
  std::map<std::string, std::map<std::string, double>> design;  // form → stage → Σ objective
  for (std::size_t i = 1; i < lines.size(); ++i) {
    if (lines[i].empty()) continue;
    const std::vector<std::string> cells = Split(lines[i], ',');
    ASSERT_EQ(cells.size(), 9u) << lines[i];
    design[cells[0]][cells[1]] = std::stod(cells[3]);
  }
  ASSERT_EQ(design.size(), 4u);
  for (const auto& [form, stages] : design) {
    ASSERT_TRUE(stages.count("two-stage") && stages.count("direct")) << form;
    EXPECT_LE(stages.at("direct"), stages.at("two-stage")) << form;
  }
  EXPECT_EQ(design["analytic"].size(), 3u);  // and the law itself, kappa = 1
  EXPECT_NE(Slurp(dir_ / "a" / "report.md").find("| analytic | direct | 1 |"), std::string::npos);
  // It ends with the form to fly: the one the rule picks from comparison.csv's own rows, its model
  // and header, and the figure; the report says the same with or without the figure.
  const std::string report = Slurp(dir_ / "a" / "report.md");
  EXPECT_EQ(report, Slurp(dir_ / "b" / "report.md").substr(0, report.size()));
  EXPECT_NE(report.find("\n## What to fly\n\nFly "), std::string::npos);
  EXPECT_NE(one.out.find("## What to fly"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir_ / "a" / "figures" / "comparison.png"));
  EXPECT_TRUE(fs::exists(dir_ / "a" / "figures" / "comparison.svg"));
  EXPECT_FALSE(fs::exists(dir_ / "b" / "figures"));
  const nlohmann::json plot = nlohmann::json::parse(Slurp(dir_ / "a" / "plot.json"));
  const std::string form = plot["recommended_form"], stage = plot["recommended_stage"];
  EXPECT_NE(report.find("Fly " + form + " (" + stage + ", "), std::string::npos) << report;
  if (stage != "law (kappa = 1)") {
    std::string stem = form;
    stem.erase(std::remove(stem.begin(), stem.end(), ':'), stem.end());
    EXPECT_EQ(
        Slurp(dir_ / "a" / "recommended.json"),
        Slurp(dir_ / "a" / (stem + (stage == "direct" ? ".direct.json" : ".two_stage.json"))));
  }
  EXPECT_EQ(Tool("export --model a/recommended.json --header r.hpp").code, 0);
  // The direct model is a model file like any other: export reads it.
  EXPECT_EQ(Tool("export --model a/lut3.direct.json --header l.hpp --fis l.fis").code, 0);
}

// A comparison that means less than it says is warned about, on the terminal and in the report:
// a gain grid that cannot contain the optimum (every held-out optimum at its lower end), and
// design and held-out masses beyond the table's.
TEST_F(Cli, TuneScheduleWarnsWhereTheGridOrTheMassesCannotSupportTheComparison) {
  ASSERT_EQ(Tool("table --masses 1:1:4 --pz 60:15:210 --out t.csv").code, 0);
  const Result r = Tool(
      "tune-schedule --table t.csv --forms poly:1 --max-evals 5 --gains 1000:1:1010 "
      "--design-masses 1,2,5 --validate-masses 1.5,4.5 --threads 2 --out o");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string warnings[] = {
      "design mass 5 kg lies outside the table's masses [1, 4] kg: the two-stage schedule "
      "extrapolates there",
      "held-out mass 4.5 kg lies outside the table's masses [1, 4] kg: the two-stage schedule "
      "extrapolates there",
      "the gain grid 1000 to 1010 rpm/N misses every optimum of the table",
      "at 1.5 kg the optimum lies at the gain grid's lower end (1000 rpm/N): the grid cannot "
      "contain it, so the ratio there is against a bound",
  };
  const std::string report = Slurp(dir_ / "o" / "report.md");
  for (const std::string& w : warnings) {
    EXPECT_NE(r.err.find("tandemtune: warning: " + w), std::string::npos) << w << "\n" << r.err;
    EXPECT_NE(report.find("- " + w), std::string::npos) << w;
  }
}

TEST_F(Cli, TuneScheduleRefusesBadInputWithOneLineAndWritesNothing) {
  ASSERT_EQ(Tool("table --masses 1:1:4 --pz 60:30:210 --out t.csv").code, 0);
  ASSERT_EQ(Tool("table --masses 1:1:4 --gain follower.p_z=100:50:200 --gain follower.d_z=0,2 "
                 "--out two.csv")
                .code,
            0);
  const std::pair<const char*, const char*> cases[] = {
      {"tune-schedule --table t.csv --forms ts,ts --out o",
       "tandemtune: error: --forms: ts is given twice\n"},
      {"tune-schedule --table t.csv --forms lut:0 --out o",
       "tandemtune: error: --forms: lut:0 has zero parameters; a lookup table needs at least 2 "
       "knots\n"},
      {"tune-schedule --table t.csv --max-evals 0 --out o",
       "tandemtune: error: --max-evals: must be >= 1 (got 0)\n"},
      {"tune-schedule --table two.csv --out o",
       "tandemtune: error: two.csv: tune-schedule tunes one gain over payload.mass; the table "
       "schedules 2 gains over payload.mass\n"},
      {"tune-schedule --table t.csv --forms lut:9 --out o",
       "tandemtune: error: t.csv: lut:9 needs at least 9 points (the table has 4)\n"},
  };
  ExpectRefused(cases);
  EXPECT_FALSE(fs::exists(dir_ / "o"));
}

}  // namespace
}  // namespace tandemtune::testing_cli
