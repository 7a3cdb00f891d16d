// The adaptation table (the article's Table 2): for each value of a scheduling variable S (the
// payload mass by default) the grid optimum of a gain G (P_Z by default) and its NLopt refinement
// inside the bracket of the two grid neighbours (docs/optimize.md). Its grid has exactly two axes,
// S outermost and G.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "tandemtune/core/text.hpp"
#include "tandemtune/optimize/grid.hpp"
#include "tandemtune/optimize/refine.hpp"
#include "tandemtune/optimize/sweep.hpp"
#include "tandemtune/optimize/tuning_limits.hpp"

namespace tandemtune {

/// Status of a table row (docs/reliability.md): ok, at_bound (the grid optimum is at an end of the
/// gain range, so the true optimum may lie outside it); without an ok run at any gain, why: failed
/// (a solver failure), else diverged (some run diverged), else tilted (the physical beam tipped
/// beyond acceptance.max_tilt), else stalled (the leader did not climb) (docs/model.md §12).
/// infeasible: some gain has a finite objective, but every such gain breaks an acceptance limit
/// that tuning enforces (tuning_limits.hpp; docs/optimize.md).
enum class RowStatus { kOk, kAtBound, kDiverged, kFailed, kTilted, kStalled, kInfeasible };
const char* ToString(RowStatus status);
/// Whether a row with this status has an optimum whose numbers mean something (ok, or at_bound:
/// a bound at an end of the gain range).
inline bool HasOptimum(RowStatus status) {
  return status == RowStatus::kOk || status == RowStatus::kAtBound;
}

struct TableRow {
  double by = 0.0;  ///< the scheduling variable's value (mP [kg] by default)
  double gain_grid =
      0.0;                ///< grid argmin of the objective (ties: the lower gain) [the gain's unit]
  double err_grid = 0.0;  ///< the objective there [m, or m·s]
  double gain_opt = 0.0;  ///< refined optimum [the gain's unit]
  double err_opt = 0.0;   ///< the objective there, never above err_grid
  /// The error (PointResult::error: the tuning metric alone) at the grid and the refined optimum,
  /// equal to err_grid and err_opt unless the objective has weights (HasWeights) [m, or m·s].
  double error_grid = 0.0, error_opt = 0.0;
  int evals = 0;  ///< closed-loop runs of the refinement
  int nlopt_code = 0;
  const char* nlopt_name = "";
  RowStatus status = RowStatus::kFailed;  ///< for diverged/failed the numbers are meaningless
  /// With tuning.constraint.*: the constraint that holds the optimum on its boundary (its g
  /// within 0.1 % of its limit there), or kNone; and the constraints' values at the optimum.
  Constraint active = Constraint::kNone;
  ConstraintValues constraints;
  /// A table of several gains (docs/optimize.md): the second and later gains' grid and refined
  /// values, in the grid's axis order (gain_grid and gain_opt are the first gain's). Empty for one.
  std::vector<double> more_grid, more_opt;
};

/// Index of the smallest finite value (ties: the lowest index), or values.size() if none is finite.
std::size_t GridArgmin(std::span<const double> objectives);

/// What a row's optimum must meet beyond a finite objective (tuning_limits.hpp): the acceptance
/// limits of `base` that its results show (nullptr: none, the bare argmin), and stability at hover
/// at a point of the row's block (by its index there; empty: not checked), checked at the
/// candidates only, from the best up.
struct RowLimits {
  const Scenario* base = nullptr;
  std::function<bool(std::size_t)> unstable_at_hover;
  /// tuning.constraint.* at a point of the row's block, given its result (empty: none set).
  std::function<ConstraintValues(std::size_t, const PointResult&)> constraints;
};
/// The limits of the row at `by` of `grid` (from MakeTableGrid) with `base`'s acceptance limits.
/// It refers to `base` and `grid`, which must outlive it.
RowLimits LimitsOfRow(const Scenario& base, const SweepGrid& grid, double by);

/// The grid half of a row, from its column of grid results (one per gain, gains strictly
/// ascending): the argmin, its metric, the bracket the refinement searches (the two grid
/// neighbours; at an end of the range, the end and its one neighbour, docs/optimize.md) and the
/// status (at_bound at an end; diverged or failed when no gain gave a finite metric; infeasible
/// when none that did meets `limits`).
struct GridOptimum {
  RowStatus status = RowStatus::kFailed;
  Constraint binding = Constraint::kNone;  ///< the constraint that excluded a better point
  double gain_grid = 0.0, err_grid = 0.0;  ///< 0 unless ok/at_bound
  double error_grid = 0.0;                 ///< the error there (PointResult::error)
  double lower = 0.0, upper = 0.0;         ///< the bracket [the gain's unit]
};
GridOptimum FindGridOptimum(std::span<const double> gains, std::span<const PointResult> column,
                            const RowLimits& limits = {});

/// The same over several gains: `block` holds one row's points, row-major over `gain_axes` (the
/// grid's axes after the first). The argmin's gains, each gain's bracket (its two grid neighbours,
/// as for one gain), and at_bound when any gain sits at an end of its range.
struct JointGridOptimum {
  RowStatus status = RowStatus::kFailed;
  Constraint binding = Constraint::kNone;   ///< the constraint that excluded a better point
  ConstraintValues constraints;             ///< at the argmin
  std::vector<double> gains, lower, upper;  ///< per gain [its unit]; empty unless ok/at_bound
  double err_grid = 0.0;
  double error_grid = 0.0;  ///< the error there (PointResult::error)
};
JointGridOptimum FindJointGridOptimum(std::span<const SweepAxis> gain_axes,
                                      std::span<const PointResult> block,
                                      const RowLimits& limits = {});

/// Refines one row: at the value `by` of `grid`'s first axis, the gain (its second axis) from its
/// column of grid results; with more axes, every gain jointly from the row's block of results
/// (one bounded NLopt search in all of them from the best grid point). When `stop` ends the
/// refinement early, *stopped is set and the row is no result.
TableRow RefineRow(const Scenario& base, const SweepGrid& grid, double by,
                   std::span<const PointResult> column, const RefineOptions& options,
                   Workspace& workspace, StopToken stop = {}, bool* stopped = nullptr);

/// The grid of a table: `by` (outer, payload.mass by default) × `gain` (follower.p_z by default),
/// the gains strictly ascending. `gain_name` names the gains in messages (by default the field
/// `pz`, text.hpp's Field, which the front end spells). Ok, or invalid with the first problem as
/// one line ("<gain_name>: gains must be strictly ascending (2 follows 3)", an axis AddAxis
/// refuses).
Status MakeTableGrid(const ParameterInfo& by, std::vector<double> by_values,
                     const ParameterInfo& gain, std::vector<double> gains, SweepGrid* grid,
                     const std::string& gain_name = Field("pz"));
/// `by` × every gain of `gains` (at least one; each a numeric parameter, none twice, none the
/// scheduling variable, its values strictly ascending). `gain_name` names them in messages (by
/// default the field `gain`).
Status MakeTableGrid(const ParameterInfo& by, std::vector<double> by_values,
                     std::span<const SweepAxis> gains, SweepGrid* grid,
                     const std::string& gain_name = Field("gain"));
/// payload.mass × follower.p_z.
Status MakeTableGrid(std::vector<double> masses, std::vector<double> gains, SweepGrid* grid);

struct TableOptions {
  int threads = 1;
  RefineOptions refine;
  std::span<const std::uint8_t> skip;  ///< rows already known (resume)
  /// Called after each refined row, never concurrently.
  std::function<void(std::size_t row, const TableRow&)> on_row;
  StopToken stop;  ///< as SweepOptions::stop; a refinement it stops is not reported
};

/// Refines every mass of `grid` (from MakeTableGrid) given the sweep's results; rows[i] for mass i.
/// Returns false when cancelled before every row was done.
bool RefineTable(const Scenario& base, const SweepGrid& grid, std::span<const PointResult> sweep,
                 std::span<TableRow> rows, const TableOptions& options);

}  // namespace tandemtune
