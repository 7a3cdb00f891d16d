// `tandemtune run` in process, for the tests of what a run finds and reports rather than of what
// the command does with its flags, files and exit code: the studies library's RunFolder on the
// options the command builds from the same flags (apps/cmd_run.cpp), into a folder of the test's.
// Figures are drawn only when asked, by the real scripts/plot.py as the command's plot step runs
// it. The report's recipes are the command's own words: they are left empty here, and
// report_test.cpp runs them through the command.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "file_text.hpp"
#include "tandemtune/core/scenario_schema.hpp"
#include "tandemtune/core/scenario_yaml.hpp"
#include "tandemtune/engine/grid_request.hpp"
#include "tandemtune/engine/jobs.hpp"
#include "tandemtune/studies/run_folder.hpp"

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

/// The figures of `dir` drawn by scripts/plot.py: the "figures/…" and "matplotlib …" lines it
/// prints, as the command reads them.
inline DrawnFigures DrawWithPlotScript(const std::string& dir) {
  const std::string cmd =
      "/usr/bin/python3 '" TANDEMTUNE_SOURCE_DIR "/scripts/plot.py' '" + dir + "' 2>&1";
  std::FILE* pipe = ::popen(cmd.c_str(), "r");
  std::string output;
  for (char buffer[512]; std::fgets(buffer, sizeof buffer, pipe) != nullptr;) output += buffer;
  const int status = ::pclose(pipe);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << output;
  DrawnFigures drawn;
  std::istringstream lines(output);
  for (std::string line; std::getline(lines, line);) {
    if (line.starts_with("figures/")) drawn.figures.push_back(line);
    if (line.starts_with("matplotlib ")) drawn.matplotlib = line.substr(11);
  }
  return drawn;
}

/// Runs `flags` into `dir` (created afresh). Every refusal of an input is a test failure.
inline RunInFolder RunInProcess(const RunFlags& flags, const std::filesystem::path& dir) {
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  RunInFolder out;
  RunFolderOptions o;
  for (const std::string& s : flags.sets) {
    const std::size_t eq = s.find('=');
    EXPECT_TRUE(ApplyOverride(s.substr(0, eq), s.substr(eq + 1), &o.scenario).ok()) << s;
  }
  const auto axis = [&](const char* name, const char* key, const std::string& text) {
    std::vector<double> values;
    EXPECT_TRUE(ParseAxisText(name, *FindParameter(key), text, &values, &out.warnings).ok())
        << text;
    return values;
  };
  o.masses = axis("masses", "payload.mass", flags.masses);
  o.gains = axis("pz", "follower.p_z", flags.pz);
  for (const std::string& text : flags.gains) {
    SweepAxis a;
    EXPECT_TRUE(ParseKeyAxisText("gain", text, &a.param, &a.values, &out.warnings).ok()) << text;
    o.more_gains.push_back(std::move(a));
  }
  o.validate_masses = axis(
      "validate_masses", "payload.mass",
      flags.validate_masses.value_or(DefaultValidationRange(o.masses.front(), o.masses.back())));
  o.fit.rules = flags.rules;
  o.keep_at_bound = flags.keep_at_bound;
  EXPECT_TRUE(o.Validate().ok()) << o.Validate().message();
  RunFolderHooks hooks;
  hooks.on_stage = [&](const std::string& line) { out.stages.push_back(line); };
  hooks.on_warning = [&](const std::string& line) { out.warnings.push_back(line); };
  if (flags.draw) hooks.draw = DrawWithPlotScript;
  JobContext context;
  context.threads = flags.threads;
  out.summary = RunFolder(o, dir.string(), context, hooks);
  EXPECT_TRUE(out.summary.status.ok()) << out.summary.status.message();
  out.report = testing_cli::Slurp(dir / "report.md");
  return out;
}

}  // namespace tandemtune::test_support
