// What the command's outputs tell you to run runs, and what it says: the report's recipes
// reproduce the run's bytes, a run whose figures fail still ends with its results, the defaults'
// warnings, and models record where they came from. Report text is checked by parsing it. What a
// run's report says (its labels, the article's columns, P*, the numbers) is checked in process, in
// run_folder_test.cpp.
#include <regex>

#include "cli_fixture.hpp"

namespace {

using namespace tandemtune::testing_cli;
namespace fs = std::filesystem;

constexpr const char* kSmall = "--masses 1:1:5 --pz 60:20:200 --rules 2 --threads 2";

// The bodies of the ```sh blocks after a heading.
std::vector<std::string> ShellBlocks(const std::string& report, const std::string& after) {
  std::vector<std::string> blocks;
  std::size_t at = report.find(after);
  while ((at = report.find("```sh\n", at)) != std::string::npos) {
    const std::size_t end = report.find("```", at + 6);
    blocks.push_back(report.substr(at + 6, end - at - 6));
    at = end + 3;
  }
  return blocks;
}

int Sh(const fs::path& dir, const std::string& script) {
  const fs::path bin = fs::path(TANDEMTUNE_CLI).parent_path();
  const std::string cmd = "cd '" + dir.string() + "' && PATH='" + bin.string() +
                          "':\"$PATH\" sh -e recipe.sh > recipe.out 2>&1";
  std::ofstream(dir / "recipe.sh") << script;
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// When matplotlib fails the results stand: the run ends as it would, its report says why it has no
// figures.
TEST_F(Cli, ARunWhoseFiguresFailEndsWithItsResultsAndItsReportSaysWhy) {
  fs::create_directories(dir_ / "broken" / "matplotlib");
  Spit(dir_ / "broken" / "matplotlib" / "__init__.py", "raise RuntimeError('no display')\n");
  const Result bare = Tool(std::string("run --out bare ") + kSmall,
                           "PYTHONPATH='" + (dir_ / "broken").string() + "'");
  ASSERT_EQ(bare.code, 0) << bare.err;
  EXPECT_EQ(bare.err,
            "tandemtune: warning: no figures drawn: the plot script failed (plot.py, exit code 1): "
            "RuntimeError: no display\n");
  EXPECT_NE(Slurp(dir_ / "bare" / "report.md")
                .find("No figures were drawn: the plot script failed (plot.py, exit code 1): "
                      "RuntimeError: no display."),
            std::string::npos);
  for (const char* f : {"table.csv", "model.json", "validate.csv", "pz_schedule.hpp"})
    EXPECT_TRUE(fs::exists(dir_ / "bare" / f)) << f;
  EXPECT_FALSE(fs::exists(dir_ / "bare" / "figures" / "err_vs_pz.png"));
}

TEST_F(Cli, TheReportsRecipesReproduceTheRunsBytes) {
  ASSERT_EQ(Tool(std::string("run --out r --set vehicle.mass=1.2 ") + kSmall).code, 0);
  const std::string report = Slurp(dir_ / "r" / "report.md");
  const std::vector<std::string> blocks = ShellBlocks(report, "## Reproduce");
  ASSERT_EQ(blocks.size(), 2u) << report.substr(report.find("## Reproduce"));
  // 1. The one command, from a fresh folder holding a copy of scenario.yaml.
  fs::create_directories(dir_ / "one");
  fs::copy_file(dir_ / "r" / "scenario.yaml", dir_ / "one" / "scenario.yaml");
  ASSERT_EQ(Sh(dir_ / "one", blocks[0]), 0) << blocks[0] << Slurp(dir_ / "one" / "recipe.out");
  for (const char* name : {"table.csv", "model.json", "sweep.csv", "validate.csv"}) {
    EXPECT_EQ(Slurp(dir_ / "one" / "reproduced" / name), Slurp(dir_ / "r" / name)) << name;
  }
  // 2. Step by step, ending in a plot that draws every figure.
  fs::create_directories(dir_ / "steps");
  fs::copy_file(dir_ / "r" / "scenario.yaml", dir_ / "steps" / "scenario.yaml");
  ASSERT_EQ(Sh(dir_ / "steps", blocks[1]), 0) << blocks[1] << Slurp(dir_ / "steps" / "recipe.out");
  for (const char* name : {"table.csv", "model.json", "sweep.csv", "validate.csv",
                           "schedule_curve.csv", "pz_schedule.hpp"}) {
    EXPECT_EQ(Slurp(dir_ / "steps" / name), Slurp(dir_ / "r" / name)) << name;
  }
  EXPECT_TRUE(fs::exists(dir_ / "steps" / "figures" / "pz_opt_vs_mass.png"));
  EXPECT_EQ(blocks[1].substr(blocks[1].rfind("tandemtune ", blocks[1].size() - 2), 16),
            "tandemtune plot ");
}

// A run that tunes D_Z beside P_Z: one table of both, a schedule of each, the validation flying
// both, the header with a function per gain, and both recipes reproduce its bytes.
TEST_F(Cli, ARunOfSeveralGainsIsReproducedByItsRecipes) {
  const Result run = Tool(std::string("run --out r --gain follower.d_z=0,2 --keep-at-bound "
                                      "--validate-masses 1.5,3.5 ") +
                          kSmall);
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.out.find("[1/6] sweep and table: 5 x 8 x 2 grid runs"), std::string::npos);
  EXPECT_NE(Slurp(dir_ / "r" / "model.json").find("\"key\": \"follower.d_z\""), std::string::npos);
  const std::string header = Split(Slurp(dir_ / "r" / "validate.csv"), '\n')[0];
  EXPECT_TRUE(
      header.ends_with(",follower.d_z_fixed_rpm_s_per_N,follower.d_z_schedule_rpm_s_per_N,"
                       "follower.d_z_opt_rpm_s_per_N"))
      << header;
  const std::string code = Slurp(dir_ / "r" / "pz_schedule.hpp");
  EXPECT_NE(code.find("gains_pz(double payload_mass_kg)"), std::string::npos);
  EXPECT_NE(code.find("gains_d_z(double payload_mass_kg)"), std::string::npos);
  const std::string report = Slurp(dir_ / "r" / "report.md");
  EXPECT_NE(report.find("- **The schedule**: P_Z and `follower.d_z` over the payload mass"),
            std::string::npos);
  const std::vector<std::string> blocks = ShellBlocks(report, "## Reproduce");
  ASSERT_EQ(blocks.size(), 2u);
  // The one command carries the further gain (TheReportsRecipesReproduceTheRunsBytes runs that
  // recipe); the steps are run here, each stage of several gains on its own.
  EXPECT_NE(blocks[0].find("--pz 60:20:200 --gain follower.d_z=0,2 --validate-masses"),
            std::string::npos)
      << blocks[0];
  fs::create_directories(dir_ / "steps");
  fs::copy_file(dir_ / "r" / "scenario.yaml", dir_ / "steps" / "scenario.yaml");
  ASSERT_EQ(Sh(dir_ / "steps", blocks[1]), 0) << blocks[1] << Slurp(dir_ / "steps" / "recipe.out");
  for (const char* name : {"table.csv", "model.json", "sweep.csv", "validate.csv",
                           "pz_schedule.hpp", "schedule.fll", "timeseries_5kg_schedule.csv"}) {
    EXPECT_EQ(Slurp(dir_ / "steps" / name), Slurp(dir_ / "r" / name)) << name;
  }
  EXPECT_TRUE(fs::exists(dir_ / "steps" / "figures" / "err_vs_pz.png"));
}

// The defaults' messages (that `run` validates over its table's masses by default is checked in
// process: Report.DefaultsFollowTheData).
TEST_F(Cli, DefaultsFollowTheData) {
  // A range whose step does not divide it says where it stops.
  Result r = Tool("sweep --masses 0:0.3:1 --pz 100 --out s.csv");
  EXPECT_EQ(r.err,
            "tandemtune: warning: --masses: the range 0:0.3:1 ends at 0.9: the step 0.3 does not "
            "divide the span\n");
  // fit leaves at_bound rows out and says so; --keep-at-bound keeps them.
  ASSERT_EQ(Tool("table --masses 0:1:5 --pz 60:20:200 --out t.csv").code, 0);
  r = Tool("fit --table t.csv --rules 2 --out m.json");
  EXPECT_EQ(r.err,
            "tandemtune: warning: t.csv: 1 row is at_bound (0 kg): the optimum lies at or beyond "
            "an end of the gain range, so the gain there is only a bound; excluded "
            "(--keep-at-bound keeps them)\n");
  EXPECT_NE(r.out.find("on 5 points of t.csv, domain [1, 5] kg"), std::string::npos) << r.out;
  r = Tool("fit --table t.csv --rules 2 --keep-at-bound --out k.json");
  EXPECT_NE(r.err.find("kept (--keep-at-bound)"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("on 6 points of t.csv, domain [0, 5] kg"), std::string::npos) << r.out;
  // The verdict treats an at_bound optimum as a bound, not as the optimum.
  r = Tool("validate --model k.json --masses 0,2.5,5 --pz 60:20:200 --out v.csv");
  EXPECT_NE(r.out.find("at 2 of 2 masses"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("at 1 more mass (0 kg) the per-mass optimum lies at the end of the gain "
                       "range (at_bound): it is only the best the range allows, a bound of what "
                       "is reachable"),
            std::string::npos)
      << r.out;
}

TEST_F(Cli, TheModelRecordsWhereItCameFromAndTheExportsSayIt) {
  ASSERT_EQ(Tool("scenario --set vehicle.mass=1.2 --out s.yaml").code, 0);
  ASSERT_EQ(Tool("table --scenario s.yaml --masses 1:1:5 --pz 60:20:200 --out t.csv").code, 0);
  ASSERT_EQ(Tool("fit --table t.csv --scenario s.yaml --rules 2 --out m.json").code, 0);
  const std::string model = Slurp(dir_ / "m.json");
  const std::regex provenance(
      R"re("provenance": \{\s*"acceptance": "",\s*"coupling": "paper",\s*"grip": "",\s*"law": "[a-z_]+",\s*"metric": "peak_abs",\s*"objective": "nominal",\s*"scenario": \{\s*"file": "s.yaml",\s*"hash": "([0-9a-f]{16})"\s*\},\s*"table": \{\s*"file": "t.csv",\s*"hash": "([0-9a-f]{16})"\s*\},\s*"tool": "[0-9.]+")re");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(model, m, provenance)) << model;
  const std::string scenario_hash = m[1], table_hash = m[2];
  // The same values written differently hash the same; another scenario makes validate warn.
  ASSERT_EQ(
      Tool("validate --model m.json --scenario s.yaml --masses 2,4 --pz 60:20:200 --out v.csv").err,
      "");
  const Result other = Tool("validate --model m.json --masses 2,4 --pz 60:20:200 --out w.csv");
  EXPECT_EQ(other.err,
            "tandemtune: warning: --scenario: differs from the scenario the model was "
            "fitted for (s.yaml, hash " +
                scenario_hash + "); this validates the schedule off its design point\n");
  ASSERT_EQ(Tool("export --model m.json --header h.hpp --fis h.fis --fll h.fll").code, 0);
  for (const char* file : {"h.hpp", "h.fis", "h.fll"}) {
    const std::string text = Slurp(dir_ / file);
    EXPECT_NE(text.find("Provenance: fitted by tandemtune"), std::string::npos) << file;
    EXPECT_NE(text.find("to the table t.csv (hash " + table_hash + ")"), std::string::npos) << file;
    EXPECT_NE(text.find("for the scenario s.yaml (hash " + scenario_hash +
                        "), tuning metric "
                        "peak_abs"),
              std::string::npos)
        << file;
  }
}

}  // namespace
