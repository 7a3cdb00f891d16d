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

/// "P <index> <status> <peak> <max> <min> <rms> <iae> <final> <steps> <rhs>", numbers as %.17g.
std::string EncodePoint(std::size_t index, const PointResult& p);
/// Parses a point record; false for anything else. `metric` recomputes the objective.
bool DecodePoint(std::string_view record, MetricKind metric, std::size_t* index, PointResult* p);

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

/// Formats a double for a result file (SPEC §7: round-trips, %.17g); "" for a non-number.
std::string Cell(double v);

}  // namespace tandemtune::cli
