// The whole pipeline into one folder, as `tandemtune run` does it: sweep and table, fit, export,
// validate, the figures' data, the figures (drawn by the caller's program) and report.md, with
// stable file names (docs/cli.md). Each stage's checkpoint stays until the whole run is done, so
// a rerun after an interruption resumes where it stopped and recomputes nothing finished.
//
//   tandemtune::RunFolderOptions o;                       // the article's grid and defaults
//   const tandemtune::RunFolderSummary s = tandemtune::RunFolder(o, "out/paper", {}, {});
//   if (s.status.code() == tandemtune::Status::Code::kInterrupted) … // rerun to resume
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "tandemtune/core/status.hpp"
#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/jobs.hpp"
#include "tandemtune/fit/schedule_model.hpp"
#include "tandemtune/fit/ts_fit.hpp"
#include "tandemtune/studies/figures.hpp"
#include "tandemtune/studies/report.hpp"

namespace tandemtune {

/// A run of the article's pipeline: follower.p_z tuned on payload.mass.
struct RunFolderOptions {
  Scenario scenario;
  std::string scenario_path;  ///< the file it was read from ("" when embedded), checked as input
  std::vector<double> masses, gains;  ///< the table grid [kg], [rpm/N]
  /// Further gains tuned jointly with P_Z (docs/optimize.md, tables of several gains), each its
  /// key and grid: the table, the schedule, the validation and the exports then hold every gain.
  std::vector<SweepAxis> more_gains;
  std::vector<double> validate_masses;
  std::string validate_label = Field("validate_masses");  ///< how warnings name validate_masses
  double fixed = 200.0;  ///< the fixed gain to compare with [rpm/N]
  TsFitOptions fit;
  bool keep_at_bound = false;
  bool fresh = false;  ///< discard checkpoints of another run instead of refusing them
  RefineOptions refine;
  RunRecipe recipe;  ///< for the report's recipes
  /// How the files it writes spell the fields they name (text.hpp): the front end's; nullptr
  /// gives the bare field names.
  const Spellings* spellings = nullptr;

  /// Invalid with what is wrong: a grid (field masses or validate_masses), a point of it, the
  /// fit's rules.
  Status Validate() const;
  /// The table grid over `by_values`: payload.mass × P_Z (× every further gain).
  Status MakeGrid(const std::vector<double>& by_values, SweepGrid* grid) const;
};

/// What a run reports as it goes; every member may be empty.
struct RunFolderHooks {
  std::function<void(const std::string& line)> on_stage;    ///< "[1/6] sweep and table: …"
  std::function<void(const std::string& line)> on_warning;  ///< one line each
  /// Draws the figures of the folder (the caller's plotting program); may throw.
  std::function<DrawnFigures(const std::string& dir)> draw;
};

struct RunFolderSummary {
  /// Invalid: a checkpoint refused, a fit or a schedule failed (one line); Interrupted: how far
  /// it got ("interrupted with 12 of 48 points done; … keeps them").
  Status status;
  TableJobResult table;
  ScheduleModel model;  ///< P_Z's schedule
  ScheduleSet set;      ///< every gain's: model first, then more_gains' in their order
  ValidateJobResult validation;
  WhatToFly fly;  ///< the report's comparison (empty in the nominal world)
  DrawnFigures figures;
  double wall_s = 0.0;
};

/// The names (inside the folder) of every file a run writes besides the figures and the time
/// series, whose names depend on the model (FigureDataFiles).
std::vector<std::string> RunFolderFiles();

/// The report's "What to fly" comparison (report.hpp) of a validated schedule: at the lightest,
/// middle and heaviest validation mass inside its domain, the gain tuned on the run's nominal world
/// and the article's law at the embedded scenario's optimum, both flown in the run's world, and the
/// schedule flown in the nominal one. Empty without model error or disturbance, or under the
/// nominal objective (the schedule is then the nominal tuning). Sets *stopped when
/// the context's stop asks.
WhatToFly CompareWhatToFly(const RunFolderOptions& options, const ScheduleModel& model,
                           const ValidateJobResult& validation, const JobContext& context,
                           bool* stopped);

/// Runs into `dir`, which must exist and be writable. Only the distributor's rank 0 writes.
/// Disk failures throw std::runtime_error.
RunFolderSummary RunFolder(const RunFolderOptions& options, const std::string& dir,
                           const JobContext& context, const RunFolderHooks& hooks);

}  // namespace tandemtune
