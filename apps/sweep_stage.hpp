// The sweep stage shared by `sweep` and `table`: run the grid with checkpointing, resume and
// progress, and the record formats of the checkpoint.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "long_run.hpp"
#include "tandemtune/sweep.hpp"
#include "tandemtune/table.hpp"

namespace tandemtune::cli {

/// "<tag> <index> <status> <peak> <max> <min> <rms> <iae> <final> <steps> <rhs>", numbers as
/// %.17g; tag 'P' for grid points, 'Q' for the points of a list stage.
std::string EncodePoint(char tag, std::size_t index, const PointResult& p);
/// Parses a point record with this tag; false for anything else. `metric` recomputes the objective.
bool DecodePoint(char tag, std::string_view record, MetricKind metric, std::size_t* index,
                 PointResult* p);

/// "R <row> <status> <pz_grid> <err_grid> <pz_opt> <err_opt> <evals> <nlopt_code>".
std::string EncodeRow(std::size_t row, const TableRow& r);
bool DecodeRow(std::string_view record, std::size_t* row, TableRow* r);

struct StageResult {
  std::vector<PointResult> points;
  SweepSummary summary;
  std::size_t resumed = 0;  ///< points taken from the checkpoint
  bool interrupted = false;
};

/// Runs every point of the grid not already in the checkpoint, appending each to it.
StageResult RunSweepStage(const Scenario& base, const SweepGrid& grid, int threads,
                          Checkpoint& checkpoint, Interruption& interruption,
                          const std::string& label);

/// Runs the points of a list (tag 'Q') not already in the checkpoint.
StageResult RunListStage(std::span<const Scenario> scenarios, int threads, Checkpoint& checkpoint,
                         Interruption& interruption, const std::string& label);

struct RefineStageResult {
  std::vector<TableRow> rows;
  std::size_t resumed = 0;
  std::size_t refined = 0;
  bool interrupted = false;
  double wall_s = 0.0;
};

/// Refines every mass of a table grid (records 'R') not already in the checkpoint.
RefineStageResult RunRefineStage(const Scenario& base, const SweepGrid& grid,
                                 std::span<const PointResult> sweep, int threads,
                                 const RefineOptions& refine, Checkpoint& checkpoint,
                                 Interruption& interruption);

/// The table flags' tolerances, checked: InputError "--xtol: must be > 0 (got 0)".
void CheckRefineFlags(const RefineOptions& refine);

/// Formats a double for a result file (SPEC §7: round-trips, %.17g); "" for a non-number.
std::string Cell(double v);

}  // namespace tandemtune::cli
