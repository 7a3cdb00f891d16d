// `tandemtune run` in process, for the tests of what a run finds and reports rather than of what
// the command does with its flags, files and exit code: the studies library's RunFolder on the
// options PlanRun makes of the same inputs, as the command's (apps/cmd_run.cpp), into a folder of
// the test's. Figures are drawn only when asked, by the real scripts/plot.py as the command's plot
// step runs it. The report's recipes come out in fields here (no front end spells them);
// report_test.cpp runs the command's through the command.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "file_text.hpp"
#include "tandemtune/engine/scenario_inputs.hpp"
#include "tandemtune/studies/figures.hpp"
#include "tandemtune/studies/run_folder.hpp"
#include "tandemtune/studies/run_request.hpp"

namespace tandemtune::test_support {

/// The flags of one `tandemtune run`, as its tests give them.
struct RunFlags {
  std::vector<std::string> sets;  ///< "key=value" of each --set, in order
  std::string masses = "1:1:5", pz = "60:20:200";
  std::optional<std::string> validate_masses;  ///< --validate-masses; default 50 steps over masses
  std::vector<std::string> gains;              ///< "key=range" of each --gain
  int rules = 6;
  bool keep_at_bound = false;
  int threads = 2;
  bool draw = false;  ///< draw the figures with scripts/plot.py (TANDEMTUNE_SOURCE_DIR)
};

/// What the run wrote and said.
struct RunInFolder {
  RunFolderSummary summary;
  std::string report;                         ///< report.md
  std::vector<std::string> stages, warnings;  ///< the lines `run` prints, and its warnings
};

/// The figures of `dir` drawn by scripts/plot.py, as the command's plot step runs it.
inline DrawnFigures DrawWithPlotScript(const std::string& dir) {
  FigureScriptResult r = RunFigureScript("plot.py", {dir});
  EXPECT_TRUE(r.status.ok()) << r.status.message();
  return std::move(r.figures);
}

/// Runs `flags` into `dir` (created afresh), planned by PlanRun as the command plans it. Every
/// refusal of an input is a test failure.
inline RunInFolder RunInProcess(const RunFlags& flags, const std::filesystem::path& dir) {
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  RunInFolder out;
  RunRequest request;
  const Status loaded = LoadScenario({std::nullopt, flags.sets, {}, {}, {}}, &request.scenario);
  EXPECT_TRUE(loaded.ok()) << loaded.message();
  request.masses = flags.masses;
  request.pz = flags.pz;
  request.gain = flags.gains;
  request.validate_masses = flags.validate_masses;
  request.rules = flags.rules;
  request.keep_at_bound = flags.keep_at_bound;
  const RunPlan plan = PlanRun(request);
  EXPECT_TRUE(plan.status.ok()) << plan.status.message();
  out.warnings = plan.warnings;
  RunFolderHooks hooks;
  hooks.on_stage = [&](const std::string& line) { out.stages.push_back(line); };
  hooks.on_warning = [&](const std::string& line) { out.warnings.push_back(line); };
  if (flags.draw) hooks.draw = DrawWithPlotScript;
  JobContext context;
  context.threads = flags.threads;
  out.summary = RunFolder(plan.options.run, dir.string(), context, hooks);
  EXPECT_TRUE(out.summary.status.ok()) << out.summary.status.message();
  out.report = testing_cli::Slurp(dir / "report.md");
  return out;
}

}  // namespace tandemtune::test_support
