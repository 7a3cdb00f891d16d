// `tandemtune fit`, `export` and `validate` end to end.
#include <cmath>

#include "cli_fixture.hpp"

namespace {

using namespace tandemtune::testing_cli;
namespace fs = std::filesystem;

const std::string kArticleTable =
    std::string(TANDEMTUNE_SOURCE_DIR) + "/data/table2_adaptation.csv";

TEST_F(Cli, FitReportsTheFitAndWritesAModelThatExportsToEveryFormat) {
  const Result fit = Tool("fit --table '" + kArticleTable + "' --out m.json");
  ASSERT_EQ(fit.code, 0) << fit.err;
  EXPECT_NE(fit.out.find("training RMSE   0.2"), std::string::npos) << fit.out;
  EXPECT_NE(fit.out.find("LOO RMSE"), std::string::npos);
  const std::string model = Slurp(dir_ / "m.json");
  EXPECT_NE(model.find("\"loo_rmse\""), std::string::npos);
  EXPECT_NE(model.find("\"version\": 2"), std::string::npos);
  const Result exported = Tool("export --model m.json --header s.hpp --fis s.fis --fll s.fll");
  ASSERT_EQ(exported.code, 0) << exported.err;
  const std::string header = Slurp(dir_ / "s.hpp");
  EXPECT_NE(header.find("pz_schedule(double payload_mass_kg) noexcept"), std::string::npos);
  EXPECT_NE(Slurp(dir_ / "s.fis").find("[System]"), std::string::npos);
  EXPECT_NE(Slurp(dir_ / "s.fll").find("Engine:"), std::string::npos);
  // The same model gives the same bytes; so does fitting again.
  ASSERT_EQ(Tool("export --model m.json --header s2.hpp").code, 0);
  EXPECT_EQ(Slurp(dir_ / "s2.hpp"), header);
  ASSERT_EQ(Tool("fit --table '" + kArticleTable + "' --out m2.json").code, 0);
  EXPECT_EQ(Slurp(dir_ / "m2.json"), model);
}

TEST_F(Cli, FitWarnsAboutRowsItSkips) {
  std::string csv = "mass_kg,pz_opt_rpm_per_N,status\n";
  for (int i = 0; i <= 8; ++i) {
    csv += std::to_string(i * 0.5) + "," + std::to_string(200 - 10 * i) +
           (i == 3 ? ",diverged\n" : ",ok\n");
  }
  Spit(dir_ / "t.csv", csv);
  const Result r = Tool("fit --table t.csv --rules 3 --out m.json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err,
            "tandemtune: warning: t.csv: line 5: mass 1.5 kg has status 'diverged'; skipped\n");
  EXPECT_NE(r.out.find("on 8 points"), std::string::npos) << r.out;
}

// The schedule in closed loop: on the default scenario's own table, within 20 % or 2 mm
// of the refined optimum at every validation mass, and at 5 kg at least 4x better than P_Z = 200.
TEST_F(Cli, TheFittedScheduleFliesNearTheOptimumAtEveryValidationMass) {
  ASSERT_EQ(Tool("table --threads 2 --out table.csv").code, 0);
  ASSERT_EQ(Tool("fit --table table.csv --out model.json").code, 0);
  const Result v = Tool("validate --model model.json --threads 2 --out v.csv");
  ASSERT_EQ(v.code, 0) << v.err;
  const std::vector<std::string> lines = Split(Slurp(dir_ / "v.csv"), '\n');
  // The 0 kg row is at_bound (its optimum lies beyond the range's 210 rpm/N), so the fit leaves it
  // out; the validation follows the model's domain, 0.25 … 5 kg, in 50 steps.
  ASSERT_EQ(lines.size(), 51u);
  EXPECT_EQ(lines[0],
            "mass_kg,pz_fixed_rpm_per_N,err_fixed_m,pz_schedule_rpm_per_N,err_schedule_m,"
            "pz_opt_rpm_per_N,err_opt_m,opt_status,status_schedule,growth_schedule,"
            "hover_schedule,near_opt,acceptance,acceptance_reason");
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> c = Split(lines[i], ',');
    ASSERT_EQ(c.size(), 13u) << lines[i];  // the empty reason ends the line
    EXPECT_EQ(c[8], "ok");
    EXPECT_EQ(c[10], "stable");
    EXPECT_EQ(c[11], "yes");
    EXPECT_EQ(c[12], "pass");
    const double mass = std::stod(c[0]), schedule = std::stod(c[4]), opt = std::stod(c[6]);
    EXPECT_NEAR(mass, 0.25 + 0.095 * static_cast<double>(i), 1e-9);
    EXPECT_EQ(c[7], "ok");
    EXPECT_LE(schedule, std::max(1.2 * opt, opt + 0.002)) << lines[i];
    EXPECT_GE(schedule, opt * (1 - 1e-9)) << "the refined optimum is no optimum: " << lines[i];
  }
  const std::vector<std::string> five = Split(lines.back(), ',');
  EXPECT_EQ(five[0], "5");
  EXPECT_GE(std::stod(five[2]) / std::stod(five[4]), 4.0);
  EXPECT_NE(v.out.find("at 50 of 50 masses"), std::string::npos) << v.out;
}

struct BadFit {
  const char* args;
  const char* setup;  // written to t.csv when not null
  const char* error_line;
};
void PrintTo(const BadFit& b, std::ostream* os) {
  *os << "'" << b.args << "'";
}
class FitCliRejects : public Cli, public ::testing::WithParamInterface<BadFit> {};

TEST_P(FitCliRejects, WithExitCode2OneLineAndNothingWritten) {
  if (GetParam().setup != nullptr) Spit(dir_ / "t.csv", GetParam().setup);
  Spit(dir_ / "bad.json", "{\"format\": \"tandemtune-ts-model\", \"version\": 7}");
  const std::vector<std::string> before = Files();
  const Result r = Tool(GetParam().args);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, std::string(GetParam().error_line) + "\n");
  EXPECT_EQ(Files(), before);
}

INSTANTIATE_TEST_SUITE_P(
    BadInputs, FitCliRejects,
    ::testing::Values(
        BadFit{"fit --table t.csv", "mass_kg,pz_opt_rpm_per_N\n0,210\n1,170\n",
               "tandemtune: error: t.csv: needs at least 3 usable rows (has 2)"},
        BadFit{"fit --table t.csv", "mass_kg,pz_opt_rpm_per_N\n0,210\n2,170\n1,180\n",
               "tandemtune: error: t.csv: line 4: mass_kg: values must be strictly ascending (1 "
               "after 2)"},
        BadFit{"fit --table t.csv", "mass_kg,pz_opt_rpm_per_N\n0,210\n1,nan\n2,150\n",
               "tandemtune: error: t.csv: line 3: pz_opt_rpm_per_N: must be a finite number (got "
               "nan)"},
        BadFit{"fit --table t.csv", "mass,pz\n0,210\n1,170\n2,150\n",
               "tandemtune: error: t.csv: line 1: the first column 'mass' names no scenario "
               "parameter (as "
               "'mass_kg' does)"},
        BadFit{"fit --table t.csv --rules 3",
               "mass_kg,pz_opt_rpm_per_N\n0,210\n1,170\n2,150\n3,140\n",
               "tandemtune: error: --rules: 3 rules need at least 6 points (2 per rule), the table "
               "has 4"},
        BadFit{"fit --table t.csv --rules 1", "mass_kg,pz_opt_rpm_per_N\n0,210\n1,170\n2,150\n",
               "tandemtune: error: --rules: must be from 2 to 12 (got 1)"},
        BadFit{"fit --table t.csv --membership fuzzy",
               "mass_kg,pz_opt_rpm_per_N\n0,210\n1,170\n2,150\n",
               "tandemtune: error: --membership: must be partition or free (got 'fuzzy')"},
        BadFit{"fit --table none.csv", nullptr,
               "tandemtune: error: none.csv: cannot read: No such file or directory"},
        BadFit{
            "export --model bad.json --header s.hpp", nullptr,
            "tandemtune: error: bad.json: version: this tandemtune reads versions 1 to 3, the file "
            "has version 7"},
        BadFit{
            "export --model bad.json", nullptr,
            "tandemtune: error: export: give at least one of --header, --fis, --fll, --controller"},
        BadFit{"export --model bad.json --name 2x --header s.hpp", nullptr,
               "tandemtune: error: --name: must be a C identifier of at most 64 characters (got "
               "'2x')"},
        BadFit{
            "validate --model bad.json", nullptr,
            "tandemtune: error: bad.json: version: this tandemtune reads versions 1 to 3, the file "
            "has version 7"}));

}  // namespace

namespace {

using namespace tandemtune::testing_cli;
namespace fs = std::filesystem;

// Any gain on any scheduling variable: the article's derivative gain D_Z scheduled on the payload
// mass. The table, the model file and every export carry follower.d_z and its unit, never P_Z's.
TEST_F(Cli, AnyGainOnAnySchedulingVariableCarriesItsNameAndUnitThroughEveryFile) {
  const Result t = Tool(
      "table --by payload.mass=0:1:5 --gain follower.d_z=0:0.5:6 --sweep-out sweep.csv --out "
      "t.csv");
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("6 masses x 13 follower.d_z values"), std::string::npos) << t.out;
  const std::vector<std::string> lines = Split(Slurp(dir_ / "t.csv"), '\n');
  ASSERT_EQ(lines.size(), 7u);
  EXPECT_EQ(lines[0],
            "mass_kg,follower.d_z_grid_rpm_s_per_N,err_grid_m,follower.d_z_opt_rpm_s_per_N,"
            "err_opt_m,evals,status,nlopt_result");
  // The shorthand is the same table: --masses for --by payload.mass.
  ASSERT_EQ(Tool("table --masses 0:1:5 --gain follower.d_z=0:0.5:6 --out t2.csv").code, 0);
  EXPECT_EQ(Slurp(dir_ / "t2.csv"), Slurp(dir_ / "t.csv"));

  // Above 1 kg the best D_Z lies beyond 6 (at_bound): kept, three rules fit the six rows.
  const Result fit = Tool("fit --table t.csv --keep-at-bound --rules 3 --out m.json");
  ASSERT_EQ(fit.code, 0) << fit.err;
  EXPECT_NE(fit.out.find("3 rules (partition) of follower.d_z on payload.mass"), std::string::npos)
      << fit.out;
  EXPECT_NE(fit.out.find("rpm*s/N"), std::string::npos) << fit.out;
  const std::string model = Slurp(dir_ / "m.json");
  EXPECT_NE(model.find("\"key\": \"follower.d_z\""), std::string::npos) << model;
  EXPECT_NE(model.find("\"unit\": \"rpm*s/N\""), std::string::npos) << model;

  const Result e = Tool("export --model m.json --header d.hpp --fis d.fis --fll d.fll");
  ASSERT_EQ(e.code, 0) << e.err;
  for (const char* file : {"d.hpp", "d.fis", "d.fll"}) {
    const std::string text = Slurp(dir_ / file);
    EXPECT_NE(text.find("d_z_schedule"), std::string::npos) << file;
    EXPECT_EQ(text.find("pz_"), std::string::npos) << file;
    EXPECT_EQ(text.find("P_Z"), std::string::npos) << file;
    EXPECT_EQ(text.find("rpm/N"), std::string::npos) << file;
  }
  EXPECT_NE(Slurp(dir_ / "d.hpp").find("inline double d_z_schedule(double payload_mass_kg)"),
            std::string::npos);
  EXPECT_NE(Slurp(dir_ / "d.hpp").find("// Output: follower.d_z [rpm*s/N]."), std::string::npos);
  EXPECT_NE(Slurp(dir_ / "d.fll").find("OutputVariable: d_z_opt\n"), std::string::npos);
  EXPECT_NE(Slurp(dir_ / "d.fis").find("Name='d_z_opt'\n"), std::string::npos);

  // Validation needs the fixed D_Z and the grid to search the optimum over: P_Z's defaults do not
  // apply to another gain.
  const Result no_fixed = Tool("validate --model m.json --out v.csv");
  EXPECT_EQ(no_fixed.code, 2);
  EXPECT_EQ(no_fixed.err,
            "tandemtune: error: --fixed: give the fixed follower.d_z to compare with\n");
  const Result no_grid = Tool("validate --model m.json --fixed 2 --out v.csv");
  EXPECT_EQ(no_grid.code, 2);
  EXPECT_EQ(no_grid.err,
            "tandemtune: error: --gain: give the grid of follower.d_z to search the per-value "
            "optimum over, as --gain follower.d_z=a:step:b (the table's)\n");
  EXPECT_FALSE(fs::exists(dir_ / "v.csv"));
  const Result v = Tool(
      "validate --model m.json --fixed 2 --gain follower.d_z=0:0.5:6 --masses 1:1:5 --out v.csv");
  // D_Z alone at P_Z = 200 leaves 13 and 16 cm at 4 and 5 kg: beyond the 10 cm the acceptance
  // allows, so validate says so and exits 4, its files written.
  ASSERT_EQ(v.code, 4) << v.err;
  EXPECT_NE(v.out.find("acceptance: FAILED at 2 of 5 masses inside the schedule's domain: at 4 kg: "
                       "peak |Err_z| 0.127 m > acceptance.max_error 0.1 m"),
            std::string::npos)
      << v.out;
  EXPECT_EQ(Split(Slurp(dir_ / "v.csv"), '\n')[0],
            "mass_kg,follower.d_z_fixed_rpm_s_per_N,err_fixed_m,follower.d_z_schedule_rpm_s_per_N,"
            "err_schedule_m,follower.d_z_opt_rpm_s_per_N,err_opt_m,opt_status,status_schedule,"
            "growth_schedule,hover_schedule,near_opt,acceptance,acceptance_reason");
  EXPECT_NE(v.out.find("fixed follower.d_z = 2 gives"), std::string::npos) << v.out;

  // The figures' data name D_Z too, and the article's P_Z tables are not drawn beside it.
  fs::copy_file(dir_ / "t.csv", dir_ / "table.csv");
  const Result plot = Tool("plot --dir . --model m.json --fixed 2");
  ASSERT_EQ(plot.code, 0) << plot.err;
  EXPECT_FALSE(fs::exists(dir_ / "article_table2.csv"));
  const std::string labels = Slurp(dir_ / "plot.json");
  EXPECT_NE(labels.find("\"article_scenario\": false"), std::string::npos) << labels;
  EXPECT_NE(labels.find("\"gain_label\": \"follower.d_z [rpm*s/N]\""), std::string::npos);
  EXPECT_EQ(Split(Slurp(dir_ / "schedule_curve.csv"), '\n')[0],
            "mass_kg,follower.d_z_schedule_rpm_s_per_N");
  EXPECT_NE(Slurp(dir_ / "figures" / "pz_opt_vs_mass.svg").find("follower.d_z,opt [rpm*s/N]"),
            std::string::npos);
}

}  // namespace

namespace {

using namespace tandemtune::testing_cli;

// A small P_Z table whose gains span [120, 210] rpm/N: fitted in a moment with two rules.
const char* const kSmallTable =
    "mass_kg,pz_opt_rpm_per_N\n0,210\n1,170\n2,150\n3,140\n4,130\n5,120\n";

// export --nan-output: one value for a model of one gain, or KEY=VALUE; what the header returns
// for a NaN mass, the .fll's default and the .fis's comment, instead of the lower end's output.
TEST_F(Cli, ExportTakesANanOutputInsideTheTablesGainRange) {
  Spit(dir_ / "t.csv", kSmallTable);
  ASSERT_EQ(Tool("fit --table t.csv --rules 2 --out m.json").code, 0);
  EXPECT_NE(Slurp(dir_ / "m.json").find("\"range\": [\n      120.0,\n      210.0\n    ],"),
            std::string::npos)
      << Slurp(dir_ / "m.json");
  ASSERT_EQ(Tool("export --model m.json --header a.hpp").code, 0);
  EXPECT_NE(Slurp(dir_ / "a.hpp").find("[rpm/N]: the output at the domain's lower end,\n"),
            std::string::npos);
  const Result r =
      Tool("export --model m.json --nan-output 150 --header b.hpp --fis b.fis --fll b.fll");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const std::string header = Slurp(dir_ / "b.hpp");
  EXPECT_NE(header.find("constexpr double kNanOutput = 150.0;  // [rpm/N]\n"), std::string::npos)
      << header;
  EXPECT_NE(header.find("// NaN:    a NaN input returns 150 [rpm/N]: the value the export was "
                        "given for it.\n"),
            std::string::npos);
  EXPECT_NE(Slurp(dir_ / "b.fll").find("  default: 150\n"), std::string::npos);
  EXPECT_NE(Slurp(dir_ / "b.fis")
                .find("% A NaN input is the caller's to catch: return 150 [rpm/N] "
                      "for pz_opt (follower.p_z):\n"),
            std::string::npos);
  // The gain named, and the ends of the range: accepted.
  ASSERT_EQ(Tool("export --model m.json --nan-output follower.p_z=150 --header c.hpp").code, 0);
  EXPECT_EQ(Slurp(dir_ / "c.hpp"), header);
  ASSERT_EQ(Tool("export --model m.json --nan-output 120 --header d.hpp").code, 0);
  ASSERT_EQ(Tool("export --model m.json --nan-output follower.p_z=210 --header d.hpp").code, 0);
  EXPECT_NE(Slurp(dir_ / "d.hpp").find("constexpr double kNanOutput = 210.0;"), std::string::npos);
}

TEST_F(Cli, ExportRefusesABadNanOutputWithExitCode2OneLineAndNothingWritten) {
  Spit(dir_ / "t.csv", kSmallTable);
  ASSERT_EQ(Tool("fit --table t.csv --rules 2 --out m.json").code, 0);
  const std::pair<const char*, const char*> cases[] = {
      {"--nan-output 250",
       "--nan-output: follower.p_z = 250 lies outside the gain range of the table it was fitted "
       "to, [120, 210] rpm/N"},
      {"--nan-output follower.p_z=119.5",
       "--nan-output: follower.p_z = 119.5 lies outside the gain range of the table it was fitted "
       "to, [120, 210] rpm/N"},
      {"--nan-output -5",
       "--nan-output: follower.p_z = -5 lies outside the gain range of the table it was fitted "
       "to, [120, 210] rpm/N"},
      {"--nan-output nan", "--nan-output: follower.p_z must be a finite number (got nan)"},
      {"--nan-output inf", "--nan-output: follower.p_z must be a finite number (got inf)"},
      {"--nan-output follower.d_z=1",
       "--nan-output: the model has no gain 'follower.d_z' (its gains: follower.p_z)"},
      {"--nan-output abc",
       "--nan-output: expected VALUE or KEY=VALUE with VALUE a number (got 'abc')"},
      {"--nan-output 150 --nan-output follower.p_z=160",
       "--nan-output: follower.p_z is given twice"},
  };
  for (const auto& [flag, message] : cases) {
    const std::vector<std::string> before = Files();
    const Result r =
        Tool(std::string("export --model m.json --header h.hpp --fis h.fis --fll h.fll ") + flag);
    EXPECT_EQ(r.code, 2) << flag;
    EXPECT_EQ(r.err, std::string("tandemtune: error: ") + message + "\n") << flag;
    EXPECT_EQ(r.out, "") << flag;
    EXPECT_EQ(Files(), before) << flag;
  }
}

// Every exported file says what the schedule was tuned on (coupling, follower law, metric,
// objective) and whether it was validated, from the model file's provenance.
TEST_F(Cli, EveryExportNamesWhatTheScheduleWasTunedOnAndItsAcceptance) {
  Spit(dir_ / "t.csv", kSmallTable);
  ASSERT_EQ(Tool("scenario --out s.yaml").code, 0);
  ASSERT_EQ(Tool("fit --table t.csv --scenario s.yaml --rules 2 --out m.json").code, 0);
  const std::string model = Slurp(dir_ / "m.json");
  for (const char* field :
       {"\"acceptance\": \"\"", "\"coupling\": \"paper\"", "\"grip\": \"\"", "\"law\": \"force\"",
        "\"metric\": \"peak_abs\"", "\"objective\": \"nominal\""}) {
    EXPECT_NE(model.find(field), std::string::npos) << field << "\n" << model;
  }
  ASSERT_EQ(Tool("export --model m.json --header h.hpp --fis h.fis --fll h.fll").code, 0);
  for (const auto& [file, marker] :
       {std::pair{"h.hpp", "// "}, std::pair{"h.fis", "% "}, std::pair{"h.fll", "# "}}) {
    const std::string text = Slurp(dir_ / file);
    EXPECT_NE(text.find(std::string(marker) + "            for the scenario s.yaml (hash "),
              std::string::npos)
        << file;
    EXPECT_NE(text.find("), tuning metric peak_abs\n"), std::string::npos) << file;
    EXPECT_NE(text.find(std::string(marker) +
                        "            tuned on: coupling paper, follower law force, objective "
                        "nominal\n" +
                        marker + "            acceptance: not validated\n"),
              std::string::npos)
        << file << ":\n"
        << text;
  }
}

}  // namespace

namespace tandemtune::testing_cli {
namespace {
// A table whose every optimum lay at an end of the gain range holds bounds: fit says so and names
// the end, instead of asking for more points for the rules.
TEST_F(Cli, ATableOfBoundsOnlySaysWhichEndItLayAt) {
  Spit(dir_ / "ab.csv",
       "mass_kg,pz_opt_rpm_per_N,status\n1,210,at_bound\n2,210,at_bound\n3,210,at_bound\n");
  const Result r = Tool("fit --table ab.csv --out ab.json");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(
      r.err,
      "tandemtune: error: ab.csv: every row is at_bound: each optimum lies at or beyond an end "
      "of the gain range (all 3 at 210 rpm/N), so the table holds bounds, not optima; widen "
      "the gain grid past that end, or fit the bounds with --keep-at-bound\n");
  EXPECT_FALSE(fs::exists(dir_ / "ab.json"));
}
}  // namespace
}  // namespace tandemtune::testing_cli
