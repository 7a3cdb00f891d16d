// The stages the long jobs are made of: the sweep of a grid, the runs of a list and the refinement
// of a table, each resumed from the checkpoint (its records checked, pipeline/records.hpp), run on
// one process or shared across MPI ranks, with progress.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "long_run.hpp"
#include "tandemtune/records.hpp"
#include "tandemtune/sweep.hpp"
#include "tandemtune/table.hpp"

namespace tandemtune::cli {

struct StageResult {
  std::vector<PointResult> points;
  SweepSummary summary;     ///< computed: points this stage ran, on all ranks together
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
  std::size_t refined = 0;  ///< rows this stage refined, on all ranks together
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

/// Formats a double for a result file: the shortest text that reads back to the same double ("0.7",
/// not "0.69999999999999996"); "" for a non-number.
std::string Cell(double v);

}  // namespace tandemtune::cli
