// What a whole run finds and reports, in process (the studies library's RunFolder,
// run_in_process.hpp): every label names the tuning metric, the article is compared only with the
// article's scenario, defaults follow the data, numbers print cleanly, the report shows P* and says
// why the article differs, and the result files are the same bytes on any thread count. Report text
// is checked by parsing it. The runs are made once for the whole suite (SetUpTestSuite; CTest runs
// the suite as one test). What the command itself does with its flags, files, exit code and recipes
// is report_test.cpp's and run_test.cpp's.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <regex>

#include "file_text.hpp"
#include "run_in_process.hpp"

namespace tandemtune::test_support {
namespace {

using testing_cli::Slurp;
using testing_cli::Split;
namespace fs = std::filesystem;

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

std::string Joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

// The small grid of these runs: `--masses 1:1:5 --pz 60:20:200 --rules 2 --threads 2`.
RunFlags Small(std::vector<std::string> sets = {}) {
  RunFlags f;
  f.sets = std::move(sets);
  f.rules = 2;
  return f;
}

class Report : public ::testing::Test {
 protected:
  // Each run once for the suite, each into its folder under one temporary folder.
  static void SetUpTestSuite() {
    root_ = new fs::path(fs::temp_directory_path() /
                         ("tandemtune_report_" + std::to_string(::getpid())));
    runs_ = new std::map<std::string, RunInFolder>;
    // The tuning metric RMS, its figures drawn (plot.py).
    RunFlags rms = Small({"tuning.metric=rms"});
    rms.draw = true;
    Make("rms", rms);
    Make("article", Small());                              // the article's own scenario
    Make("other_beam", Small({"payload.beam_length=3"}));  // another beam
    RunFlags defaults;  // validation over the table's masses by default
    defaults.masses = "0:1:3";
    defaults.rules = 2;
    defaults.keep_at_bound = true;
    Make("defaults", defaults);
    RunFlags numbers = defaults;  // masses that print as decimals
    numbers.masses = "0:0.7:2.1";
    Make("numbers", numbers);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete runs_;
    delete root_;
  }
  static void Make(const std::string& name, const RunFlags& flags) {
    (*runs_)[name] = RunInProcess(flags, *root_ / name);
  }
  static const RunInFolder& Run(const std::string& name) { return runs_->at(name); }
  static fs::path Dir(const std::string& name) { return *root_ / name; }

  static fs::path* root_;
  static std::map<std::string, RunInFolder>* runs_;
};
fs::path* Report::root_ = nullptr;
std::map<std::string, RunInFolder>* Report::runs_ = nullptr;

TEST_F(Report, EveryLabelNamesTheTuningMetric) {
  const RunInFolder& r = Run("rms");
  const std::string& report = r.report;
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
  // What `run` prints as it goes (its stage lines) names it too.
  EXPECT_NE(Joined(r.stages).find("RMS of Err_z with the schedule"), std::string::npos)
      << Joined(r.stages);
  // On the paper coupling no beam is carried: the report says so rather than pass one.
  EXPECT_NE(report.find("> **The vehicles do not touch the beam here.**"), std::string::npos);
  // The figures' own text: matplotlib keeps SVG text as text.
  for (const char* figure : {"err_vs_pz", "heatmap"}) {
    const std::string svg = Slurp(Dir("rms") / "figures" / (std::string(figure) + ".svg"));
    EXPECT_NE(svg.find("RMS of Err_z"), std::string::npos) << figure;
    EXPECT_EQ(svg.find("peak |Err_z|"), std::string::npos) << figure;
  }
  EXPECT_NE(Slurp(Dir("rms") / "validate.csv").find("err_opt_m,opt_status"), std::string::npos);
}

TEST_F(Report, TheArticleIsComparedOnlyWithTheArticlesScenario) {
  // The article's own scenario (5 kg in the grid): its columns are there.
  const std::string& article = Run("article").report;
  EXPECT_NE(article.find("## Why these numbers differ from the article's"), std::string::npos);
  EXPECT_NE(article.find("| article, peak \\|Err_z\\| [cm] |"), std::string::npos);
  EXPECT_NE(article.find("article P_Z,opt [rpm/N] |"), std::string::npos);
  EXPECT_EQ(article.find("Not the article's scenario"), std::string::npos);
  EXPECT_TRUE(fs::exists(Dir("article") / "article_table2.csv"));
  // Another beam: one note at the top, naming the key, and nothing of the article's after it.
  const std::string& other = Run("other_beam").report;
  const std::size_t note = other.find("> **Not the article's scenario.**");
  ASSERT_NE(note, std::string::npos);
  EXPECT_LT(note, other.find("## Summary"));
  EXPECT_NE(other.find("in 1 key (`payload.beam_length`)"), std::string::npos);
  const std::string body = other.substr(other.find("## Summary"));
  EXPECT_EQ(body.find("article"), std::string::npos) << "the article after the note";
  EXPECT_FALSE(fs::exists(Dir("other_beam") / "article_table2.csv"));
  EXPECT_NE(Slurp(Dir("other_beam") / "plot.json").find("\"article_scenario\": false"),
            std::string::npos);
  // Table 3 has the run's own masses, never an empty header.
  const std::string t3 =
      body.substr(body.find("## Table 3"), body.find("## The fitted") - body.find("## Table 3"));
  std::size_t rows = 0;
  for (const std::string& line : Split(t3, '\n'))
    rows +=
        line.starts_with("| 5 |") || line.starts_with("| 3.") || line.starts_with("| 1.") ? 1 : 0;
  EXPECT_EQ(rows, 3u) << t3;
}

TEST_F(Report, DefaultsFollowTheData) {
  // run validates over the table's masses: 50 steps up to its heaviest.
  const std::vector<std::string> v = Split(Slurp(Dir("defaults") / "validate.csv"), '\n');
  ASSERT_EQ(v.size(), 51u);
  EXPECT_EQ(Split(v[1], ',')[0], "0.06");
  EXPECT_EQ(Split(v.back(), ',')[0], "3");
}

TEST_F(Report, NumbersPrintInTheShortestFormThatReadsBack) {
  // A sweep's masses (`sweep --masses 0:0.1:1 --pz 100`).
  GridRequest request;
  request.masses = "0:0.1:1";
  request.pz = "100";
  GridJob job;
  std::vector<std::string> warnings;
  ASSERT_TRUE(MakeRequestedGrid(job.base, request, &job.grid, &warnings).ok());
  MemoryStore store;
  const SweepJobResult sweep = RunSweepJob(job, store, {});
  std::vector<std::string> masses;
  for (const std::string& line : Split(sweep.csv, '\n')) masses.push_back(Split(line, ',')[0]);
  EXPECT_EQ(masses, (std::vector<std::string>{"mass_kg", "0", "0.1", "0.2", "0.3", "0.4", "0.5",
                                              "0.6", "0.7", "0.8", "0.9", "1"}));
  // A run's report and table (`run --masses 0:0.7:2.1 --pz 60:20:200 --rules 2 --keep-at-bound`).
  const std::string& report = Run("numbers").report;
  EXPECT_NE(report.find("\n| 0.7 | "), std::string::npos);
  EXPECT_NE(report.find("\n| 1.4 | "), std::string::npos);
  EXPECT_EQ(report.find("00000000"), std::string::npos);
  EXPECT_EQ(Slurp(Dir("numbers") / "table.csv").find("00000000"), std::string::npos);
}

TEST_F(Report, TheReportShowsPStarAndSaysWhyTheArticleDiffers) {
  const std::string& report = Run("article").report;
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
  EXPECT_NE(Slurp(Dir("article") / "schedule_curve.csv").find("pz_star_rpm_per_N"),
            std::string::npos);
  // The figure of the optimum draws P* (plot.py draws it wherever P_Z is scheduled on the mass:
  // in the drawn run of the suite).
  const std::string svg = Slurp(Dir("rms") / "figures" / "pz_opt_vs_mass.svg");
  EXPECT_NE(svg.find("P* = 1/(4 sqrt(kF g m))"), std::string::npos);
}

// The same inputs give the same result files whatever the thread count (docs/reliability.md):
// `run --masses 0:1:5 --pz 60:20:200 --validate-masses 0.5:1.5:5 --rules 2` on 1 and 2 threads.
TEST(Run, GivesTheSameResultFilesWithOneAndTwoThreads) {
  const fs::path dir =
      fs::temp_directory_path() / ("tandemtune_threads_" + std::to_string(::getpid()));
  RunFlags flags;
  flags.masses = "0:1:5";
  flags.validate_masses = "0.5:1.5:5";
  flags.rules = 2;
  flags.threads = 1;
  RunInProcess(flags, dir / "one");
  flags.threads = 2;
  RunInProcess(flags, dir / "two");
  for (const char* name : {"sweep.csv", "table.csv", "model.json", "pz_schedule.hpp",
                           "schedule.fis", "schedule.fll", "validate.csv", "schedule_curve.csv",
                           "membership.csv", "timeseries_5kg_schedule.csv", "scenario.yaml"}) {
    EXPECT_EQ(Slurp(dir / "one" / name), Slurp(dir / "two" / name)) << name;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tandemtune::test_support
