#include "tandemtune/optimize/table.hpp"

#include <fmt/format.h>

#include <cmath>
#include <mutex>

#include "tandemtune/optimize/tuning_limits.hpp"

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
    case RowStatus::kTilted:
      return "tilted";
    case RowStatus::kStalled:
      return "stalled";
    case RowStatus::kInfeasible:
      return "infeasible";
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

namespace {

// The grid argmin of a row's points among those meeting the acceptance limits (tuning_limits.hpp),
// or their status when none does: infeasible when some point has a finite objective but breaks a
// limit, else failed if a solver failed, else diverged, tilted, stalled. The hover check, the only
// costly one, is made at the candidates only, from the best objective up.
std::size_t RowArgmin(std::span<const PointResult> points, const RowLimits& limits,
                      std::vector<double>& objectives, RowStatus* status, Constraint* binding,
                      ConstraintValues* at_best) {
  objectives.resize(points.size());
  bool failed = false, diverged = false, tilted = false, stalled = false, breached = false;
  for (std::size_t i = 0; i < points.size(); ++i) {
    objectives[i] = points[i].objective;
    const RunStatus s = points[i].status;
    failed = failed || s == RunStatus::kFailed || s == RunStatus::kIntegrationFailed;
    diverged = diverged || s == RunStatus::kDiverged;
    tilted = tilted || s == RunStatus::kTilted;
    stalled = stalled || s == RunStatus::kStalled;
    if (limits.base != nullptr && std::isfinite(objectives[i]) &&
        ResultBreach(points[i], *limits.base) != Breach::kNone) {
      objectives[i] = HUGE_VAL;
      breached = true;
    }
  }
  // The candidates from the best up: unstable at hover, or breaking a tuning.constraint.* (the
  // first that excludes one is the row's binding constraint), is no optimum.
  std::size_t best = GridArgmin(objectives);
  for (; best < objectives.size(); best = GridArgmin(objectives)) {
    if (limits.unstable_at_hover && limits.unstable_at_hover(best)) {
      objectives[best] = HUGE_VAL;
      breached = true;
      continue;
    }
    if (limits.constraints) {
      *at_best = limits.constraints(best, points[best]);
      if (const Constraint c = at_best->Breached(); c != Constraint::kNone) {
        if (*binding == Constraint::kNone) *binding = c;
        objectives[best] = HUGE_VAL;
        breached = true;
        continue;
      }
    }
    break;
  }
  // Without a finite objective (an ok nominal run whose samples failed counts as diverged).
  *status = best < objectives.size() ? RowStatus::kOk
            : breached               ? RowStatus::kInfeasible
            : failed                 ? RowStatus::kFailed
            : diverged               ? RowStatus::kDiverged
            : tilted                 ? RowStatus::kTilted
            : stalled                ? RowStatus::kStalled
                                     : RowStatus::kDiverged;
  return best;
}

}  // namespace

RowLimits LimitsOfRow(const Scenario& base, const SweepGrid& grid, double by) {
  RowLimits limits;
  limits.base = &base;
  // A point of the row's block is the grid's point of that index in the first row (the block's
  // gains), moved to the row's value.
  limits.unstable_at_hover = [&base, &grid, by](std::size_t point) {
    Scenario at = grid.ScenarioAt(base, point);
    grid.axes()[0].param->set(at, by);
    return UnstableAtHover(at);
  };
  if (HasConstraints(base.tuning)) {
    limits.constraints = [&base, &grid, by](std::size_t point, const PointResult& result) {
      Scenario at = grid.ScenarioAt(base, point);
      grid.axes()[0].param->set(at, by);
      return EvaluateConstraints(result, at);
    };
  }
  return limits;
}

GridOptimum FindGridOptimum(std::span<const double> gains, std::span<const PointResult> column,
                            const RowLimits& limits) {
  GridOptimum g;
  std::vector<double> objectives;
  ConstraintValues at_best;
  const std::size_t best = RowArgmin(column, limits, objectives, &g.status, &g.binding, &at_best);
  if (best == objectives.size()) return g;
  g.gain_grid = gains[best];
  g.err_grid = objectives[best];
  g.error_grid = column[best].error;
  // docs/optimize.md: the bracket is the two grid neighbours; at an end of the range, the end and
  // its one neighbour (never outside the swept range), and the row says at_bound.
  g.lower = gains[best == 0 ? 0 : best - 1];
  g.upper = gains[best + 1 == gains.size() ? best : best + 1];
  g.status = best == 0 || best + 1 == gains.size() ? RowStatus::kAtBound : RowStatus::kOk;
  return g;
}

JointGridOptimum FindJointGridOptimum(std::span<const SweepAxis> gain_axes,
                                      std::span<const PointResult> block, const RowLimits& limits) {
  JointGridOptimum g;
  std::vector<double> objectives;
  // ties: the lowest index
  const std::size_t best =
      RowArgmin(block, limits, objectives, &g.status, &g.binding, &g.constraints);
  if (best == objectives.size()) return g;
  g.err_grid = objectives[best];
  g.error_grid = block[best].error;
  // The argmin's coordinate on each axis, the last axis innermost.
  std::vector<std::size_t> at(gain_axes.size());
  std::size_t rest = best;
  for (std::size_t a = gain_axes.size(); a-- > 0;) {
    at[a] = rest % gain_axes[a].values.size();
    rest /= gain_axes[a].values.size();
  }
  for (std::size_t a = 0; a < gain_axes.size(); ++a) {
    const std::vector<double>& v = gain_axes[a].values;
    const std::size_t i = at[a];
    g.gains.push_back(v[i]);
    g.lower.push_back(v[i == 0 ? 0 : i - 1]);
    g.upper.push_back(v[i + 1 == v.size() ? i : i + 1]);
    if (i == 0 || i + 1 == v.size()) g.status = RowStatus::kAtBound;
  }
  return g;
}

namespace {

// docs/optimize.md: the gains (one or several), refined jointly from the best grid point inside
// the box of each gain's two grid neighbours. Minimize evaluates the start itself; the grid value
// is kept when nothing beat it (the start's recomputed value equals the grid's: the same scenario
// gives the same bits).
TableRow RefineJointRow(const Scenario& base, const SweepGrid& grid, double by,
                        std::span<const PointResult> block, const RefineOptions& options,
                        Workspace& workspace, StopToken stop, bool* stopped) {
  const std::span<const SweepAxis> gain_axes = std::span(grid.axes()).subspan(1);
  TableRow row;
  row.by = by;
  const JointGridOptimum optimum =
      FindJointGridOptimum(gain_axes, block, LimitsOfRow(base, grid, by));
  row.status = optimum.status;
  if (!HasOptimum(optimum.status)) return row;
  row.constraints = optimum.constraints;
  row.gain_grid = optimum.gains[0];
  row.more_grid.assign(optimum.gains.begin() + 1, optimum.gains.end());
  row.err_grid = optimum.err_grid;
  row.error_grid = row.error_opt = optimum.error_grid;
  Scenario s = base;
  grid.axes()[0].param->set(s, by);
  std::vector<RefineBound> bounds;
  for (std::size_t a = 0; a < gain_axes.size(); ++a) {
    bounds.push_back({gain_axes[a].param, optimum.lower[a], optimum.upper[a], optimum.gains[a],
                      0.25 * (optimum.upper[a] - optimum.lower[a])});
  }
  // A constraint that excluded a better grid point may hold the optimum on its boundary.
  const RefineResult refined =
      Minimize(s, bounds, options, workspace, stop, optimum.binding != Constraint::kNone);
  if (refined.status.code() == Status::Code::kInterrupted) {
    if (stopped != nullptr) *stopped = true;
    return row;
  }
  row.evals = refined.evals;
  row.nlopt_code = refined.nlopt_code;
  row.nlopt_name = refined.nlopt_name;
  const bool better = refined.value < row.err_grid;
  row.gain_opt = better ? refined.x[0] : row.gain_grid;
  row.more_opt =
      better ? std::vector<double>(refined.x.begin() + 1, refined.x.end()) : row.more_grid;
  row.err_opt = better ? refined.value : row.err_grid;
  row.error_opt = better ? refined.error_at_x : row.error_grid;
  if (better) row.constraints = refined.constraints;
  row.active = ActiveConstraint(s.tuning, row.constraints);
  return row;
}

}  // namespace

TableRow RefineRow(const Scenario& base, const SweepGrid& grid, double by,
                   std::span<const PointResult> column, const RefineOptions& options,
                   Workspace& workspace, StopToken stop, bool* stopped) {
  // One gain is the joint search in one dimension: the same argmin, bracket and NLopt run.
  return RefineJointRow(base, grid, by, column, options, workspace, stop, stopped);
}

Status MakeTableGrid(const ParameterInfo& by, std::vector<double> by_values,
                     const ParameterInfo& gain, std::vector<double> gains, SweepGrid* grid,
                     const std::string& gain_flag) {
  if (&by == &gain)
    return Status::Invalid(
        fmt::format("{}: the gain cannot also be the scheduling variable", by.key));
  if (gain.type == ParamType::kChoice) {
    return Status::Invalid(
        fmt::format("{}: {} is a choice, not a gain to tune", gain_flag, gain.key));
  }
  for (std::size_t i = 1; i < gains.size(); ++i) {
    if (!(gains[i] > gains[i - 1])) {
      return Status::Invalid(fmt::format("{}: gains must be strictly ascending ({} follows {})",
                                         gain_flag, gains[i], gains[i - 1]));
    }
  }
  *grid = SweepGrid();
  Status problem = grid->AddAxis({&by, std::move(by_values)});
  if (problem.ok()) problem = grid->AddAxis({&gain, std::move(gains)});
  return problem;
}

Status MakeTableGrid(const ParameterInfo& by, std::vector<double> by_values,
                     std::span<const SweepAxis> gains, SweepGrid* grid,
                     const std::string& gain_flag) {
  if (gains.empty()) return Status::Invalid(fmt::format("{}: a table needs a gain", gain_flag));
  for (std::size_t a = 0; a < gains.size(); ++a) {
    for (std::size_t b = 0; b < a; ++b) {
      if (gains[a].param == gains[b].param) {
        return Status::Invalid(
            fmt::format("{}: {} is given twice", gain_flag, gains[a].param->key));
      }
    }
  }
  Status problem = MakeTableGrid(by, std::move(by_values), *gains[0].param, gains[0].values, grid,
                                 fmt::format("{} {}", gain_flag, gains[0].param->key));
  for (std::size_t a = 1; a < gains.size() && problem.ok(); ++a) {
    const std::string flag = fmt::format("{} {}", gain_flag, gains[a].param->key);
    if (gains[a].param == &by) {
      return Status::Invalid(
          fmt::format("{}: the gain cannot also be the scheduling variable", by.key));
    }
    if (gains[a].param->type == ParamType::kChoice) {
      return Status::Invalid(
          fmt::format("{}: {} is a choice, not a gain to tune", flag, gains[a].param->key));
    }
    const std::vector<double>& v = gains[a].values;
    for (std::size_t i = 1; i < v.size(); ++i) {
      if (!(v[i] > v[i - 1])) {
        return Status::Invalid(fmt::format("{}: gains must be strictly ascending ({} follows {})",
                                           flag, v[i], v[i - 1]));
      }
    }
    problem = grid->AddAxis(gains[a]);
  }
  return problem;
}

Status MakeTableGrid(std::vector<double> masses, std::vector<double> gains, SweepGrid* grid) {
  return MakeTableGrid(*FindParameter("payload.mass"), std::move(masses),
                       *FindParameter("follower.p_z"), std::move(gains), grid);
}

bool RefineTable(const Scenario& base, const SweepGrid& grid, std::span<const PointResult> sweep,
                 std::span<TableRow> rows, const TableOptions& options) {
  const std::vector<double>& by = grid.axes()[0].values;
  const std::size_t block = grid.size() / by.size();  // one row's points: every gain's grid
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
      const TableRow refined = RefineRow(base, grid, by[row], sweep.subspan(row * block, block),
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
