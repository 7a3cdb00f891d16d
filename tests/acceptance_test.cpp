// Acceptance (docs/model.md §12): the schedule judged against the user's absolute limits, value by
// value and overall, in words, in the summary JSON and in the exit code; the relative comparison
// with the optimum kept as a flag whose thresholds the user sets.
#include "tandemtune/engine/acceptance.hpp"

#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/studies/study.hpp"

namespace {

using namespace tandemtune::testing_cli;
namespace fs = std::filesystem;
using tandemtune::AcceptanceReasons;
using tandemtune::HoverVerdict;
using tandemtune::PointResult;
using tandemtune::RunStatus;
using tandemtune::Scenario;
using tandemtune::ValidationRow;

nlohmann::json Json(const fs::path& path) {
  return nlohmann::json::parse(Slurp(path));
}

// A force-sensor bias makes the article's law rebuild a contact point that runs away (b t²/2m):
// every gain errs by metres, so the schedule matches the best of them and the relative rule
// passed it. The acceptance, judged on the 95th percentile over the samples, fails it: validate
// exits 4 and every file says why.
TEST_F(Cli, AScheduleAsBadAsEveryGainFailsTheAbsoluteLimitsNotOnlyTheRelativeOne) {
  const Result r = Tool(
      "run --masses 1:1:5 --pz 100:20:200 --validate-masses 1,3,5 --rules 2 --keep-at-bound "
      "--samples 5 --set disturbance.force_sensor.bias=0.2 --set tuning.objective=quantile "
      "--set tuning.objective_level=0.95 --threads 2 --out r");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.out.find("acceptance: FAILED at 3 of 3 masses inside the schedule's domain: at 1 kg: "
                       "95th percentile of peak |Err_z| over the samples 10.83 m > "
                       "acceptance.max_error 0.1 m"),
            std::string::npos)
      << r.out;
  const nlohmann::json run = Json(dir_ / "r" / "run.summary.json");
  EXPECT_EQ(run["acceptance"]["passed"], false);
  EXPECT_EQ(run["acceptance"]["judged"], "95th percentile of peak |Err_z| over the samples");
  EXPECT_EQ(run["acceptance"]["failures"].size(), 3u);
  EXPECT_EQ(Json(dir_ / "r" / "validate.csv.summary.json")["acceptance"], run["acceptance"]);
  const std::string report = Slurp(dir_ / "r" / "report.md");
  EXPECT_EQ(report.find("**Tuned on** the paper coupling, follower law `force`, objective quantile "
                        "0.95. **Acceptance: FAILED at 3 of 3 masses inside the schedule's "
                        "domain**"),
            report.find("**Tuned on**"));
  EXPECT_NE(report.find("**Tuned on**"), std::string::npos) << report.substr(0, 800);
  // The exports name it too: what the schedule was tuned on and how it fared.
  for (const char* file : {"pz_schedule.hpp", "schedule.fis", "schedule.fll"}) {
    const std::string text = Slurp(dir_ / "r" / file);
    EXPECT_NE(text.find("tuned on: coupling paper, follower law force, objective quantile 0.95"),
              std::string::npos)
        << file;
    EXPECT_NE(text.find("acceptance: FAILED at 3 of 3 masses inside the schedule's domain"),
              std::string::npos)
        << file;
  }
  // The validation table says it row by row.
  const std::vector<std::string> rows = Split(Slurp(dir_ / "r" / "validate.csv"), '\n');
  ASSERT_EQ(rows.size(), 4u);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    EXPECT_NE(rows[i].find(",fail,95th percentile of peak |Err_z| over the samples "),
              std::string::npos)
        << rows[i];
  }
}

// The embedded scenario passes; the masses outside the schedule's domain (0.1, 0.2 kg below its
// 0.25 kg) are reported apart and counted nowhere; the relative flag's thresholds are the user's.
TEST_F(Cli, TheDefaultSchedulePassesAndTheMassesOutsideItsDomainAreNotCounted) {
  ASSERT_EQ(Tool("table --threads 2 --out t.csv").code, 0);
  ASSERT_EQ(Tool("fit --table t.csv --out m.json").code, 0);
  const Result v = Tool("validate --model m.json --masses 0.1:0.1:5 --threads 2 --out v.csv");
  ASSERT_EQ(v.code, 0) << v.err;
  EXPECT_NE(v.out.find("acceptance: passed at all 48 masses inside the schedule's domain: peak "
                       "|Err_z| at most 0.006843 m (at 5 kg) within acceptance.max_error 0.1 m"),
            std::string::npos)
      << v.out;
  EXPECT_NE(v.out.find("2 masses outside the schedule's domain [0.25, 5] kg (0.1 to 0.2 kg): "
                       "reported apart in validate.csv, not judged"),
            std::string::npos)
      << v.out;
  EXPECT_NE(v.out.find("near the per-mass optimum (within 20 % or 2 mm) at 48 of 48 masses"),
            std::string::npos)
      << v.out;
  const nlohmann::json a = Json(dir_ / "v.csv.summary.json")["acceptance"];
  EXPECT_EQ(a["passed"], true);
  EXPECT_EQ(a["judged_values"], 48);
  EXPECT_EQ(a["outside_domain"], 2);
  const std::vector<std::string> rows = Split(Slurp(dir_ / "v.csv"), '\n');
  EXPECT_NE(rows[1].find(",outside"), std::string::npos) << rows[1];
  // The exports name the outcome of this model's validation, and refuse another model's.
  const Result e = Tool("export --model m.json --acceptance v.csv.summary.json --header h.hpp");
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_NE(Slurp(dir_ / "h.hpp")
                .find("//             acceptance: passed at all 48 masses inside "
                      "the schedule's domain\n"),
            std::string::npos);
  ASSERT_EQ(Tool("fit --table t.csv --rules 3 --out other.json").code, 0);
  const Result wrong =
      Tool("export --model other.json --acceptance v.csv.summary.json --header h2.hpp");
  EXPECT_EQ(wrong.code, 2);
  EXPECT_EQ(wrong.err.find("tandemtune: error: --acceptance: v.csv.summary.json is the validation "
                           "of another model (its hash "),
            0u)
      << wrong.err;
  EXPECT_FALSE(fs::exists(dir_ / "h2.hpp"));
  const Result table_summary =
      Tool("export --model m.json --acceptance t.csv.summary.json --header h2.hpp");
  EXPECT_EQ(table_summary.err,
            "tandemtune: error: --acceptance: t.csv.summary.json: no \"acceptance\" object (not a "
            "validation's summary)\n");
  // Tighter relative thresholds flag fewer masses; the verdict stays the absolute one.
  const Result tight = Tool(
      "validate --model m.json --masses 0.1:0.1:5 --set acceptance.relative_ratio=1.001 --set "
      "acceptance.relative_floor=0 --threads 2 --out v.csv");
  ASSERT_EQ(tight.code, 0) << tight.err;
  EXPECT_NE(tight.out.find("acceptance: passed at all 48 masses"), std::string::npos);
  EXPECT_NE(tight.out.find("(within 0.1 % or 0 mm) at "), std::string::npos) << tight.out;
  EXPECT_EQ(tight.out.find("at 48 of 48 masses;"), std::string::npos) << tight.out;
  // A limit the schedule does not meet fails it, naming the mass and the numbers.
  const Result strict =
      Tool("validate --model m.json --set acceptance.max_error=0.005 --threads 2 --out v.csv");
  EXPECT_EQ(strict.code, 4);
  EXPECT_NE(strict.out.find("acceptance: FAILED at 19 of 50 masses inside the schedule's domain: "
                            "at 3.29 kg: peak |Err_z| 0.005092 m > acceptance.max_error 0.005 m"),
            std::string::npos)
      << strict.out;
}

// A leader loop unstable at hover (kP 100 against kD 2 on x): every case fails, and its reasons
// name the run's ending and the growing mode at hover.
TEST_F(Cli, ALoopUnstableAtHoverFailsWithTheGrowingModeNamed) {
  ASSERT_EQ(Tool("table --masses 1:1:5 --threads 2 --out t.csv").code, 0);
  ASSERT_EQ(Tool("fit --table t.csv --rules 2 --out m.json").code, 0);
  const Result v = Tool("validate --model m.json --set leader.kp.x=100 --masses 1,5 --out v.csv");
  EXPECT_EQ(v.code, 4);
  EXPECT_NE(v.out.find("acceptance: FAILED at 2 of 2 masses inside the schedule's domain: at 1 kg: "
                       "its nominal run ends diverged; unstable at hover (a mode at Re λ = +3.12 "
                       "1/s)"),
            std::string::npos)
      << v.out;
  const std::vector<std::string> rows = Split(Slurp(dir_ / "v.csv"), '\n');
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_NE(rows[1].find(",diverged,,unstable,"), std::string::npos) << rows[1];
}

// The phrases of a failed case, each from its own rule.
TEST(Acceptance, EachRuleNamesItsNumbersAndTheLimit) {
  Scenario s;
  ValidationRow row;
  row.status_schedule = RunStatus::kOk;
  row.err_schedule = 0.02;
  row.hover = HoverVerdict::kStable;
  PointResult p;
  p.metrics.growth = 2.4;
  p.metrics.tail_peak = 0.01;
  EXPECT_EQ(AcceptanceReasons(row, p, s),
            "its error's envelope grows by 2.4 over the horizon's last quarter > "
            "acceptance.max_growth 1.25");
  // Below 1 % of max_error the last quarter is round-off or settled noise: not judged.
  p.metrics.tail_peak = 0.0009;
  EXPECT_EQ(AcceptanceReasons(row, p, s), "");
  row.hover = HoverVerdict::kUnstable;
  row.hover_rightmost = 0.237;
  EXPECT_EQ(AcceptanceReasons(row, p, s), "unstable at hover (a mode at Re λ = +0.237 1/s)");
  row.hover = HoverVerdict::kUntrusted;  // cannot say: not a failure
  EXPECT_EQ(AcceptanceReasons(row, p, s), "");
  row.status_schedule = RunStatus::kTilted;
  row.err_schedule = std::nan("");
  EXPECT_EQ(AcceptanceReasons(row, p, s), "its nominal run ends tilted");
  // Under a robust objective a failed sample makes the quantile infinite.
  s.tuning.objective = tandemtune::ObjectiveKind::kQuantile;
  s.tuning.objective_level = 0.9;
  row.status_schedule = RunStatus::kOk;
  p.samples = 10;
  p.samples_ok = 8;
  EXPECT_EQ(AcceptanceReasons(row, p, s),
            "8 of 10 samples end ok: the 90th percentile of peak |Err_z| over the samples is not "
            "finite");
  // A failed sample above the quantile leaves it finite, and still fails the case.
  row.err_schedule = 0.02;
  EXPECT_EQ(AcceptanceReasons(row, p, s), "2 of 10 samples do not end ok");
  p.samples_ok = 10;
  EXPECT_EQ(AcceptanceReasons(row, p, s), "");
}

// A study case says "carries the beam" only when its schedule passed the acceptance; a case whose
// runs all end otherwise, whose pipeline stopped, or whose schedule fails a limit says so instead.
TEST(Acceptance, AStudyCaseCarriesTheBeamOnlyWhenItsSchedulePassed) {
  tandemtune::StudyCase c;
  c.law = tandemtune::FollowerLawKind::kFarEnd;
  c.ok_runs = 0;
  c.grid_runs = 700;
  c.endings = "700 tilted";
  c.run.validation.acceptance.passed = true;  // cannot outweigh: no run ends ok
  EXPECT_EQ(tandemtune::CaseVerdict(c), "no run ends ok (700 tilted)");
  c.ok_runs = 180;
  c.endings = "1 stalled, 519 tilted";
  c.run.status = tandemtune::Status::Invalid("no stable run at 0.5 kg");
  EXPECT_EQ(tandemtune::CaseVerdict(c), "no schedule (see its row)");
  c.run.status = {};
  EXPECT_EQ(tandemtune::CaseVerdict(c), "carries the beam");
  tandemtune::AcceptanceSummary& a = c.run.validation.acceptance;
  a.passed = false;
  a.judged = 3;
  a.passed_values = 1;
  a.failures.push_back({});
  a.failures.back().reasons =
      "unstable at hover (a mode at Re λ = +0.237 1/s); its nominal run "
      "ends tilted";
  EXPECT_EQ(tandemtune::CaseVerdict(c),
            "fails acceptance at 2 of 3 masses (unstable at hover (a mode at Re λ = +0.237 1/s))");
  a.judged = 0;
  a.failures.clear();
  EXPECT_EQ(tandemtune::CaseVerdict(c), "not judged");
  c.law = tandemtune::FollowerLawKind::kPosition;
  EXPECT_EQ(tandemtune::CaseVerdict(c),
            "a benchmark: P_Z does not act on it, no schedule to judge");
}

}  // namespace

namespace {

// The study's report masses follow its grid unless given; a given one must be on it.
TEST(StudyReportMasses, FollowTheGridUnlessGiven) {
  tandemtune::StudyOptions o;
  for (int i = 1; i <= 20; ++i) o.run.masses.push_back(0.25 * i);
  EXPECT_EQ(tandemtune::StudyReportMasses(o), (std::vector<double>{1.0, 2.5, 5.0}));
  o.run.masses.clear();
  for (int i = 1; i <= 10; ++i) o.run.masses.push_back(0.4 * i);
  const std::vector<double> on = tandemtune::StudyReportMasses(o);
  ASSERT_EQ(on.size(), 3u);
  EXPECT_EQ(on[0], o.run.masses[1]);  // 0.8 kg
  EXPECT_EQ(on[1], o.run.masses[4]);  // 2 kg
  EXPECT_EQ(on[2], o.run.masses[9]);  // 4 kg
  o.run.masses = {3.0};
  EXPECT_EQ(tandemtune::StudyReportMasses(o), (std::vector<double>{3.0}));
  o.laws = {tandemtune::FollowerLawKind::kForce};
  o.grips = {tandemtune::GripKind::kPin};
  o.report_masses = {2.5};
  const tandemtune::Status refused = tandemtune::ValidateStudy(o);
  EXPECT_EQ(refused.field(), "masses");
  EXPECT_EQ(refused.message(),
            tandemtune::Field("masses") +
                ": the study reports the optimum at 2.5 kg, which is not on the grid");
}

}  // namespace
