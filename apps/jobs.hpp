// The long jobs behind `sweep`, `table`, `validate` and `run`: each computes with its checkpoint,
// writes its result files atomically and its `<out>.summary.json`, and reports what it did. The
// commands and the pipeline only add flags and printing.
#pragma once

#include <string>
#include <vector>

#include "long_run.hpp"
#include "sweep_stage.hpp"
#include "tandemtune/file_io.hpp"
#include "tandemtune/refine.hpp"
#include "tandemtune/ts_model.hpp"

namespace tandemtune::cli {

/// The files a long job writes for `out` (flag `label`): the result, `<out>.summary.json` and
/// `<out>.checkpoint`, added to `plan`.
void AddJobOutputs(IoPlan& plan, const std::string& label, const std::string& out);

/// The memory a job over `points` runs holds at most (results, their records and the CSV text)
/// [bytes], for CheckMemory.
double JobMemoryBytes(std::size_t points);

/// A validated scenario, grid and thread count.
struct GridJob {
  Scenario base;
  SweepGrid grid;
  int threads = 1;
};

/// How a job ended. When interrupted, `exit_code` is 130/143 and the message has been printed.
struct JobStatus {
  bool interrupted = false;
  int exit_code = 0;
  double wall_s = 0.0;
};

struct SweepJob : JobStatus {
  StageResult stage;
};
/// The grid to `out` (one row per point, docs/reliability.md), checkpoint `<out>.checkpoint`.
SweepJob RunSweepJob(const GridJob& job, const std::string& out, bool fresh,
                     Interruption& interruption);

struct TableJob : JobStatus {
  StageResult sweep;
  RefineStageResult refined;
  std::string csv;  ///< the table as written to `out`
};
/// The adaptation table to `out`; with `sweep_out`, the grid of the same runs too.
/// `keep_checkpoint` leaves the finished checkpoint in place (the pipeline removes it at its end,
/// so that a rerun after a later stage was interrupted does not recompute this one).
TableJob RunTableJob(const GridJob& job, const RefineOptions& refine, const std::string& out,
                     const std::string& sweep_out, bool fresh, Interruption& interruption,
                     bool keep_checkpoint = false);

struct ValidationRow {
  double mass = 0.0;
  double pz_fixed = 0.0, err_fixed = 0.0;
  double pz_schedule = 0.0, err_schedule = 0.0;
  double pz_opt = 0.0, err_opt = 0.0;  ///< NaN when the row has no optimum
  RowStatus opt_status = RowStatus::kFailed;
};

/// The default validation masses over [lo, hi]: 50 equal steps, the lightest end left out
/// ("0.1:0.1:5" for [0, 5]), as a range for ParseAxisFlag.
std::string DefaultValidationMasses(double lo, double hi);
struct ValidateJob : JobStatus {
  std::vector<ValidationRow> rows;
  std::string
      verdict;  ///< two lines: where the schedule stands against the optimum and the fixed gain
};
/// The schedule against the fixed gain and the per-mass optimum at every mass of `job.grid`'s first
/// axis (the grid is a table grid), to `out`.
ValidateJob RunValidateJob(const GridJob& job, const TsModel& model, const std::string& model_text,
                           double fixed_pz, const RefineOptions& refine, const std::string& out,
                           bool fresh, Interruption& interruption, bool keep_checkpoint = false);

/// The scenario of `model`'s schedule at `mass`; InputError when the schedule gives no valid gain.
double ScheduledGain(const TsModel& model, const std::string& model_name, double mass);

}  // namespace tandemtune::cli
