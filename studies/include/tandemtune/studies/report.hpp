// report.md of `tandemtune run`: what the run found, in tables and figures whose every heading
// names the tuning metric; the article's numbers beside them only when the run's scenario is the
// article's; and recipes that reproduce the run when pasted into a shell.
#pragma once

#include <string>
#include <vector>

#include "tandemtune/engine/jobs.hpp"
#include "tandemtune/fit/schedule_model.hpp"
#include "tandemtune/studies/figures.hpp"

namespace tandemtune {

/// The report's recipes, in the front end's own words (the CLI's commands): one command that
/// reproduces the run from a copy of its scenario.yaml into the folder `reproduced`, the same run
/// step by step into the current folder, and the command of the physical study.
struct RunRecipe {
  std::string command;
  std::vector<std::string> steps;
  std::string study;
};

/// The report's "What to fly" comparison at a few validation masses (docs/robust.md, "What to
/// fly"): the schedule in the run's world and in the nominal one (no model error, no
/// disturbance), beside the gain tuned on the nominal world and the article's law as the article
/// tuned it (the embedded scenario's per-mass optimum), both flown in the run's world. Errors are
/// PointResult::error, the tuning metric as the objective aggregates the samples [m, or m·s]; NaN
/// where a case has no optimum or no finite error.
struct WhatToFlyRow {
  double mass = 0.0;  ///< [kg]
  double schedule_gain = 0.0, schedule_world = 0.0, schedule_nominal = 0.0;
  double nominal_gain = 0.0, nominal_world = 0.0;
  double article_gain = 0.0, article_world = 0.0;
};
struct WhatToFly {
  std::vector<WhatToFlyRow> rows;  ///< empty when the run's world is the nominal one
};

/// What report.md is made of: a run of the article's pipeline, payload.mass × follower.p_z.
struct ReportInputs {
  const Scenario* scenario = nullptr;
  const GridJob* table_job = nullptr;
  const TableJobResult* table = nullptr;
  const ScheduleModel* model = nullptr;
  /// Every gain's schedule when the run tuned further gains beside P_Z (model first), or null.
  const ScheduleSet* set = nullptr;
  const ValidateJobResult* validation = nullptr;
  double fixed_pz = 200.0;
  const DrawnFigures* plots = nullptr;
  const WhatToFly* fly = nullptr;  ///< the comparison; null or empty: none (the nominal world)
  RunRecipe recipe;
  bool keep_at_bound = false;  ///< the fit kept the at_bound rows
};

/// `text` quoted for a POSIX shell when it needs to be ('…', a quote as '\'').
std::string ShellQuote(const std::string& text);

/// report.md. No timings, so the same inputs give the same report.
std::string MakeReport(const ReportInputs& in);

}  // namespace tandemtune
