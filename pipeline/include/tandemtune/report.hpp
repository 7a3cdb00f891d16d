// report.md of `tandemtune run`: what the run found, in tables and figures whose every heading
// names the tuning metric; the article's numbers beside them only when the run's scenario is the
// article's; and recipes that reproduce the run when pasted into a shell.
#pragma once

#include <string>
#include <vector>

#include "tandemtune/figures.hpp"
#include "tandemtune/jobs.hpp"
#include "tandemtune/schedule_model.hpp"

namespace tandemtune {

/// The options that shaped a run besides its scenario, as given (ranges as text).
struct RunRecipe {
  std::string masses, gains, validate_masses, fixed_pz;
  int rules = 6;
  bool keep_at_bound = false;
};

/// What report.md is made of: a run of the article's pipeline, payload.mass × follower.p_z.
struct ReportInputs {
  const Scenario* scenario = nullptr;
  const GridJob* table_job = nullptr;
  const TableJobResult* table = nullptr;
  const ScheduleModel* model = nullptr;
  const ValidateJobResult* validation = nullptr;
  double fixed_pz = 200.0;
  const DrawnFigures* plots = nullptr;
  RunRecipe recipe;
};

/// `text` quoted for a POSIX shell when it needs to be ('…', a quote as '\'').
std::string ShellQuote(const std::string& text);

/// The two recipes of the report: one `run` command, and the same run step by step ending in
/// `plot`; both start from a copy of the run's scenario.yaml in the current folder.
std::string RunRecipeCommand(const RunRecipe& r, const std::string& out);
std::vector<std::string> StepByStepCommands(const RunRecipe& r);

/// report.md. No timings, so the same inputs give the same report.
std::string MakeReport(const ReportInputs& in);

}  // namespace tandemtune
