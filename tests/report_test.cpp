// What the outputs say is true and what they tell you to run runs: every label names the
// tuning metric, the article is compared only with the article's scenario, the report's recipes
// reproduce the run's bytes, defaults follow the data, models record where they came from, numbers
// print cleanly. Report text is checked by parsing it.
#include <cmath>
#include <regex>

#include "cli_fixture.hpp"

namespace {

using namespace tandemtune::testing_cli;
namespace fs = std::filesystem;

constexpr const char* kSmall = "--masses 1:1:5 --pz 60:20:200 --rules 2 --threads 2";

// The lines of a Markdown text that are headings, table header rows or figure captions: the labels.
std::vector<std::string> Labels(const std::string& report) {
  std::vector<std::string> labels;
  const std::vector<std::string> lines = Split(report, '\n');
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string& l = lines[i];
    const bool heading = l.starts_with("#");
    const bool table_header =
        l.starts_with("|") && i + 1 < lines.size() && lines[i + 1].starts_with("|---");
    const bool caption = l.starts_with("![");
    if (heading || table_header || caption) labels.push_back(l);
  }
  return labels;
}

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

TEST_F(Cli, EveryLabelNamesTheTuningMetric) {
  const Result r = Tool(std::string("run --out r --set tuning.metric=rms ") + kSmall);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string report = Slurp(dir_ / "r" / "report.md");
  std::size_t naming = 0;
  for (const std::string& label : Labels(report)) {
    EXPECT_EQ(label.find("peak"), std::string::npos) << label;
    naming += label.find("RMS of Err_z") != std::string::npos ? 1 : 0;
  }
  EXPECT_GE(naming, 6u);  // Tables 1–3, the figures of the metric
  EXPECT_NE(report.find("The tuning metric is **RMS of Err_z** (`tuning.metric: rms`)"),
            std::string::npos);
  // The summary sentences name it too, and no article column sits beside RMS values.
  const std::size_t at = report.find("## Summary");
  const std::string summary = report.substr(at, report.find("\n## ", at + 1) - at);
  EXPECT_EQ(summary.find("peak"), std::string::npos) << summary;
  EXPECT_NE(summary.find("RMS of Err_z with the schedule near the per-mass optimum (within 20 %"),
            std::string::npos)
      << summary;
  EXPECT_EQ(report.find("| article"), std::string::npos);
  EXPECT_NE(r.out.find("RMS of Err_z with the schedule"), std::string::npos) << r.out;
  // When matplotlib fails the results stand: the run ends as it would, its report says why it has
  // no figures.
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
  // On the paper coupling no beam is carried: the report says so rather than pass one.
  EXPECT_NE(report.find("> **The vehicles do not touch the beam here.**"), std::string::npos);
  // The figures' own text: matplotlib keeps SVG text as text.
  for (const char* figure : {"err_vs_pz", "heatmap"}) {
    const std::string svg = Slurp(dir_ / "r" / "figures" / (std::string(figure) + ".svg"));
    EXPECT_NE(svg.find("RMS of Err_z"), std::string::npos) << figure;
    EXPECT_EQ(svg.find("peak |Err_z|"), std::string::npos) << figure;
  }
  EXPECT_NE(Slurp(dir_ / "r" / "validate.csv").find("err_opt_m,opt_status"), std::string::npos);
}

TEST_F(Cli, TheArticleIsComparedOnlyWithTheArticlesScenario) {
  // The article's own scenario (5 kg in the grid): its columns are there.
  ASSERT_EQ(Tool(std::string("run --out a ") + kSmall).code, 0);
  const std::string article = Slurp(dir_ / "a" / "report.md");
  EXPECT_NE(article.find("## Why these numbers differ from the article's"), std::string::npos);
  EXPECT_NE(article.find("| article, peak \\|Err_z\\| [cm] |"), std::string::npos);
  EXPECT_NE(article.find("article P_Z,opt [rpm/N] |"), std::string::npos);
  EXPECT_EQ(article.find("Not the article's scenario"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir_ / "a" / "article_table2.csv"));
  // Another beam: one note at the top, naming the key, and nothing of the article's after it.
  const Result r = Tool(std::string("run --out b --set payload.beam_length=3 ") + kSmall);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string other = Slurp(dir_ / "b" / "report.md");
  const std::size_t note = other.find("> **Not the article's scenario.**");
  ASSERT_NE(note, std::string::npos);
  EXPECT_LT(note, other.find("## Summary"));
  EXPECT_NE(other.find("in 1 key (`payload.beam_length`)"), std::string::npos);
  const std::string body = other.substr(other.find("## Summary"));
  EXPECT_EQ(body.find("article"), std::string::npos) << "the article after the note";
  EXPECT_FALSE(fs::exists(dir_ / "b" / "article_table2.csv"));
  EXPECT_NE(Slurp(dir_ / "b" / "plot.json").find("\"article_scenario\": false"), std::string::npos);
  // Table 3 has the run's own masses, never an empty header.
  const std::string t3 =
      body.substr(body.find("## Table 3"), body.find("## The fitted") - body.find("## Table 3"));
  std::size_t rows = 0;
  for (const std::string& line : Split(t3, '\n'))
    rows +=
        line.starts_with("| 5 |") || line.starts_with("| 3.") || line.starts_with("| 1.") ? 1 : 0;
  EXPECT_EQ(rows, 3u) << t3;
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

TEST_F(Cli, DefaultsFollowTheData) {
  // run validates over the table's masses: 50 steps up to its heaviest.
  ASSERT_EQ(Tool("run --out r --masses 0:1:3 --pz 60:20:200 --rules 2 --keep-at-bound").code, 0);
  const std::vector<std::string> v = Split(Slurp(dir_ / "r" / "validate.csv"), '\n');
  ASSERT_EQ(v.size(), 51u);
  EXPECT_EQ(Split(v[1], ',')[0], "0.06");
  EXPECT_EQ(Split(v.back(), ',')[0], "3");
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

TEST_F(Cli, NumbersPrintInTheShortestFormThatReadsBack) {
  ASSERT_EQ(Tool("sweep --masses 0:0.1:1 --pz 100 --out s.csv").code, 0);
  std::vector<std::string> masses;
  for (const std::string& line : Split(Slurp(dir_ / "s.csv"), '\n')) {
    masses.push_back(Split(line, ',')[0]);
  }
  EXPECT_EQ(masses, (std::vector<std::string>{"mass_kg", "0", "0.1", "0.2", "0.3", "0.4", "0.5",
                                              "0.6", "0.7", "0.8", "0.9", "1"}));
  ASSERT_EQ(Tool("run --out r --masses 0:0.7:2.1 --pz 60:20:200 --rules 2 --keep-at-bound").code,
            0);
  const std::string report = Slurp(dir_ / "r" / "report.md");
  EXPECT_NE(report.find("\n| 0.7 | "), std::string::npos);
  EXPECT_NE(report.find("\n| 1.4 | "), std::string::npos);
  EXPECT_EQ(report.find("00000000"), std::string::npos);
  EXPECT_EQ(Slurp(dir_ / "r" / "table.csv").find("00000000"), std::string::npos);
}

TEST_F(Cli, TheReportShowsPStarAndSaysWhyTheArticleDiffers) {
  ASSERT_EQ(Tool(std::string("run --out r ") + kSmall).code, 0);
  const std::string report = Slurp(dir_ / "r" / "report.md");
  EXPECT_NE(report.find("| schedule [rpm/N] | P* [rpm/N] |"), std::string::npos);
  // P* at 5 kg: 1/(4 sqrt(kF g m)), m = 1 + 5/2.
  const double p_star = 1.0 / (4.0 * std::sqrt(0.14e-6 * 9.81 * 3.5));
  char row[32];
  std::snprintf(row, sizeof row, " | %.2f | ", p_star);
  const std::size_t five = report.find("\n| 5 | ", report.find("## Table 2"));
  ASSERT_NE(five, std::string::npos);
  EXPECT_NE(report.substr(five, report.find('\n', five + 1) - five).find(row), std::string::npos);
  // "follows" only within a stated tolerance, and with the masses it was compared at.
  const std::regex why(
      R"(P\* = 1/\(4√\(kF g m\)\) is the gain [^:]+: the optimum follows it, within ([0-9.]+) % )"
      R"(at the [0-9]+ masses where it lies inside the gain range \(Table 2\) \("follows": within 5 %\))");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(report, m, why)) << report.substr(0, 3000);
  EXPECT_LT(std::stod(m[1]), 1.0);  // within a percent, as the model says
  EXPECT_NE(report.find("not published"), std::string::npos);
  EXPECT_NE(Slurp(dir_ / "r" / "schedule_curve.csv").find("pz_star_rpm_per_N"), std::string::npos);
  const std::string svg = Slurp(dir_ / "r" / "figures" / "pz_opt_vs_mass.svg");
  EXPECT_NE(svg.find("P* = 1/(4 sqrt(kF g m))"), std::string::npos);
}

}  // namespace
