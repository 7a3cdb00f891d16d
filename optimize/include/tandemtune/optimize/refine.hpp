// Continuous refinement of grid optima with NLopt (docs/optimize.md). The metric has a kink at the
// optimum (the peak switches between two lobes of the waveform), so the method is derivative-free
// and does not build a smooth model: NLopt's bounded Nelder–Mead (LN_NELDERMEAD), see
// docs/optimize.md for the comparison that chose it. A run that is not ok counts as +inf, worse
// than any finite result, and so does a point that breaks an acceptance limit (tuning_limits.hpp).
#pragma once

#include <span>
#include <vector>

#include "tandemtune/core/scenario.hpp"
#include "tandemtune/core/scenario_schema.hpp"
#include "tandemtune/core/simulator.hpp"
#include "tandemtune/core/status.hpp"
#include "tandemtune/optimize/tuning_limits.hpp"

namespace tandemtune {

/// NLopt's local derivative-free methods; Nelder–Mead is the default (docs/optimize.md).
enum class RefineAlgorithm { kNelderMead, kSubplex, kCobyla, kBobyqa };

struct RefineOptions {
  RefineAlgorithm algorithm = RefineAlgorithm::kNelderMead;
  double xtol_abs = 1e-3;  ///< stop when the simplex is this small, in each parameter's unit
  double ftol_abs = 0.0;   ///< stop when the metric changes by less [m]; 0 = off
  int max_evals = 200;     ///< closed-loop runs at most
  bool batch = true;       ///< a point's Monte Carlo samples in SIMD batches (SweepOptions::batch)
  /// Ok when valid, else invalid naming the field: "xtol_abs: must be > 0 (got 0)" and the like.
  Status Validate() const;
};

/// One parameter to optimise: bounds, start and the initial simplex step, in the parameter's unit.
struct RefineBound {
  const ParameterInfo* param = nullptr;
  double lower = 0.0;
  double upper = 0.0;
  double start = 0.0;
  double initial_step = 0.0;  ///< 0: a quarter of the bracket
};

struct RefineResult {
  std::vector<double> x;         ///< best parameters found (the start if nothing was better)
  ConstraintValues constraints;  ///< tuning.constraint.* there (tuning_limits.hpp)
  double value = 0.0;            ///< the objective at x; +inf when no run was ok
  double error_at_x = 0.0;       ///< the error there (PointResult::error); +inf when none
  int evals = 0;                 ///< closed-loop runs made by the refinement
  int nlopt_code = 0;            ///< nlopt_result
  const char* nlopt_name = "";   ///< "XTOL_REACHED", …
  /// Ok; invalid when the arguments were refused (then nothing ran): "bounds[0]: no parameter (a
  /// misspelt key?)", "bounds[0]: lower 120 is above upper 110", an invalid scenario or option;
  /// interrupted when the StopToken ended it early: no result.
  Status status;
};

/// The NLopt version linked ("2.7.1").
std::string NloptVersion();

/// NLopt's name of a result code ("XTOL_REACHED"), "" for an unknown code.
const char* NloptResultName(int code);

/// Minimises scenario.tuning.metric over the bounded parameters, from their starts. The start's
/// value is computed first, so the result is never worse than the start. Bad arguments (a null
/// parameter, a choice parameter, non-finite or inverted bounds, bounds outside the parameter's
/// valid range, an invalid scenario or options) give an invalid `status` and nothing run.
/// With tuning.constraint.* set, no point that breaks one is a result; `binding` (a constraint
/// excluded a better grid point: the optimum may lie on its boundary) searches with COBYLA and the
/// constraints as NLopt's inequality constraints g(x) ≤ 0, else with options.algorithm, a point
/// that breaks one counting as +inf (docs/optimize.md, "Constraints").
RefineResult Minimize(const Scenario& base, std::span<const RefineBound> bounds,
                      const RefineOptions& options, Workspace& workspace, StopToken stop = {},
                      bool binding = false);

}  // namespace tandemtune
