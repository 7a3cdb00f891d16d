// The long jobs of the pipeline as library functions (Options → Summary, in the manner of Ceres):
// a sweep of a grid, an adaptation table (the sweep, then the refinement of every row), and the
// validation of a schedule in closed loop. Each resumes from a ResultStore, shares its work over a
// Distributor, stops on a StopToken and reports progress to a ProgressSink; it returns the result
// files' texts, for the caller to write (file_io.hpp). The bytes are the same for any thread count,
// rank count or resume history.
//
//   tandemtune::GridJob job{scenario, grid};
//   tandemtune::FileStore store;
//   if (auto problem = store.Open("t.csv.checkpoint", tandemtune::TableJobKey(job, refine),
//                                 false, tandemtune::TableJobRecords(job)); !problem.empty()) …
//   const tandemtune::TableJobResult r = tandemtune::RunTableJob(job, refine, store, {});
//   if (!r.summary.interrupted) tandemtune::WriteFileAtomic("t.csv", r.csv), store.Remove();
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tandemtune/core/stop.hpp"
#include "tandemtune/engine/acceptance.hpp"
#include "tandemtune/engine/csv_tables.hpp"
#include "tandemtune/engine/distributor.hpp"
#include "tandemtune/engine/file_io.hpp"
#include "tandemtune/engine/grid_request.hpp"
#include "tandemtune/engine/progress.hpp"
#include "tandemtune/engine/result_store.hpp"
#include "tandemtune/fit/schedule_model.hpp"
#include "tandemtune/optimize/grid.hpp"
#include "tandemtune/optimize/refine.hpp"
#include "tandemtune/optimize/sweep.hpp"
#include "tandemtune/optimize/table.hpp"

namespace tandemtune {

/// What every job is given besides its inputs.
struct JobContext {
  int threads = 1;                     ///< OpenMP threads, ≥ 1
  Distributor* distributor = nullptr;  ///< nullptr: OneProcess()
  ProgressSink* progress = nullptr;    ///< nullptr: no progress
  StopToken stop;                      ///< once it asks, runs in flight stop and nothing is written
  /// After each computed item, one call at a time (the CLI's fault hooks, a caller's counter).
  std::function<void()> on_point;
};

/// A scenario and a grid over it (a table's: the scheduling variable outermost, then the gain).
struct GridJob {
  Scenario base;
  SweepGrid grid;
};

/// What a job did. Counts are of all ranks together.
struct JobSummary {
  bool interrupted = false;
  std::size_t done = 0, total = 0;  ///< items finished of all (grid points, rows, runs)
  std::size_t computed_points = 0;  ///< grid points this call ran
  std::size_t resumed_points = 0;   ///< grid points taken from the store
  std::size_t resumed_rows = 0;     ///< refined rows taken from the store
  long rhs_evals = 0;               ///< right-hand sides of the computed grid points
  long refine_evals = 0;            ///< closed-loop runs of the refinement
  double sweep_wall_s = 0.0, refine_wall_s = 0.0, wall_s = 0.0;
  std::vector<std::string> warnings;  ///< one line each: dropped records, masses off the domain
};

/// The memory a job over `points` runs holds at most (results, their records, the CSV text)
/// [bytes]; callers refuse jobs above their limit before starting.
double JobMemoryBytes(std::size_t points);
/// Ok when `bytes`, the estimated memory of `what`, is within `limit`; else invalid: the one-line
/// refusal.
Status CheckMemory(std::string_view what, double bytes, double limit);

struct SweepJobResult {
  JobSummary summary;
  std::vector<PointResult> points;
  std::string csv;  ///< csv_tables.hpp's SweepCsv; empty when interrupted
};
/// The store key and the most records a store of this job holds.
std::string SweepJobKey(const GridJob& job);
std::size_t SweepJobRecords(const GridJob& job);
SweepJobResult RunSweepJob(const GridJob& job, ResultStore& store, const JobContext& context);

struct TableJobResult {
  JobSummary summary;
  std::vector<PointResult> points;
  std::vector<TableRow> rows;
  std::string csv, sweep_csv;  ///< TableCsv and SweepCsv of the same runs; empty when interrupted
};
std::string TableJobKey(const GridJob& job, const RefineOptions& refine);
std::size_t TableJobRecords(const GridJob& job);
TableJobResult RunTableJob(const GridJob& job, const RefineOptions& refine, ResultStore& store,
                           const JobContext& context);

struct ValidateJobResult {
  JobSummary summary;
  std::vector<ValidationRow> rows;
  std::string csv;  ///< ValidationCsv; empty when interrupted
  /// The verdict against the acceptance limits (docs/model.md §12).
  AcceptanceSummary acceptance;
  /// Lines: the acceptance verdict first, then where the schedule stands against the optimum (the
  /// relative flag) and the fixed gain.
  std::string verdict;
};
struct ValidateOptions {
  double fixed = 200.0;  ///< the fixed gain the schedule is compared with [the gain's unit]
  RefineOptions refine;  ///< how the per-value optimum is refined
  /// How warnings name the values validated at ("--masses"); "" names them only by their kind.
  std::string values_label;
};
/// The validation of `set` as a front end prepares it: the grid's expectations (the set's keys in
/// its order, and the default values of its scheduling variable over its domain) and the fixed gain
/// from its text (ParseFixedGain: field fixed). Invalid when the model's keys are no scenario keys
/// or the fixed gain is wrong.
Status PrepareValidation(const ScheduleSet& set, const std::optional<std::string>& fixed,
                         GridRequest* grid, ValidateOptions* options);
/// `model_text` is the model file's text (part of the key).
std::string ValidateJobKey(const GridJob& job, const std::string& model_text,
                           const ValidateOptions& options);
std::size_t ValidateJobRecords(const GridJob& job);
/// The schedule against the fixed gain and the per-value optimum at every value of the grid's
/// first axis (a table grid whose gain axes are the set's gains, in its order). A set of several
/// gains is flown whole; its fixed case sets the first gain to the fixed value and keeps the
/// others at the scenario's, its optimum is the joint one (docs/optimize.md). The schedule's gains
/// at a value must be valid gains: otherwise the result's `error` says so and nothing runs.
ValidateJobResult RunValidateJob(const GridJob& job, const ScheduleSet& set,
                                 const ValidateOptions& options, ResultStore& store,
                                 const JobContext& context, std::string* error);

/// `<out>.summary.json` of a job (timings and counts): tool, version, command ("sweep", "table",
/// "validate"), threads, grid points, the counts and the times; a validation's also its
/// `"acceptance"` verdict (AcceptanceJson), the one result it carries.
std::string JobSummaryJson(const std::string& command, const GridJob& job, int threads,
                           const JobSummary& summary,
                           const AcceptanceSummary* acceptance = nullptr);

/// A checkpointed grid job as a front end runs it for a command: sweep, table or validate.
struct GridCommand {
  enum class Kind { kSweep, kTable, kValidate };
  Kind kind = Kind::kSweep;
  GridJob job;
  std::string out;        ///< the result file; its summary and its checkpoint go beside it
  std::string sweep_out;  ///< table: also the sweep of the same runs, to this file ("": none)
  bool fresh = false;     ///< discard a checkpoint of another job instead of refusing it
  RefineOptions refine;   ///< table, and validate's per-value optimum
  /// validate: the schedule, its model file (its text is part of the key; `model` names it in
  /// messages) and the options (their `refine` is the command's).
  const ScheduleSet* set = nullptr;
  std::string model, model_text;
  ValidateOptions validate;
};

struct GridCommandResult {
  /// Invalid: the checkpoint refused, the schedule's gains invalid (nothing ran); Interrupted:
  /// "interrupted with 12 of 48 points done; <checkpoint> keeps them".
  Status status;
  JobSummary summary;
  /// What to write once it is done, in order (path, text): the sweep of a table, `out`, its
  /// summary.
  std::vector<std::pair<std::string, std::string>> files;
  /// The lines to print once they are written: "sweep: 9 points (0 resumed) in 0.052 s with 2
  /// threads; wrote s.csv" (a table's names its axes, "21 masses x 35 gains"), then a validation's
  /// verdict.
  std::string report;
  bool accepted = true;  ///< validate: whether the schedule passed the acceptance
};

/// Adds the files the command writes to `plan` as outputs, each named by its field: `out` itself,
/// its timing summary `<out>.summary.json` and its checkpoint `<out>.checkpoint`, and `sweep_out`.
void AddOutputs(const GridCommand& command, IoPlan& plan);

/// Opens `store` at `<out>.checkpoint` over the context's ranks, runs the job and hands back its
/// files; the store is left for the caller to Remove once they are written.
GridCommandResult RunGridCommand(const GridCommand& command, FileStore& store,
                                 const JobContext& context);

/// The default validation values over [lo, hi]: 50 equal steps, the lowest end left out
/// ("0.1:0.1:5" for [0, 5]), as range text.
std::string DefaultValidationRange(double lo, double hi);

}  // namespace tandemtune
