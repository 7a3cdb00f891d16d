// The stages the long jobs are made of (private to the pipeline): the sweep of a grid, the runs of
// a list and the refinement of a table, each resumed from the store (its records checked,
// records.hpp), run on one process or shared across ranks, with progress.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "tandemtune/core/stop.hpp"
#include "tandemtune/engine/distributor.hpp"
#include "tandemtune/engine/progress.hpp"
#include "tandemtune/engine/result_store.hpp"
#include "tandemtune/optimize/sweep.hpp"
#include "tandemtune/optimize/table.hpp"

namespace tandemtune::stages {

struct Context {
  ResultStore& store;
  Distributor& distributor;
  StopToken stop;
  ProgressSink* progress = nullptr;
  const std::function<void()>* on_point = nullptr;
  int threads = 1;
  std::vector<std::string>* warnings = nullptr;
};

struct PointStage {
  std::vector<PointResult> points;
  std::size_t computed = 0;  ///< points this stage ran, on all ranks together
  std::size_t resumed = 0;   ///< points taken from the store
  long rhs_evals = 0;        ///< of the computed points, on all ranks together
  bool interrupted = false;
};

/// Every point of the grid not already in the store (records 'P').
PointStage Sweep(const Scenario& base, const SweepGrid& grid, const std::string& label,
                 Context& context);

/// The runs of a list not already in the store (records 'Q'); run i's samples flown with
/// schedules[i] where there is one (empty: none).
PointStage List(std::span<const Scenario> scenarios, const std::string& label, Context& context,
                std::span<const GainSchedule* const> schedules = {});

struct RowStage {
  std::vector<TableRow> rows;
  std::size_t resumed = 0;
  std::size_t refined = 0;  ///< rows this stage refined, on all ranks together
  bool interrupted = false;
  double wall_s = 0.0;
};

/// Every row of a table grid (records 'R') not already in the store.
RowStage Refine(const Scenario& base, const SweepGrid& grid, std::span<const PointResult> sweep,
                const RefineOptions& refine, Context& context);

}  // namespace tandemtune::stages
