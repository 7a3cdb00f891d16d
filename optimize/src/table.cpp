#include "tandemtune/table.hpp"

#include <fmt/format.h>

#include <cmath>
#include <mutex>

namespace tandemtune {

const char* ToString(RowStatus status) {
  switch (status) {
    case RowStatus::kOk:
      return "ok";
    case RowStatus::kAtBound:
      return "at_bound";
    case RowStatus::kDiverged:
      return "diverged";
    case RowStatus::kFailed:
      return "failed";
  }
  return "?";
}

std::size_t GridArgmin(std::span<const double> objectives) {
  std::size_t best = objectives.size();
  for (std::size_t i = 0; i < objectives.size(); ++i) {
    if (std::isfinite(objectives[i]) &&
        (best == objectives.size() || objectives[i] < objectives[best])) {
      best = i;
    }
  }
  return best;
}

GridOptimum FindGridOptimum(std::span<const double> gains, std::span<const PointResult> column) {
  GridOptimum g;
  std::vector<double> objectives(column.size());
  bool any_failed = false;
  for (std::size_t i = 0; i < column.size(); ++i) {
    objectives[i] = column[i].objective;
    any_failed = any_failed || column[i].status == RunStatus::kFailed ||
                 column[i].status == RunStatus::kIntegrationFailed;
  }
  const std::size_t best = GridArgmin(objectives);
  if (best == objectives.size()) {
    g.status = any_failed ? RowStatus::kFailed : RowStatus::kDiverged;
    return g;
  }
  g.gain_grid = gains[best];
  g.err_grid = objectives[best];
  // docs/optimize.md: the bracket is the two grid neighbours; at an end of the range, the end and
  // its one neighbour (never outside the swept range), and the row says at_bound.
  g.lower = gains[best == 0 ? 0 : best - 1];
  g.upper = gains[best + 1 == gains.size() ? best : best + 1];
  g.status = best == 0 || best + 1 == gains.size() ? RowStatus::kAtBound : RowStatus::kOk;
  return g;
}

TableRow RefineRow(const Scenario& base, const SweepGrid& grid, double by,
                   std::span<const PointResult> column, const RefineOptions& options,
                   Workspace& workspace, StopToken stop, bool* stopped) {
  const SweepAxis& by_axis = grid.axes()[0];
  const SweepAxis& gain_axis = grid.axes()[1];
  TableRow row;
  row.by = by;
  const GridOptimum optimum = FindGridOptimum(gain_axis.values, column);
  row.status = optimum.status;
  if (!HasOptimum(optimum.status)) return row;
  row.gain_grid = optimum.gain_grid;
  row.err_grid = optimum.err_grid;
  Scenario s = base;
  by_axis.param->set(s, by);
  const RefineBound bound{gain_axis.param, optimum.lower, optimum.upper, row.gain_grid,
                          0.25 * (optimum.upper - optimum.lower)};
  const RefineResult refined = Minimize(s, std::span(&bound, 1), options, workspace, stop);
  if (refined.stopped) {
    if (stopped != nullptr) *stopped = true;
    return row;
  }
  row.evals = refined.evals;
  row.nlopt_code = refined.nlopt_code;
  row.nlopt_name = refined.nlopt_name;
  // Minimize evaluates the start itself; the grid value is kept when nothing beat it (the start's
  // recomputed value equals the grid's: the same scenario gives the same bits).
  if (refined.value < row.err_grid) {
    row.gain_opt = refined.x[0];
    row.err_opt = refined.value;
  } else {
    row.gain_opt = row.gain_grid;
    row.err_opt = row.err_grid;
  }
  return row;
}

std::string MakeTableGrid(const ParameterInfo& by, std::vector<double> by_values,
                          const ParameterInfo& gain, std::vector<double> gains, SweepGrid* grid,
                          const std::string& gain_flag) {
  if (&by == &gain)
    return fmt::format("{}: the gain cannot also be the scheduling variable", by.key);
  if (gain.type == ParamType::kChoice) {
    return fmt::format("{}: {} is a choice, not a gain to tune", gain_flag, gain.key);
  }
  for (std::size_t i = 1; i < gains.size(); ++i) {
    if (!(gains[i] > gains[i - 1])) {
      return fmt::format("{}: gains must be strictly ascending ({} follows {})", gain_flag,
                         gains[i], gains[i - 1]);
    }
  }
  *grid = SweepGrid();
  std::string problem = grid->AddAxis({&by, std::move(by_values)});
  if (problem.empty()) problem = grid->AddAxis({&gain, std::move(gains)});
  return problem;
}

std::string MakeTableGrid(std::vector<double> masses, std::vector<double> gains, SweepGrid* grid) {
  return MakeTableGrid(*FindParameter("payload.mass"), std::move(masses),
                       *FindParameter("follower.p_z"), std::move(gains), grid);
}

bool RefineTable(const Scenario& base, const SweepGrid& grid, std::span<const PointResult> sweep,
                 std::span<TableRow> rows, const TableOptions& options) {
  const std::vector<double>& by = grid.axes()[0].values;
  const std::vector<double>& gains = grid.axes()[1].values;
  const auto n = static_cast<long long>(by.size());
  std::mutex report;
  bool cancelled = false;
#pragma omp parallel num_threads(options.threads) reduction(|| : cancelled)
  {
    Workspace workspace;
#pragma omp for schedule(dynamic, 1)
    for (long long i = 0; i < n; ++i) {
      const auto row = static_cast<std::size_t>(i);
      if (!options.skip.empty() && options.skip[row] != 0) continue;
      if (options.stop.stop_requested()) {
        cancelled = true;
        continue;
      }
      bool stopped = false;
      const TableRow refined =
          RefineRow(base, grid, by[row], sweep.subspan(row * gains.size(), gains.size()),
                    options.refine, workspace, options.stop, &stopped);
      if (stopped) {
        cancelled = true;
        continue;
      }
      rows[row] = refined;
      if (options.on_row) {
        const std::lock_guard<std::mutex> lock(report);
        options.on_row(row, rows[row]);
      }
    }
  }
  return !cancelled;
}

}  // namespace tandemtune
